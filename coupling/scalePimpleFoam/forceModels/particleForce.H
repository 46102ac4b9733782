/*  Base of the run-time selectable fluid-to-particle force models. Each model is named in
    constant/couplingProperties (forceModels { <type> { coeffs } ... }); a model that is not
    listed is never constructed and costs nothing.
*/
#ifndef particleForce_H
#define particleForce_H

#include "dictionary.H"
#include "runTimeSelectionTables.H"
#include "autoPtr.H"
#include "vector.H"

namespace Foam
{

class particleCloud;

//- What one model contributes for one particle.
struct particleForceContribution
{
    vector force = Zero;      // on the particle [N]
    vector torque = Zero;     // on the particle [N m]
    vector reaction = Zero;   // part of force whose reaction goes to the fluid [N]
    scalar beta = 0;          // drag coefficient of the implicit part: F_drag = beta (u_f - u_p) [kg/s]
};

class particleForce
{
protected:
    const particleCloud& cloud_;
    const dictionary coeffs_;

public:
    TypeName("particleForce");

    declareRunTimeSelectionTable
    (
        autoPtr, particleForce, dictionary,
        (const particleCloud& cloud, const dictionary& coeffs),
        (cloud, coeffs)
    );

    particleForce(const particleCloud& cloud, const dictionary& coeffs)
    : cloud_(cloud), coeffs_(coeffs) {}

    virtual ~particleForce() = default;

    static autoPtr<particleForce> New(const word& type, const particleCloud& cloud, const dictionary& coeffs);

    //- Once per exchange on every rank, before the particle loop: where a model takes the
    //  cloud's shared fields (curlU, gradP, gradU), whose evaluation is collective.
    virtual void correct() {}

    //- Adds this model's force/torque on particle i.
    virtual void add(label i, particleForceContribution& c) const = 0;
};

} // End namespace Foam

#endif
