#include "rotationalDrag.H"
#include "particleCloud.H"
#include "addToRunTimeSelectionTable.H"

namespace Foam
{
defineTypeNameAndDebug(rotationalDragTorque, 0);
addToRunTimeSelectionTable(particleForce, rotationalDragTorque, dictionary);

void rotationalDragTorque::correct()
{
    curlU_ = &cloud_.curlU();
}

void rotationalDragTorque::add(label i, particleForceContribution& c) const
{
    const scalar d = cloud_.diameter(i);
    const scalar mu = cloud_.rho()*cloud_.nu();
    c.torque += constant::mathematical::pi*mu*pow3(d)*(0.5*(*curlU_)[cloud_.cell(i)] - cloud_.omega(i));
}
}
