#include "particleCloud.H"
#include "treeDataCell.H"
#include "indexedOctree.H"
#include "wallDist.H"
#include "volPointInterpolation.H"
#include "primitivePatchInterpolation.H"
#include "cellPointWeight.H"
#include "wallFvPatch.H"
#include "IFstream.H"

namespace Foam
{

particleCloud::particleCloud
(
    const fvMesh& mesh, const dictionary& dict, const volVectorField& U, const volScalarField& p,
    volScalarField& alphaf, const dimensionedScalar& rho, const dimensionedScalar& nu
)
:
    mesh_(mesh),
    dict_(dict),
    U_(U), p_(p), alphaf_(alphaf), rho_(rho), nu_(nu),
    alphaMin_(dict_.get<scalar>("alphaMin")),
    twoWay_(dict_.lookupOrDefault<bool>("twoWay", true)),
    velocityInterpolation_(interpolation::cell),
    // the case's constant/ (with -parallel constantPath() is processorN/constant)
    depositFile_(mesh.time().globalPath()/"constant"/"depositCrystals"),
    relax_(dict.lookupOrDefault<bool>("dragRelaxation", false)),
    alphap_
    (
        IOobject("alphap", mesh.time().timeName(), mesh, IOobject::NO_READ, IOobject::AUTO_WRITE),
        mesh, dimensionedScalar("0", dimless, 0), zeroGradientFvPatchScalarField::typeName
    ),
    Kimp_
    (
        IOobject("Kimp", mesh.time().timeName(), mesh, IOobject::NO_READ, IOobject::NO_WRITE),
        mesh, dimensionedScalar("0", dimDensity/dimTime, 0)
    ),
    Sexp_
    (
        IOobject("Fcoupling", mesh.time().timeName(), mesh, IOobject::NO_READ, IOobject::AUTO_WRITE),
        mesh, dimensionedVector("0", dimForce/dimVolume, Zero)
    )
{
    if (!(alphaMin_ > 0 && alphaMin_ < 1))
    {
        FatalIOErrorInFunction(dict_) << "alphaMin must be in (0,1), got " << alphaMin_ << exit(FatalIOError);
    }
    // findCell builds this lazily with a parallel sync: build it now on every rank, or a rank
    // with no particles would skip the collective and the others would wait forever.
    (void)mesh_.tetBasePtIs();
    (void)mesh_.cellTree();

    const word vi(dict_.lookupOrDefault<word>("velocityInterpolation", "cell"));
    if (vi == "cellPoint") velocityInterpolation_ = interpolation::cellPoint;
    else if (vi != "cell")
    {
        FatalIOErrorInFunction(dict_) << "velocityInterpolation must be cell or cellPoint, got " << vi
            << exit(FatalIOError);
    }

    if (dict_.found("sectorImages"))
    {
        const dictionary& si = dict_.subDict("sectorImages");
        imgOrigin_ = si.get<point>("origin");
        vector a = si.get<vector>("axis");
        const scalar th = si.get<scalar>("angle")*constant::mathematical::pi/180;
        if (!(mag(a) > 0 && th > 0 && th < constant::mathematical::twoPi))
        {
            FatalIOErrorInFunction(si) << "sectorImages: axis must be non-zero and angle in (0, 360) degrees"
                << exit(FatalIOError);
        }
        a /= mag(a);
        const tensor K(0, -a.z(), a.y(), a.z(), 0, -a.x(), -a.y(), a.x(), 0);   // cross-product matrix
        for (label s = 0; s < 2; ++s)
        {
            const scalar t = s == 0 ? th : -th;   // Rodrigues' rotation about a
            imgR_[s] = I + sin(t)*K + (1 - cos(t))*(K & K);
        }
        images_ = true;
    }
    voidFraction_ = voidFractionModel::New(*this, dict_.subDict("voidFraction"));
    dispersion_ = dispersionModel::New(*this, dict_.subOrEmptyDict("dispersion"));
    if (dispersion_.valid()) Info<< "turbulent dispersion: " << dispersion_->type() << endl;

    const dictionary deposit(dict_.subOrEmptyDict("deposit"));
    const word dm(deposit.lookupOrDefault<word>("model", "particles"));
    if (dm == "wallLayer")
    {
        layer_.reset(new wallLayer(mesh_, deposit, rho_.value()*nu_.value()));
    }
    else if (dm != "particles")
    {
        FatalIOErrorInFunction(dict_) << "deposit model must be particles or wallLayer, got " << dm << exit(FatalIOError);
    }

    const fileName history(mesh.time().globalPath()/"constant"/"depositHistory");
    if (isFile(history))
    {
        crystalFile st;
        readCrystals(history, true, histT_, histPos_, histD_, histId_, histCell_, st);
        Info<< "deposit history: " << returnReduce(histT_.size(), sumOp<label>()) << " crystals from " << history << endl;
    }

    const dictionary& fm = dict_.subDict("forceModels");
    for (const entry& e : fm)
    {
        if (!e.isDict())
        {
            FatalIOErrorInFunction(fm) << "forceModels entry " << e.keyword() << " must be a dictionary" << exit(FatalIOError);
        }
        forces_.append(particleForce::New(e.keyword(), *this, e.dict()).ptr());
        Info<< "particle force model: " << e.keyword() << endl;
    }
}


bool particleCloud::readCrystals(const fileName& f, bool timed, scalarField& tt, List<vector>& P, scalarField& D,
                                 labelList& I, labelList& C, crystalFile& st) const
{
    // a plain stream: OpenFOAM's tokenizer made reading the file the largest part of a rewrite
    std::ifstream is(f);
    std::string header;
    if (!std::getline(is, header))
    {
        FatalErrorInFunction << f << ": no first line (the crystal count N, optionally a generation)" << exit(FatalError);
    }
    std::istringstream hs(header);
    long n = -1;
    std::string gen;
    if (!(hs >> n) || n < 0)
    {
        FatalErrorInFunction << f << ": the first line must be the crystal count, got '" << header << "'" << exit(FatalError);
    }
    hs >> gen;   // none: a file written whole each time
    const bool append = !gen.empty() && gen == st.gen && n >= st.count && st.end > 0;
    DynamicList<scalar> t, d; DynamicList<vector> pos; DynamicList<label> id, cell;
    Map<label> known;
    if (append)
    {
        t.transfer(tt); pos.transfer(P); d.transfer(D); id.transfer(I); cell.transfer(C);
        is.seekg(st.end);
    }
    else
    {
        // a crystal read before (in I, P, C) at the same place keeps its cell: a rewrite adds a
        // few crystals, and locating all of them again made each rewrite cost O(deposit)
        forAll(I, k) known.set(I[k], k);
    }
    const char* form = timed ? "'t id x y z d'" : "'id x y z d'";
    scalar tPrev = append && timed && t.size() ? t.last() : -GREAT;
    for (label k = append ? st.count : 0; k < n; ++k)
    {
        scalar tk = 0, i = 0, x = 0, y = 0, z = 0, dk = 0;
        if (timed) is >> tk;
        is >> i >> x >> y >> z >> dk;
        if (is.fail())
        {
            FatalErrorInFunction << f << ": expected " << n << " lines of " << form << ", read " << k
                << exit(FatalError);
        }
        if (!(dk > 0))
        {
            FatalErrorInFunction << f << ": diameter of crystal " << label(i) << " must be > 0, got " << dk
                << exit(FatalError);
        }
        if (tk < tPrev)
        {
            FatalErrorInFunction << f << ": times must not decrease (line " << k + 2 << ")" << exit(FatalError);
        }
        tPrev = tk;
        const auto old = known.cfind(label(i + 0.5));
        const label c = old.found() && P[*old] == point(x, y, z) ? C[*old] : mesh_.findCell(point(x, y, z));
        if (c < 0) continue;   // on another rank (or outside the fluid)
        if (timed) t.append(tk);
        pos.append(point(x, y, z)); d.append(dk); id.append(label(i + 0.5)); cell.append(c);
    }
    const std::streamoff end = is.tellg();
    st.count = n; st.gen = gen; st.end = end > 0 ? end : 0;   // 0: read whole next time
    tt.transfer(t); P.transfer(pos); D.transfer(d); I.transfer(id); C.transfer(cell);
    return append;
}


void particleCloud::readDeposit()
{
    const scalar stamp = isFile(depositFile_) ? highResLastModified(depositFile_) : -1;
    const scalar now = mesh_.time().value();
    label active = histActive_;
    while (active < histT_.size() && histT_[active] <= now + 1e-9*mesh_.time().deltaTValue()) ++active;
    bool changed = stamp != depositStamp_ || active != histActive_;
    reduce(changed, orOp<bool>());   // the layer's update below is collective
    if (!changed) return;
    const label n0 = fileId_.size();
    bool grown = false;   // the file was appended to, and nothing else changed
    if (stamp != depositStamp_)
    {
        depositStamp_ = stamp;
        scalarField unused;
        if (stamp >= 0)
        {
            grown = readCrystals(depositFile_, false, unused, filePos_, fileD_, fileId_, fileCell_, depositRead_);
        }
        else { filePos_.clear(); fileD_.clear(); fileId_.clear(); fileCell_.clear(); depositRead_ = crystalFile(); }
    }
    grown = grown && active == histActive_ && histT_.empty() && layer_.valid();
    reduce(grown, andOp<bool>());
    if (grown)
    {
        // the layer takes the new crystals only (the same layer as an update with all of them)
        const label nn = fileId_.size() - n0;
        Info<< "deposit crystals: " << returnReduce(fileId_.size(), sumOp<label>()) << " (" << returnReduce(nn, sumOp<label>())
            << " added)" << endl;
        layer_->add(SubList<vector>(filePos_, nn, n0), SubList<scalar>(fileD_, nn, n0), SubList<label>(fileId_, nn, n0));
        return;
    }
    histActive_ = active;
    // the deposit: the file's crystals, then those of the history that have joined
    const label nf = fileId_.size(), nh = histActive_;
    depPos_.setSize(nf + nh); depD_.setSize(nf + nh); depId_.setSize(nf + nh); depCell_.setSize(nf + nh);
    for (label k = 0; k < nf; ++k)
    {
        depPos_[k] = filePos_[k]; depD_[k] = fileD_[k]; depId_[k] = fileId_[k]; depCell_[k] = fileCell_[k];
    }
    for (label k = 0; k < nh; ++k)
    {
        depPos_[nf + k] = histPos_[k]; depD_[nf + k] = histD_[k]; depId_[nf + k] = histId_[k]; depCell_[nf + k] = histCell_[k];
    }
    Info<< "deposit crystals: " << returnReduce(depId_.size(), sumOp<label>()) << " (" << returnReduce(nh, sumOp<label>())
        << " of constant/depositHistory)" << endl;
    if (layer_.valid())
    {
        // the layer holds them: none go to the particle arrays
        layer_->update(depPos_, depD_, depId_);
        depPos_.clear(); depD_.clear(); depId_.clear(); depCell_.clear();
    }
}


void particleCloud::toImage(label i, label s)
{
    const tensor& R = imgR_[s];
    pos_[i] = imgOrigin_ + (R & (pos_[i] - imgOrigin_));
    vel_[i] = R & vel_[i];
    omega_[i] = R & omega_[i];
    meanDrag_[i] = R & meanDrag_[i];
    imaged_[i] = s;
    ++nImaged_;
}


void particleCloud::setParticles(const List<scalar>& data, label stride)
{
    readDeposit();
    const label n = data.size()/stride;
    nExchanged_ = n;
    const label nd = depId_.size();
    pos_.setSize(n + nd); vel_.setSize(n + nd); omega_.setSize(n + nd); d_.setSize(n + nd); id_.setSize(n + nd);
    cell_.setSize(n + nd);
    meanDrag_.setSize(n + nd); meanSteps_.setSize(n + nd);
    meanDrag_ = Zero; meanSteps_ = 0;
    imaged_.setSize(n + nd); imaged_ = -1;
    nLost_ = 0; nImaged_ = 0;
    courant_ = 0;
    const scalar dt = mesh_.time().deltaTValue();
    for (label i = 0; i < n; ++i)
    {
        const scalar* q = &data[stride*i];
        if (relax_)
        {
            meanDrag_[i] = vector(q[11], q[12], q[13]);
            meanSteps_[i] = label(q[14] + 0.5);
        }
        pos_[i] = vector(q[0], q[1], q[2]);
        vel_[i] = vector(q[3], q[4], q[5]);
        omega_[i] = vector(q[6], q[7], q[8]);
        d_[i] = 2*q[9];
        id_[i] = label(q[10] + 0.5);
        // particles move less than a cell per exchange: try last exchange's cell first
        const label hint = id_[i] < prevCell_.size() ? prevCell_[id_[i]] : -1;
        cell_[i] = hint >= 0 ? findNear(pos_[i], hint) : -1;
        if (cell_[i] < 0) cell_[i] = mesh_.findCell(pos_[i]);
        for (label s = 0; images_ && cell_[i] < 0 && s < 2; ++s)
        {
            const label c = mesh_.findCell(imgOrigin_ + (imgR_[s] & (pos_[i] - imgOrigin_)));
            if (c >= 0) { toImage(i, s); cell_[i] = c; }
        }
        if (cell_[i] < 0) ++nLost_;
        else courant_ = max(courant_, mag(vel_[i])*dt/cbrt(mesh_.V()[cell_[i]]));
    }
    reduce(courant_, maxOp<scalar>());
    // dense by id (YADE ids are dense): no hashing or allocation per particle; only the entries
    // of the last exchange are reset, so the cost follows the particles present
    for (const label id : prevIds_) prevCell_[id] = -1;
    prevIds_ = SubList<label>(id_, n);
    for (label i = 0; i < n; ++i)
    {
        if (id_[i] >= prevCell_.size()) prevCell_.setSize(2*id_[i] + 1, -1);
        prevCell_[id_[i]] = cell_[i];
    }

    for (label k = 0; k < nd; ++k)
    {
        pos_[n + k] = depPos_[k]; vel_[n + k] = Zero; omega_[n + k] = Zero;
        d_[n + k] = depD_[k]; id_[n + k] = depId_[k]; cell_[n + k] = depCell_[k];
    }

    voidFraction_->compute(alphap_);
    nOverPacked_ = 0;
    forAll(alphap_, c)
    {
        scalar af = 1 - alphap_[c];
        if (af < alphaMin_) { af = alphaMin_; ++nOverPacked_; }
        alphaf_.primitiveFieldRef()[c] = twoWay_ ? af : 1;
    }
    alphaf_.correctBoundaryConditions();
}


const volVectorField& particleCloud::curlU() const
{
    if (!curlU_.valid()) curlU_ = fvc::curl(U_);
    return curlU_();
}


const volVectorField& particleCloud::gradP() const
{
    if (!gradP_.valid()) gradP_ = fvc::grad(p_);
    return gradP_();
}


const volTensorField& particleCloud::gradU() const
{
    if (!gradU_.valid()) gradU_ = fvc::grad(U_);
    return gradU_();
}


void particleCloud::requireWallDistance() const
{
    if (yWall_.valid()) return;
    const volScalarField& y = wallDist::New(mesh_).y();
    yWall_.reset(new volScalarField("yWallParticles", y));
    // the non-wall patches (zeroGradient) still hold the initial value: evaluate them, or the
    // gradient tilts towards the inlet and outlet
    yWall_->correctBoundaryConditions();
    const volVectorField g(fvc::grad(yWall_()));
    nWall_.reset(new volVectorField("nWallParticles", g/(mag(g) + dimensionedScalar("small", dimless, VSMALL))));
}


scalar particleCloud::wallDistance(label i, vector& n) const
{
    if (!yWall_.valid())
    {
        FatalErrorInFunction << "wallDistance before requireWallDistance" << abort(FatalError);
    }
    const label c = cell_[i];
    n = nWall_()[c];
    return yWall_()[c] + ((pos_[i] - mesh_.C()[c]) & n);
}


label particleCloud::findNear(const point& p, label hint) const
{
    // serial: face planes (exact for planar hex faces, cheaper than tets). Decomposed: the same
    // tet test as findCell, so exactly one rank owns a particle near a warped processor face
    const polyMesh::cellDecomposition mode = Pstream::parRun() ? polyMesh::CELL_TETS : polyMesh::FACE_PLANES;
    if (mesh_.pointInCell(p, hint, mode)) return hint;
    for (const label c : mesh_.cellCells()[hint])
    {
        if (mesh_.pointInCell(p, c, mode)) return c;
    }
    return -1;
}


void particleCloud::computeForces()
{
    for (particleForce& f : forces_) f.correct();

    const label n = size();
    Ufp_.setSize(n);
    if (velocityInterpolation_ == interpolation::cellPoint)
    {
        // OpenFOAM's cellPoint scheme, with one change: a point that an inlet and a wall share
        // takes the wall's value (OpenFOAM lets the first patch win, which puts the inlet's
        // near-wall velocity on the wall's edge). Collective: every rank runs this.
        tmp<pointVectorField> tpU = volPointInterpolation::New(mesh_).interpolate(U_);
        vectorField& pU = tpU.ref().primitiveFieldRef();
        forAll(U_.boundaryField(), patchi)
        {
            const fvPatch& fp = mesh_.boundary()[patchi];
            const fvPatchVectorField& Uw = U_.boundaryField()[patchi];
            if (!isA<wallFvPatch>(fp) || !Uw.fixesValue()) continue;
            const vectorField pv(primitivePatchInterpolation(fp.patch()).faceToPointInterpolate(Uw));
            const labelList& mp = fp.patch().meshPoints();
            forAll(mp, k) pU[mp[k]] = pv[k];
        }
        for (label i = 0; i < n; ++i)
        {
            if (cell_[i] < 0) { Ufp_[i] = Zero; continue; }
            const cellPointWeight cpw(mesh_, pos_[i], cell_[i]);
            const barycentric& w = cpw.weights();
            const triFace& fv = cpw.faceVertices();
            Ufp_[i] = U_[cell_[i]]*w[0] + pU[fv[0]]*w[1] + pU[fv[1]]*w[2] + pU[fv[2]]*w[3];
        }
    }
    else
    {
        for (label i = 0; i < n; ++i) Ufp_[i] = cell_[i] < 0 ? Zero : U_[cell_[i]];
    }
    if (dispersion_.valid())
    {
        // YADE's particles only: deposit crystals are at rest on the wall
        dispersion_->correct();
        const scalar dt = mesh_.time().deltaTValue();
        for (label i = 0; i < nExchanged_; ++i)
        {
            if (cell_[i] >= 0) Ufp_[i] += dispersion_->fluctuation(i, dt);
        }
    }
    F_.setSize(n); T_.setSize(n); beta_.setSize(n);
    scalarField& K = Kimp_.primitiveFieldRef();
    vectorField& S = Sexp_.primitiveFieldRef();
    K = 0; S = Zero;
    reactionSum_ = Zero;
    const scalarField& V = mesh_.V();
    for (label i = 0; i < n; ++i)
    {
        F_[i] = Zero; T_[i] = Zero; beta_[i] = 0;
        const label c = cell_[i];
        if (c < 0) continue;  // not on this rank (or lost): zero force, reported as not found
        particleForceContribution sum;
        for (const particleForce& f : forces_) f.add(i, sum);
        F_[i] = sum.force;
        T_[i] = sum.torque;
        beta_[i] = sum.beta;
        if (relax_ && meanSteps_[i] > 0)
        {
            // the fluid feels the drag the particle felt over the last interval (its mean), not
            // the drag at this exchange's velocity: as beta (u_f - v), v = u_f' - F/beta' the mean
            // velocity it implies (beta', u_f' sent at the last exchange; exact, both were held),
            // so beta stays implicit in the fluid; without them (new on this rank) explicitly
            const label id = id_[i];
            const scalar b0 = id < prevBeta_.size() ? prevBeta_[id] : -1;
            if (b0 > 0) sum.reaction += sum.beta*(vel_[i] - (prevUf_[id] - meanDrag_[i]/b0));
            else sum.reaction += meanDrag_[i] - sum.beta*(Ufp_[i] - vel_[i]);
        }
        reactionSum_ += sum.reaction;
        if (!twoWay_) continue;
        // fluid source: -reaction, with -beta*U implicit so that at the current U it is exactly
        // -reaction (the cell value, whatever velocity the models saw)
        K[c] += sum.beta/V[c];
        S[c] += (sum.beta*U_[c] - sum.reaction)/V[c];
    }
    sourceSum_ = sum((S - K*U_.primitiveField())*V);
    if (relax_)
    {
        for (const label id : prevRelaxIds_) prevBeta_[id] = -1;
        prevRelaxIds_ = SubList<label>(id_, nExchanged_);
        for (label i = 0; i < nExchanged_; ++i)
        {
            const label id = id_[i];
            if (id >= prevBeta_.size()) { prevBeta_.setSize(2*id + 1, -1); prevUf_.setSize(2*id + 1, Zero); }
            prevBeta_[id] = beta_[i];
            prevUf_[id] = Ufp_[i];
        }
    }
    // particles coupled at a seam image: what YADE gets back in the particle's own frame (the
    // fluid's sources stay at the image, where the sector holds the particle)
    for (label i = 0; nImaged_ && i < nExchanged_; ++i)
    {
        if (imaged_[i] < 0) continue;
        const tensor Rt = imgR_[imaged_[i]].T();
        F_[i] = Rt & F_[i]; T_[i] = Rt & T_[i]; Ufp_[i] = Rt & Ufp_[i];
    }
    Kimp_.correctBoundaryConditions();
    Sexp_.correctBoundaryConditions();
    // the shared fields are of this exchange only: not kept through the fluid step
    curlU_.clear(); gradP_.clear(); gradU_.clear();
}

vector particleCloud::depositFileForce() const
{
    vector D = Zero;
    for (label i = nExchanged_; i < F_.size(); ++i) D += F_[i];
    reduce(D, sumOp<vector>());
    if (layer_.valid())
    {
        D += gSum(layer_->K().primitiveField()*U_.primitiveField()*mesh_.V());
    }
    return D;
}


vector particleCloud::depositDrag() const
{
    // YADE's bodies at rest, then the deposit that is the fluid's alone
    vector D = Zero;
    for (label i = 0; i < nExchanged_; ++i)
    {
        if (cell_[i] >= 0 && magSqr(vel_[i]) == 0) D += F_[i];
    }
    return returnReduce(D, sumOp<vector>()) + depositFileForce();
}

} // End namespace Foam
