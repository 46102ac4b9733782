#include "pressureGradient.H"
#include "particleCloud.H"
#include "uniformDimensionedFields.H"
#include "addToRunTimeSelectionTable.H"

namespace Foam
{
defineTypeNameAndDebug(pressureGradientForce, 0);
addToRunTimeSelectionTable(particleForce, pressureGradientForce, dictionary);

pressureGradientForce::pressureGradientForce(const particleCloud& cloud, const dictionary& coeffs)
:
    particleForce(cloud, coeffs),
    g_(cloud.mesh().time().lookupObject<uniformDimensionedVectorField>("g").value())
{}

void pressureGradientForce::correct()
{
    gradP_ = &cloud_.gradP();
}

void pressureGradientForce::add(label i, particleForceContribution& c) const
{
    c.force -= cloud_.volume(i)*cloud_.rho()*((*gradP_)[cloud_.cell(i)] + g_);
}
}
