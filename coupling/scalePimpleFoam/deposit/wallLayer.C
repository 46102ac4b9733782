#include "wallLayer.H"
#include "wallPolyPatch.H"

namespace Foam
{

wallLayer::wallLayer
(
    const fvMesh& mesh, const dictionary& dict, scalar mu
)
:
    mesh_(mesh),
    porosity_(dict.get<scalar>("porosity")),
    smoothing_(dict.lookupOrDefault<scalar>("smoothing", 1.0)),
    mu_(mu),
    wallFace_(mesh.nFaces() - mesh.nInternalFaces(), -1),
    thickness_
    (
        IOobject("depositThickness", mesh.time().timeName(), mesh, IOobject::NO_READ, IOobject::AUTO_WRITE),
        mesh, dimensionedScalar("0", dimLength, 0)
    ),
    K_
    (
        IOobject("Kdeposit", mesh.time().timeName(), mesh, IOobject::NO_READ, IOobject::NO_WRITE),
        mesh, dimensionedScalar("0", dimDensity/dimTime, 0)
    )
{
    if (!(porosity_ > 0 && porosity_ < 1))
    {
        FatalIOErrorInFunction(dict) << "deposit porosity must be in (0,1), got " << porosity_ << exit(FatalIOError);
    }
    if (!(smoothing_ > 0))
    {
        FatalIOErrorInFunction(dict) << "deposit smoothing must be > 0, got " << smoothing_ << exit(FatalIOError);
    }
    // this rank's wall faces: centre, area, and the mean curvature of the wall (the surface
    // divergence of the point normals, from the fluid outwards: +1/R inside a tube, exact for
    // a polygonal circle)
    DynamicList<point> C; DynamicList<vector> Nf; DynamicList<scalar> A, kappa;
    DynamicList<label> meshFace;
    for (const polyPatch& pp : mesh.boundaryMesh())
    {
        if (!isA<wallPolyPatch>(pp)) continue;
        const pointField& P = pp.localPoints();
        const vectorField& N = pp.pointNormals();
        forAll(pp, k)
        {
            const face& f = pp.localFaces()[k];
            const vector nf = pp.faceNormals()[k];
            scalar flux = 0;
            forAll(f, j)
            {
                const label a = f[j], b = f.nextLabel(j);
                flux += 0.5*(N[a] + N[b]) & ((P[b] - P[a]) ^ nf);
            }
            const scalar Ak = mag(pp.faceAreas()[k]);
            C.append(pp.faceCentres()[k]); Nf.append(nf); A.append(Ak); kappa.append(flux/Ak);
            meshFace.append(pp.start() + k);
        }
    }
    List<pointField> allC(Pstream::nProcs()), allN(Pstream::nProcs());
    List<scalarField> allA(Pstream::nProcs()), allK(Pstream::nProcs());
    allC[Pstream::myProcNo()] = C; allN[Pstream::myProcNo()] = Nf; allA[Pstream::myProcNo()] = A; allK[Pstream::myProcNo()] = kappa;
    Pstream::gatherList(allC); Pstream::scatterList(allC);
    Pstream::gatherList(allN); Pstream::scatterList(allN);
    Pstream::gatherList(allA); Pstream::scatterList(allA);
    Pstream::gatherList(allK); Pstream::scatterList(allK);
    label offset = 0;
    for (label r = 0; r < Pstream::myProcNo(); ++r) offset += allC[r].size();
    forAll(meshFace, k) wallFace_[meshFace[k] - mesh.nInternalFaces()] = offset + k;
    for (label r = 0; r < Pstream::nProcs(); ++r)
    {
        faceC_.append(allC[r]); faceN_.append(allN[r]); faceA_.append(allA[r]); faceKappa_.append(allK[r]);
    }
    if (faceC_.empty())
    {
        FatalIOErrorInFunction(dict) << "deposit model wallLayer needs a wall patch; the mesh has none" << exit(FatalIOError);
    }
    h_.setSize(faceC_.size(), 0); sqrtK_.setSize(faceC_.size(), 0);

    treeBoundBox bb(faceC_);
    bb.min() -= point::uniform(1e-6*mag(bb.span()) + ROOTVSMALL);
    bb.max() += point::uniform(1e-6*mag(bb.span()) + ROOTVSMALL);
    tree_.reset(new indexedOctree<treeDataPoint>(treeDataPoint(faceC_), bb, 8, 10, 3.0));

    cellFace_.setSize(mesh.nCells()); yc_.setSize(mesh.nCells());
    forAll(cellFace_, c)
    {
        point xw;
        cellFace_[c] = below(mesh.C()[c], xw, yc_[c]);
    }
    Info<< "deposit wallLayer: " << faceC_.size() << " wall faces, porosity " << porosity_
        << ", smoothing " << smoothing_ << " d" << endl;
}


label wallLayer::below(const point& p, point& xw, scalar& y) const
{
    const label f = tree_->findNearest(p, GREAT).index();
    y = (faceC_[f] - p) & faceN_[f];
    xw = p + y*faceN_[f];
    return f;
}


void wallLayer::share(const point& p, scalar d, labelList& faces, scalarField& v, scalarField& vd) const
{
    // the crystal's volume spread over the wall faces around the point below it (Gaussian, std dev
    // smoothing x d, by area): thickness varies on the crystals' scale, not the faces' (a face
    // that happens to get one crystal more would be a step in the layer)
    point xw; scalar y;
    const label f0 = below(p, xw, y);
    const scalar sigma = smoothing_*d;
    faces = tree_->findSphere(xw, sqr(3*sigma));
    if (faces.empty()) faces = labelList(1, tree_->findNearest(xw, GREAT).index());
    scalarField w(faces.size());
    forAll(faces, k) w[k] = faceA_[faces[k]]*std::exp(-magSqr(faceC_[faces[k]] - xw)/(2*sqr(sigma)));
    const scalar vol = constant::mathematical::pi/6*pow3(d);
    const scalar W = sum(w);
    if (!(W > VSMALL))
    {
        // faces far wider than the crystal (the valve's mm tets, 17 um crystals): no face centre
        // within the Gaussian's reach, the weights underflow; the face below the crystal takes it
        faces = labelList(1, f0);
        v = scalarField(1, vol);
        vd = scalarField(1, vol*d);
        return;
    }
    v = vol*w/W;
    vd = vol*d*w/W;
}


void wallLayer::update(const List<point>& pos, const scalarField& d, const labelList& id)
{
    const label nf = faceC_.size();
    Vloc_.setSize(nf); Vdloc_.setSize(nf);
    Vloc_ = 0; Vdloc_ = 0;
    scalarField& V = Vloc_;
    scalarField& Vd = Vdloc_;
    Map<label> slot;
    List<point> sharePos(pos.size());
    scalarField shareD(pos.size());
    List<labelList> shareFaces(pos.size());
    List<scalarField> shareV(pos.size()), shareVd(pos.size());
    forAll(pos, i)
    {
        const auto old = slot_.cfind(id[i]);
        if (old.found() && sharePos_[*old] == pos[i] && shareD_[*old] == d[i] && shareFaces_[*old].size())   // not taken by a repeated id
        {
            shareFaces[i].transfer(shareFaces_[*old]);
            shareV[i].transfer(shareV_[*old]);
            shareVd[i].transfer(shareVd_[*old]);
        }
        else
        {
            share(pos[i], d[i], shareFaces[i], shareV[i], shareVd[i]);
        }
        slot.set(id[i], i); sharePos[i] = pos[i]; shareD[i] = d[i];
        forAll(shareFaces[i], k)
        {
            V[shareFaces[i][k]] += shareV[i][k];
            Vd[shareFaces[i][k]] += shareVd[i][k];
        }
    }
    slot_.transfer(slot); sharePos_.transfer(sharePos); shareD_.transfer(shareD);
    shareFaces_.transfer(shareFaces); shareV_.transfer(shareV); shareVd_.transfer(shareVd);
    rebuild();
}


void wallLayer::add(const UList<point>& pos, const UList<scalar>& d, const UList<label>& id)
{
    if (Vloc_.size() != faceC_.size())
    {
        Vloc_.setSize(faceC_.size(), 0); Vdloc_.setSize(faceC_.size(), 0);
    }
    forAll(pos, i)
    {
        slot_.set(id[i], sharePos_.size());
        sharePos_.append(pos[i]); shareD_.append(d[i]);
        shareFaces_.append(labelList()); shareV_.append(scalarField()); shareVd_.append(scalarField());
        share(pos[i], d[i], shareFaces_.last(), shareV_.last(), shareVd_.last());
        // the same sums in the same order as update() over all of them
        forAll(shareFaces_.last(), k)
        {
            Vloc_[shareFaces_.last()[k]] += shareV_.last()[k];
            Vdloc_[shareFaces_.last()[k]] += shareVd_.last()[k];
        }
    }
    rebuild();
}


void wallLayer::rebuild()
{
    scalarField V(Vloc_), Vd(Vdloc_);
    Pstream::listCombineGather(V, plusEqOp<scalar>()); Pstream::listCombineScatter(V);
    Pstream::listCombineGather(Vd, plusEqOp<scalar>()); Pstream::listCombineScatter(Vd);
    const scalar eps = porosity_;
    volume_ = sum(V);
    forAll(h_, f)
    {
        h_[f] = 0; sqrtK_[f] = 0;
        if (!(V[f] > 0)) continue;
        // solid-equivalent thickness on a curved wall: V/(1-eps) = A h (1 - kappa h/2)
        const scalar v = V[f]/(faceA_[f]*(1 - eps));
        const scalar s = 1 - 2*faceKappa_[f]*v;
        h_[f] = s > 0 ? 2*v/(1 + std::sqrt(s)) : 1/faceKappa_[f];
        const scalar dm = Vd[f]/V[f];
        sqrtK_[f] = std::sqrt(pow3(eps)*sqr(dm)/(180*sqr(1 - eps)));
    }

    // level set phi = y - h: <= 0 inside the layer
    volScalarField phi
    (
        IOobject("depositLevelSet", mesh_.time().timeName(), mesh_, IOobject::NO_READ, IOobject::NO_WRITE),
        mesh_, dimensionedScalar("0", dimLength, 0)
    );
    forAll(phi, c)
    {
        thickness_[c] = h_[cellFace_[c]];
        phi[c] = yc_[c] - thickness_[c];
    }
    phi.correctBoundaryConditions();   // processor neighbours' values
    thickness_.correctBoundaryConditions();

    scalarField& K = K_.primitiveFieldRef();
    K = 0;
    const scalarField& Vc = mesh_.V();
    forAll(K, c)
    {
        const scalar sk = sqrtK_[cellFace_[c]];
        if (phi[c] <= 0 && sk > 0) K[c] = mu_/sqr(sk);
    }
    // the shear on the face from fluid cell P to the layer: mu u_P/delta, delta = the distance
    // to the layer's surface (phi linear from P to N, along the Laplacian's normal distance)
    // plus the Brinkman slip length sqrt(K); the Laplacian already has mu u_P/dist
    auto correct = [&](label P, scalar phiP, scalar phiN, scalar dist, scalar magSf, scalar sk)
    {
        if (!(phiP > 0) || phiN > 0) return;
        const scalar delta = max(dist*phiP/(phiP - phiN) + sk, 1e-3*dist);
        if (delta < dist) K[P] += mu_*magSf*(1/delta - 1/dist)/Vc[P];
    };
    const labelList& own = mesh_.owner();
    const labelList& nei = mesh_.neighbour();
    const surfaceScalarField& dc = mesh_.nonOrthDeltaCoeffs();
    const scalarField& magSf = mesh_.magSf();
    for (label f = 0; f < mesh_.nInternalFaces(); ++f)
    {
        const label o = own[f], nb = nei[f];
        correct(o, phi[o], phi[nb], 1/dc[f], magSf[f], sqrtK_[cellFace_[nb]]);
        correct(nb, phi[nb], phi[o], 1/dc[f], magSf[f], sqrtK_[cellFace_[o]]);
    }
    forAll(mesh_.boundary(), patchi)
    {
        const fvPatch& fp = mesh_.boundary()[patchi];
        const labelUList& fc = fp.faceCells();
        const scalarField& dcp = dc.boundaryField()[patchi];
        const scalarField& Ap = mesh_.magSf().boundaryField()[patchi];
        if (fp.coupled())
        {
            const scalarField phiN(phi.boundaryField()[patchi].patchNeighbourField());
            forAll(fc, k) correct(fc[k], phi[fc[k]], phiN[k], 1/dcp[k], Ap[k], sqrtK_[cellFace_[fc[k]]]);
        }
        else if (isA<wallPolyPatch>(fp.patch()))
        {
            forAll(fc, k)
            {
                const label g = wallFace_[fp.start() + k - mesh_.nInternalFaces()];
                if (h_[g] > 0) correct(fc[k], phi[fc[k]], -h_[g], 1/dcp[k], Ap[k], sqrtK_[g]);
            }
        }
    }
    K_.correctBoundaryConditions();
    Info<< "deposit wallLayer: crystal volume " << volume_ << " m3 on " << label(std::count_if(h_.begin(), h_.end(),
        [](scalar x){ return x > 0; })) << " wall faces, thickness max " << max(h_) << " m" << endl;
}

} // End namespace Foam
