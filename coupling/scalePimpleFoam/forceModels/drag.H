/*  Drag F = beta (u_f - u_p). The single-particle Cd law is the model type (MorsiAlexanderDrag,
    SPEC.md table, or SchillerNaumannDrag); the dense-regime correction is the coefficient
    "voidage" (none | DiFelice | Gidaspow | GidaspowBlended), evaluated with alpha_f of the particle's cell:
      none:      beta = (pi/8) mu d CdRe(Re),             Re   = |u_f - u_p| d / nu
      DiFelice:  beta = (pi/8) mu d CdRe(Re_s) af^(1-chi), Re_s = af Re,
                 chi = 3.7 - 0.65 exp(-(1.5 - log10 Re_s)^2/2)          (Di Felice 1994)
      Gidaspow:  af < 0.8: Ergun, beta = V_p (150 (1-af) mu/(af d^2) + 1.75 rho |u_f - u_p|/d);
                 af >= 0.8: Wen & Yu, beta = (pi/8) mu d CdRe(Re_s) af^(-2.65)  (Gidaspow 1994);
                 the switch jumps: Ergun over Wen & Yu at af = 0.8 is 1.12-1.16 for Re <= 1, 1.06 at
                 10, 1.7 at 100, 3.2-4.0 at 1e3-1e5 (tests/test_fluid.py)
      GidaspowBlended: psi Ergun + (1 - psi) Wen & Yu, psi = 1/2 + atan(262.5 (0.8 - af))/pi
                 (Lu Huilin & Gidaspow 2003): continuous, Ergun in a packed bed
    u_f is the interstitial velocity; the pressure-gradient force is a separate model, so in a
    fixed bed af grad p balances the drag per volume (model A).
    Coefficient "wallCorrection" (none | FaxenBrenner) applies the single-plane-wall Stokes factors
    of the nearest wall, k = a/h (a radius, h the centre's distance to the wall, never below
    a (1 + minGap) for f_t and f_n, never below a for f_s), with u_f and u_p split along (t)
    and across (n) the wall:
      F_t = beta (f_s u_f,t - f_t u_p,t),  F_n = beta f_n (u_f,n - u_p,n)
      f_t = 1/(1 - 9/16 k + 1/8 k^3 - 45/256 k^4 - 1/16 k^5)   sphere moving along a wall (Faxen 1923)
      f_s = 1 + 9/16 k                                           held sphere in the wall's shear flow
                                                                 (Goldman, Cox & Brenner 1967, far
                                                                 field; 1.5625 at contact, exact 1.7005)
      f_n = Brenner (1961)'s exact series in alpha = acosh(h/a)
    The fluid part assumes the wall is at rest and the flow vanishes on it (use it with
    velocityInterpolation cellPoint, which gives u_f at the centre). "minGap" (gap over radius,
    default 0.1) stands for the roughness that cuts the lubrication divergence at contact and
    bounds the factors (f_t 2.4, f_n 11.5 at 0.1). The drag is held over a fluid step: where the
    dense closure already gives beta dt_f/m near 1 (a DTB wall cell at alpha_f 0.3), the factor
    pushes it past the explicit limit 2 and crystals can be flung through the wall (README).
*/
#ifndef drag_H
#define drag_H

#include "particleForce.H"

namespace Foam
{

class dragForce : public particleForce
{
public:
    enum class voidage { none, DiFelice, Gidaspow, GidaspowBlended };
    enum class wall { none, FaxenBrenner };

private:
    voidage closure_;
    wall wall_;
    scalar minGap_;

public:
    dragForce(const particleCloud& cloud, const dictionary& coeffs);
    //- Cd*Re as a function of Re (finite as Re -> 0).
    virtual scalar CdRe(scalar Re) const = 0;
    //- beta [kg/s] for slip speed ur at fluid fraction af.
    scalar beta(scalar ur, scalar d, scalar af) const;
    void add(label i, particleForceContribution& c) const override;
    //- Faxen's factor for translation parallel to a plane wall at h/a.
    static scalar faxenParallel(scalar hOverA);
    //- Factor of the force on a held sphere in the shear flow along a plane wall at h/a.
    static scalar shearParallel(scalar hOverA) { return 1 + 9.0/16/hOverA; }
    //- Brenner's factor for translation normal to a plane wall at h/a.
    static scalar brennerNormal(scalar hOverA);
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
