#include "dispersionModel.H"
#include "particleCloud.H"
#include "addToRunTimeSelectionTable.H"

namespace Foam
{
defineTypeNameAndDebug(dispersionModel, 0);
defineRunTimeSelectionTable(dispersionModel, dictionary);
defineTypeNameAndDebug(LangevinRAS, 0);
addToRunTimeSelectionTable(dispersionModel, LangevinRAS, dictionary);

autoPtr<dispersionModel> dispersionModel::New(const particleCloud& cloud, const dictionary& dict)
{
    const word type(dict.lookupOrDefault<word>("model", "none"));
    if (type == "none") return autoPtr<dispersionModel>();
    auto cstrIter = dictionaryConstructorTablePtr_->cfind(type);
    if (!cstrIter.found())
    {
        FatalIOErrorInFunction(dict)
            << "Unknown dispersion model " << type << " in couplingProperties dispersion" << nl
            << "Valid dispersion models: none " << dictionaryConstructorTablePtr_->sortedToc()
            << exit(FatalIOError);
    }
    return cstrIter()(cloud, dict);
}


LangevinRAS::LangevinRAS(const particleCloud& cloud, const dictionary& coeffs)
:
    dispersionModel(cloud, coeffs),
    Sct_(coeffs.lookupOrDefault<scalar>("Sct", 0.9)),
    maxSigmas_(coeffs.lookupOrDefault<scalar>("maxSigmas", 6)),
    rnd_(coeffs.lookupOrDefault<label>("seed", 1) + 7919*Pstream::myProcNo()),
    drift_(driftSwitch(coeffs)),
    gradSigma_(IOobject("dispersionGradSigma", cloud.mesh().time().timeName(), cloud.mesh()), cloud.mesh(),
               dimensionedVector(dimless/dimTime, Zero)),
    gradD_(IOobject("dispersionGradD", cloud.mesh().time().timeName(), cloud.mesh()), cloud.mesh(),
           dimensionedVector(dimVelocity, Zero))
{
    if (!(Sct_ > 0))
    {
        FatalIOErrorInFunction(coeffs) << "dispersion LangevinRAS: Sct (turbulent Schmidt number) must be > 0, got "
            << Sct_ << exit(FatalIOError);
    }
    if (!(maxSigmas_ > 0))
    {
        FatalIOErrorInFunction(coeffs) << "dispersion LangevinRAS: maxSigmas must be > 0, got " << maxSigmas_
            << exit(FatalIOError);
    }
    const fvMesh& mesh = cloud.mesh();
    if (!mesh.foundObject<volScalarField>("k") || !mesh.foundObject<volScalarField>("nut"))
    {
        FatalIOErrorInFunction(coeffs) << "dispersion LangevinRAS needs a RAS turbulence model (fields k and nut);"
            << " this case has none (simulationType laminar?)" << exit(FatalIOError);
    }
    k_ = &mesh.lookupObject<volScalarField>("k");
    nut_ = &mesh.lookupObject<volScalarField>("nut");
}


bool LangevinRAS::driftSwitch(const dictionary& coeffs)
{
    const word d(coeffs.lookupOrDefault<word>("drift", "wellMixed"));
    if (d != "wellMixed" && d != "none")
    {
        FatalIOErrorInFunction(coeffs) << "dispersion LangevinRAS: unknown drift " << d
            << "; valid: wellMixed none" << exit(FatalIOError);
    }
    return d == "wellMixed";
}


void LangevinRAS::correct()
{
    ++exchange_;
    if (!drift_) return;
    // collective (processor patches): every rank calls correct() each exchange
    gradSigma_ = fvc::grad(sqrt(2.0/3*max(*k_, dimensionedScalar("zero", k_->dimensions(), 0.0))));
    gradD_ = fvc::grad(max(*nut_, dimensionedScalar("zero", nut_->dimensions(), 0.0))/Sct_);
}


void LangevinRAS::stepCoefficients(scalar a, scalar& e, scalar& s1, scalar& g, scalar& c, scalar& s2)
{
    // integrated OU process over a (time in T_L, unit variance): Var(w1) = 1 - e^2,
    // E[m | w0] = w0 (1 - e)/a, Var(m) = (2a - 3 + 4e - e^2)/a^2, Cov(m, w1) = (1 - e)^2/a
    e = exp(-a);
    s1 = sqrt(max(1 - e*e, 0.0));
    g = a > 1e-8 ? -expm1(-a)/a : 1 - 0.5*a;
    if (a < 1e-3)
    {
        // the difference loses its digits; sqrt(a/6) is exact to 5e-8 here
        c = s1 > 0 ? sqr(-expm1(-a))/(a*s1) : 0;
        s2 = sqrt(a/6);
        return;
    }
    const scalar varM = (2*a - 3 + 4*e - e*e)/(a*a);
    c = sqr(-expm1(-a))/(a*s1);
    s2 = sqrt(max(varM - c*c, 0.0));
}


vector LangevinRAS::fluctuation(label i, scalar dt)
{
    const label cell = cloud_.cell(i);
    const scalar k = max((*k_)[cell], 0.0);
    const scalar D = max((*nut_)[cell], 0.0)/Sct_;
    const scalar sig2 = 2.0/3*k;
    const label id = cloud_.id(i);
    if (id >= w_.size()) { w_.setSize(2*id + 1, Zero); seen_.setSize(2*id + 1, -1); }
    vector w0 = seen_[id] == exchange_ - 1 ? w_[id] : gauss();
    seen_[id] = exchange_;
    if (!(sig2 > 0 && D > 0))
    {
        w_[id] = w0;
        return Zero;
    }
    const scalar sigma = sqrt(sig2), TL = D/sig2;
    // the state relaxes to b (zero without drift): the exact OU step about b
    const vector b = TL*gradSigma_[cell];
    scalar e, s1, g, c, s2;
    stepCoefficients(dt/TL, e, s1, g, c, s2);
    const vector z1 = gauss(), z2 = gauss();
    w_[id] = b + e*(w0 - b) + s1*z1;
    const vector m = b + g*(w0 - b) + c*z1 + s2*z2;
    vector u = sigma*m + (1 - g)*(gradD_[cell] - sigma*b);
    // the bound the capture model's swept check relies on: |u'| <= maxSigmas sigma
    const scalar mu = mag(u);
    if (mu > maxSigmas_*sigma) u *= maxSigmas_*sigma/mu;
    return u;
}

} // End namespace Foam
