/*  Rotational drag torque on a sphere (Stokes): T = pi mu d^3 (curl(u_f)/2 - omega_p).
    Torque only; its reaction on the fluid is neglected (unresolved coupling).
*/
#ifndef rotationalDrag_H
#define rotationalDrag_H

#include "particleForce.H"
#include "volFields.H"

namespace Foam
{

class rotationalDragTorque : public particleForce
{
    const volVectorField* curlU_ = nullptr;   // the cloud's, for this exchange

public:
    TypeName("rotationalDrag");
    rotationalDragTorque(const particleCloud& cloud, const dictionary& coeffs) : particleForce(cloud, coeffs) {}
    void correct() override;
    void add(label i, particleForceContribution& c) const override;
};

} // End namespace Foam

#endif
