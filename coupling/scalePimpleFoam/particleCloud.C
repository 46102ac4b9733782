#include "particleCloud.H"
#include "treeDataCell.H"
#include "indexedOctree.H"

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

    voidFraction_ = voidFractionModel::New(*this, dict_.subDict("voidFraction"));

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


void particleCloud::setParticles(const List<scalar>& data)
{
    const label n = data.size()/yadeLink::nPrtData;
    pos_.setSize(n); vel_.setSize(n); omega_.setSize(n); d_.setSize(n); id_.setSize(n); cell_.setSize(n);
    nLost_ = 0;
    for (label i = 0; i < n; ++i)
    {
        const scalar* q = &data[yadeLink::nPrtData*i];
        pos_[i] = vector(q[0], q[1], q[2]);
        vel_[i] = vector(q[3], q[4], q[5]);
        omega_[i] = vector(q[6], q[7], q[8]);
        d_[i] = 2*q[9];
        id_[i] = label(q[10] + 0.5);
        // particles move less than a cell per exchange: try last exchange's cell first
        const label hint = id_[i] < prevCell_.size() ? prevCell_[id_[i]] : -1;
        cell_[i] = hint >= 0 ? findNear(pos_[i], hint) : -1;
        if (cell_[i] < 0) cell_[i] = mesh_.findCell(pos_[i]);
        if (cell_[i] < 0) ++nLost_;
    }
    // dense by id (YADE ids are dense): no hashing or allocation per particle; only the entries
    // of the last exchange are reset, so the cost follows the particles present
    for (const label id : prevIds_) prevCell_[id] = -1;
    prevIds_ = id_;
    for (label i = 0; i < n; ++i)
    {
        if (id_[i] >= prevCell_.size()) prevCell_.setSize(2*id_[i] + 1, -1);
        prevCell_[id_[i]] = cell_[i];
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
    F_.setSize(n); T_.setSize(n);
    scalarField& K = Kimp_.primitiveFieldRef();
    vectorField& S = Sexp_.primitiveFieldRef();
    K = 0; S = Zero;
    reactionSum_ = Zero;
    const scalarField& V = mesh_.V();
    for (label i = 0; i < n; ++i)
    {
        F_[i] = Zero; T_[i] = Zero;
        const label c = cell_[i];
        if (c < 0) continue;  // not on this rank (or lost): zero force, reported as not found
        particleForceContribution sum;
        for (const particleForce& f : forces_) f.add(i, sum);
        F_[i] = sum.force;
        T_[i] = sum.torque;
        reactionSum_ += sum.reaction;
        if (!twoWay_) continue;
        // fluid source: -reaction, with -beta*U implicit so that at U = U_f it is exactly -reaction
        K[c] += sum.beta/V[c];
        S[c] += (sum.beta*Uf(i) - sum.reaction)/V[c];
    }
    sourceSum_ = sum((S - K*U_.primitiveField())*V);
    Kimp_.correctBoundaryConditions();
    Sexp_.correctBoundaryConditions();
    // the shared fields are of this exchange only: not kept through the fluid step
    curlU_.clear(); gradP_.clear(); gradU_.clear();
}

} // End namespace Foam
