#include "drag.H"
#include "particleCloud.H"
#include "addToRunTimeSelectionTable.H"

namespace Foam
{
defineTypeNameAndDebug(MorsiAlexanderDrag, 0);
addToRunTimeSelectionTable(particleForce, MorsiAlexanderDrag, dictionary);
defineTypeNameAndDebug(SchillerNaumannDrag, 0);
addToRunTimeSelectionTable(particleForce, SchillerNaumannDrag, dictionary);

void dragForce::add(label i, particleForceContribution& c) const
{
    const vector ur = cloud_.Uf(i) - cloud_.velocity(i);
    const scalar d = cloud_.diameter(i);
    const scalar nu = cloud_.nu();
    const scalar Re = mag(ur)*d/nu;
    const scalar beta = constant::mathematical::pi/8*cloud_.rho()*nu*d*CdRe(Re);
    c.force += beta*ur;
    c.reaction += beta*ur;
    c.beta += beta;
}

// Morsi & Alexander (1972): Cd = a1 + a2/Re + a3/Re^2, so Cd*Re = a1 Re + a2 + a3/Re.
scalar MorsiAlexanderDrag::CdRe(scalar Re) const
{
    static const scalar tab[8][4] =
    {   // upper Re bound, a1, a2, a3
        {0.1,    0,      24,       0},
        {1,      3.690,  22.73,    0.0903},
        {10,     1.222,  29.1667,  -3.8889},
        {100,    0.6167, 46.50,    -116.67},
        {1000,   0.3644, 98.33,    -2778},
        {5000,   0.357,  148.62,   -47500},
        {10000,  0.46,   -490.546, 578700},
        {GREAT,  0.5191, -1662.5,  5416700}
    };
    int k = 0;
    while (Re >= tab[k][0] && k < 7) ++k;
    if (k == 0) return tab[0][2];
    return tab[k][1]*Re + tab[k][2] + tab[k][3]/Re;
}

// Schiller & Naumann (1933): Cd = 24/Re (1 + 0.15 Re^0.687) below Re = 1000, 0.44 above.
scalar SchillerNaumannDrag::CdRe(scalar Re) const
{
    return Re < 1000 ? 24*(1 + 0.15*pow(Re, 0.687)) : 0.44*Re;
}
}
