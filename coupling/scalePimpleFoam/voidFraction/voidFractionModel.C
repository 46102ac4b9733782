#include "voidFractionModel.H"
#include "particleCloud.H"
#include "fvm.H"
#include "addToRunTimeSelectionTable.H"

namespace Foam
{
defineTypeNameAndDebug(voidFractionModel, 0);
defineRunTimeSelectionTable(voidFractionModel, dictionary);
defineTypeNameAndDebug(centreCell, 0);
addToRunTimeSelectionTable(voidFractionModel, centreCell, dictionary);
defineTypeNameAndDebug(diffusionKernel, 0);
addToRunTimeSelectionTable(voidFractionModel, diffusionKernel, dictionary);

autoPtr<voidFractionModel> voidFractionModel::New(const particleCloud& cloud, const dictionary& dict)
{
    const word type(dict.get<word>("model"));
    auto cstrIter = dictionaryConstructorTablePtr_->cfind(type);
    if (!cstrIter.found())
    {
        FatalIOErrorInFunction(dict)
            << "Unknown voidFraction model " << type << " in couplingProperties" << nl
            << "Valid voidFraction models: " << dictionaryConstructorTablePtr_->sortedToc()
            << exit(FatalIOError);
    }
    Info<< "void fraction model: " << type << endl;
    return cstrIter()(cloud, dict);
}

void voidFractionModel::depositInHostCells(volScalarField& alphap) const
{
    scalarField& a = alphap.primitiveFieldRef();
    a = 0;
    const scalarField& V = cloud_.mesh().V();
    for (label i = 0; i < cloud_.size(); ++i)
    {
        const label c = cloud_.cell(i);
        if (c >= 0) a[c] += cloud_.volume(i)/V[c];
    }
    alphap.correctBoundaryConditions();
}

void centreCell::compute(volScalarField& alphap) const
{
    depositInHostCells(alphap);
}

diffusionKernel::diffusionKernel(const particleCloud& cloud, const dictionary& dict)
:
    voidFractionModel(cloud, dict),
    widthFactor_(dict.get<scalar>("widthFactor")),
    width_(dict.lookupOrDefault<scalar>("width", 0)),
    D_
    (
        IOobject("alphapDiffusivity", cloud.mesh().time().timeName(), cloud.mesh()),
        cloud.mesh(), dimensionedScalar("0", dimArea, 0), zeroGradientFvPatchScalarField::typeName
    )
{
    if (!(widthFactor_ > 0))
    {
        FatalIOErrorInFunction(dict) << "voidFraction widthFactor must be > 0, got " << widthFactor_ << exit(FatalIOError);
    }
    if (!(width_ >= 0))
    {
        FatalIOErrorInFunction(dict) << "voidFraction width must be >= 0 [m], got " << width_ << exit(FatalIOError);
    }
    D_.primitiveFieldRef() = 0.5*sqr(max(widthFactor_*cbrt(cloud.mesh().V().field()), width_));
    D_.correctBoundaryConditions();
}

void diffusionKernel::compute(volScalarField& alphap) const
{
    depositInHostCells(alphap);
    const volScalarField host("alphapHost", alphap);
    fvScalarMatrix eq(fvm::Sp(dimensionedScalar("1", dimless, 1), alphap) - fvm::laplacian(D_, alphap) == host);
    eq.solve(cloud_.mesh().solver("alphap"));
}

} // End namespace Foam
