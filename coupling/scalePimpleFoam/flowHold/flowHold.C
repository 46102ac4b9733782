#include "flowHold.H"

namespace Foam
{

flowHold::flowHold(const dictionary& cp)
:
    dpChange_(cp.subOrEmptyDict("flowHold").lookupOrDefault<scalar>("dpChange", 0)),
    settle_(cp.subOrEmptyDict("flowHold").lookupOrDefault<scalar>("settle", 1e-4))
{
    if (dpChange_ < 0 || !(settle_ > 0))
    {
        FatalIOErrorInFunction(cp) << "flowHold: dpChange must be >= 0 and settle > 0, got dpChange "
            << dpChange_ << ", settle " << settle_ << exit(FatalIOError);
    }
    if (enabled())
    {
        Info<< "flowHold: flow held until the deposit's drag changes by " << dpChange_ << " dp A; solved until dp settles to "
            << settle_ << " per step" << endl;
    }
}


bool flowHold::solve(const vector& depositDrag, scalar dpA)
{
    if (!enabled() || settling_ || !(mag(dpA) > VSMALL))
    {
        ++nSolved_;
        return true;
    }
    if (refPending_)
    {
        // the drag in the settled flow, before the deposit changes it
        dragRef_ = depositDrag;
        refPending_ = false;
    }
    if (mag(depositDrag - dragRef_) > dpChange_*mag(dpA))
    {
        settling_ = true;
        ++nSolved_;
        return true;
    }
    ++nHeld_;
    return false;
}


void flowHold::solved(scalar dp)
{
    if (enabled() && settling_ && mag(dp - dpPrev_) <= settle_*mag(dp))
    {
        settling_ = false;
        refPending_ = true;
    }
    dpPrev_ = dp;
}

} // End namespace Foam
