/*  Saffman (1965) shear lift with the Mei (1992) correction:
      F = 1.615 d^2 sqrt(mu rho) (u_r x w)/sqrt(|w|) * f,  u_r = u_f - u_p,  w = curl(u_f),
      f = (1 - 0.3314 sqrt(b)) exp(-Re_p/10) + 0.3314 sqrt(b)   (Re_p <= 40)
        = 0.0524 sqrt(b Re_p)                                  (Re_p > 40),
      b = Re_w/(2 Re_p), Re_p = |u_r| d/nu, Re_w = |w| d^2/nu.
    Coefficient "Mei" (default true) switches the correction; without it f = 1 (pure Saffman).
    Its reaction goes to the fluid.
*/
#ifndef SaffmanMeiLift_H
#define SaffmanMeiLift_H

#include "particleForce.H"
#include "volFields.H"

namespace Foam
{

class SaffmanMeiLift : public particleForce
{
    const bool mei_;
    const volVectorField* curlU_ = nullptr;   // the cloud's, for this exchange

public:
    TypeName("SaffmanMeiLift");
    SaffmanMeiLift(const particleCloud& cloud, const dictionary& coeffs)
    : particleForce(cloud, coeffs), mei_(coeffs.lookupOrDefault<bool>("Mei", true)) {}
    //- Mei's factor f(Re_p, Re_w).
    static scalar meiFactor(scalar Rep, scalar Rew);
    void correct() override;
    void add(label i, particleForceContribution& c) const override;
};

} // End namespace Foam

#endif
