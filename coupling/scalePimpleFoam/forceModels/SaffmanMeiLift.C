#include "SaffmanMeiLift.H"
#include "particleCloud.H"
#include "addToRunTimeSelectionTable.H"

namespace Foam
{
defineTypeNameAndDebug(SaffmanMeiLift, 0);
addToRunTimeSelectionTable(particleForce, SaffmanMeiLift, dictionary);

scalar SaffmanMeiLift::meiFactor(scalar Rep, scalar Rew)
{
    const scalar b = 0.5*Rew/max(Rep, VSMALL);
    if (Rep <= 40)
    {
        return (1 - 0.3314*sqrt(b))*exp(-0.1*Rep) + 0.3314*sqrt(b);
    }
    return 0.0524*sqrt(b*Rep);
}

void SaffmanMeiLift::correct()
{
    curlU_ = &cloud_.curlU();
}

void SaffmanMeiLift::add(label i, particleForceContribution& c) const
{
    const vector w = (*curlU_)[cloud_.cell(i)];
    const vector ur = cloud_.Uf(i) - cloud_.velocity(i);
    const scalar magW = mag(w), magUr = mag(ur);
    if (magW < VSMALL || magUr < VSMALL) return;
    const scalar d = cloud_.diameter(i), nu = cloud_.nu(), rho = cloud_.rho();
    const scalar f = mei_ ? meiFactor(magUr*d/nu, magW*sqr(d)/nu) : 1.0;
    const vector F = 1.615*sqr(d)*sqrt(rho*nu*rho)*(ur ^ w)/sqrt(magW)*f;
    c.force += F;
    c.reaction += F;
}
}
