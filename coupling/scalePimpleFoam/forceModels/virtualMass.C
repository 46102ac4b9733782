#include "virtualMass.H"
#include "particleCloud.H"
#include "addToRunTimeSelectionTable.H"

namespace Foam
{
defineTypeNameAndDebug(virtualMassForce, 0);
addToRunTimeSelectionTable(particleForce, virtualMassForce, dictionary);

virtualMassForce::virtualMassForce(const particleCloud& cloud, const dictionary& coeffs)
:
    particleForce(cloud, coeffs),
    Cvm_(coeffs.lookupOrDefault<scalar>("Cvm", 0.5))
{
    if (!(Cvm_ >= 0))
    {
        FatalIOErrorInFunction(coeffs) << "virtualMass Cvm must be >= 0, got " << Cvm_ << exit(FatalIOError);
    }
}

void virtualMassForce::correct()
{
    const volVectorField& U = cloud_.U();
    const scalar t = cloud_.mesh().time().value();
    const scalar dt = t - tPrev_;
    // U.oldTime() is not usable here: time has advanced but U is not solved yet, so the
    // derivative comes from our own copy of the previous exchange's field.
    DUDt_ = U & cloud_.gradU();
    if (Uprev_.valid() && dt > 0)
    {
        DUDt_.ref() += (U - Uprev_())/dimensionedScalar("dt", dimTime, dt);
        Uprev_() = U;
    }
    else
    {
        Uprev_.reset(new volVectorField(IOobject("Uprev", U.time().timeName(), U.mesh()), U));
    }

    const label n = cloud_.size();
    dupdt_.setSize(n);
    for (label i = 0; i < n; ++i)
    {
        const label id = cloud_.id(i);
        if (id >= prevSeen_.size())
        {
            prevSeen_.setSize(2*id + 1, -1);
            prevVel_.setSize(2*id + 1, vector::zero);
        }
        const bool known = exchange_ > 0 && prevSeen_[id] == exchange_ - 1 && dt > 0;
        dupdt_[i] = known ? (cloud_.velocity(i) - prevVel_[id])/dt : vector::zero;
        prevVel_[id] = cloud_.velocity(i);
        prevSeen_[id] = exchange_;
    }
    ++exchange_;
    tPrev_ = t;
}

void virtualMassForce::add(label i, particleForceContribution& c) const
{
    const vector F = Cvm_*cloud_.rho()*cloud_.volume(i)*(DUDt_()[cloud_.cell(i)] - dupdt_[i]);
    c.force += F;
    c.reaction += F;
}
}
