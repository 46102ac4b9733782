/*  flowHold: the flow solved at the deposit's pace (couplingProperties
        flowHold { dpChange 0.005; settle 1e-4; }   // dpChange 0: solved at every step
    ).
    The deposit changes over seconds, the fluid step is microseconds: between deposit changes the
    PIMPLE step is skipped (U and p held; the particles still get their forces from the held flow
    at every exchange) and solved again once the deposit's drag on the fluid has changed by more
    than dpChange x (dp x A) since the flow last settled, dp the last solved pressure drop, A the
    area of the first pressure-drop patch: the relative change of dp the new drag alone would make.
    From then the flow is solved at every step until dp changes by less than settle (relative) in
    one step, and held again.
    Deposit: the particles at rest (YADE's static bodies, the crystals of constant/depositCrystals)
    and the wall layer (its resistance at the held velocity). Held, the flow does not feel the
    particles in flight change (4-way coupling frozen between solves): for dilute flight only.
*/
#ifndef flowHold_H
#define flowHold_H

#include "fvCFD.H"

namespace Foam
{

class flowHold
{
    const scalar dpChange_;
    const scalar settle_;
    bool settling_ = true;     // solve until dp settles (from the start)
    bool refPending_ = false;  // take the reference drag at the first held exchange
    vector dragRef_ = Zero;
    scalar dpPrev_ = 0;
    label nHeld_ = 0, nSolved_ = 0;

public:
    explicit flowHold(const dictionary& couplingProperties);

    bool enabled() const { return dpChange_ > 0; }

    //- Solve the flow this step? depositDrag: the deposit's drag this exchange (all ranks), dpA:
    //  the last solved pressure drop times the patch area [N].
    bool solve(const vector& depositDrag, scalar dpA);

    //- After a solved step: dp of this step.
    void solved(scalar dp);

    label nHeld() const { return nHeld_; }
    label nSolved() const { return nSolved_; }
};

} // End namespace Foam

#endif
