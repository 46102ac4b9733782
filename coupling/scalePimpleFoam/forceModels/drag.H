/*  Drag F = beta (u_f - u_p), beta = (pi/8) mu d (Cd Re), Re = |u_f - u_p| d / nu.
    The Cd law is the model type: MorsiAlexanderDrag (SPEC.md table) or SchillerNaumannDrag.
*/
#ifndef drag_H
#define drag_H

#include "particleForce.H"

namespace Foam
{

class dragForce : public particleForce
{
public:
    dragForce(const particleCloud& cloud, const dictionary& coeffs) : particleForce(cloud, coeffs) {}
    //- Cd*Re as a function of Re (finite as Re -> 0).
    virtual scalar CdRe(scalar Re) const = 0;
    void add(label i, particleForceContribution& c) const override;
};

class MorsiAlexanderDrag : public dragForce
{
public:
    TypeName("MorsiAlexanderDrag");
    MorsiAlexanderDrag(const particleCloud& cloud, const dictionary& coeffs) : dragForce(cloud, coeffs) {}
    scalar CdRe(scalar Re) const override;
};

class SchillerNaumannDrag : public dragForce
{
public:
    TypeName("SchillerNaumannDrag");
    SchillerNaumannDrag(const particleCloud& cloud, const dictionary& coeffs) : dragForce(cloud, coeffs) {}
    scalar CdRe(scalar Re) const override;
};

} // End namespace Foam

#endif
