/*  Drag F = beta (u_f - u_p). The single-particle Cd law is the model type (MorsiAlexanderDrag,
    SPEC.md table, or SchillerNaumannDrag); the dense-regime correction is the coefficient
    "voidage" (none | DiFelice | Gidaspow), evaluated with alpha_f of the particle's cell:
      none:      beta = (pi/8) mu d CdRe(Re),             Re   = |u_f - u_p| d / nu
      DiFelice:  beta = (pi/8) mu d CdRe(Re_s) af^(1-chi), Re_s = af Re,
                 chi = 3.7 - 0.65 exp(-(1.5 - log10 Re_s)^2/2)          (Di Felice 1994)
      Gidaspow:  af < 0.8: Ergun, beta = V_p (150 (1-af) mu/(af d^2) + 1.75 rho |u_f - u_p|/d);
                 af >= 0.8: Wen & Yu, beta = (pi/8) mu d CdRe(Re_s) af^(-2.65)  (Gidaspow 1994)
    u_f is the interstitial velocity; the pressure-gradient force is a separate model, so in a
    fixed bed af grad p balances the drag per volume (model A).
*/
#ifndef drag_H
#define drag_H

#include "particleForce.H"

namespace Foam
{

class dragForce : public particleForce
{
public:
    enum class voidage { none, DiFelice, Gidaspow };

private:
    voidage closure_;

public:
    dragForce(const particleCloud& cloud, const dictionary& coeffs);
    //- Cd*Re as a function of Re (finite as Re -> 0).
    virtual scalar CdRe(scalar Re) const = 0;
    //- beta [kg/s] for slip speed ur at fluid fraction af.
    scalar beta(scalar ur, scalar d, scalar af) const;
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
