#include "particleForce.H"

namespace Foam
{
defineTypeNameAndDebug(particleForce, 0);
defineRunTimeSelectionTable(particleForce, dictionary);

autoPtr<particleForce> particleForce::New(const word& type, const particleCloud& cloud, const dictionary& coeffs)
{
    auto cstrIter = dictionaryConstructorTablePtr_->cfind(type);
    if (!cstrIter.found())
    {
        FatalIOErrorInFunction(coeffs)
            << "Unknown force model " << type << " in couplingProperties forceModels" << nl
            << "Valid force models: " << dictionaryConstructorTablePtr_->sortedToc()
            << exit(FatalIOError);
    }
    return cstrIter()(cloud, coeffs);
}
}
