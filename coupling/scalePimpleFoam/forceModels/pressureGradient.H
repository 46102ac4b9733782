/*  Pressure-gradient force including buoyancy: F = -V_p grad(p_total)
    = -V_p rho_f (grad p_kinematic + g), p without its hydrostatic part. Its reaction is already in
    the fluid's -alpha_f grad p term, so it is not fed back (model A of Anderson & Jackson).
*/
#ifndef pressureGradient_H
#define pressureGradient_H

#include "particleForce.H"
#include "volFields.H"

namespace Foam
{

class pressureGradientForce : public particleForce
{
    const volVectorField* gradP_ = nullptr;   // the cloud's, for this exchange
    vector g_;

public:
    TypeName("pressureGradient");
    pressureGradientForce(const particleCloud& cloud, const dictionary& coeffs);
    void correct() override;
    void add(label i, particleForceContribution& c) const override;
};

} // End namespace Foam

#endif
