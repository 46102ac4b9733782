#include "drag.H"
#include "particleCloud.H"
#include "addToRunTimeSelectionTable.H"

namespace Foam
{
defineTypeNameAndDebug(MorsiAlexanderDrag, 0);
addToRunTimeSelectionTable(particleForce, MorsiAlexanderDrag, dictionary);
defineTypeNameAndDebug(SchillerNaumannDrag, 0);
addToRunTimeSelectionTable(particleForce, SchillerNaumannDrag, dictionary);

dragForce::dragForce(const particleCloud& cloud, const dictionary& coeffs)
:
    particleForce(cloud, coeffs)
{
    const word v(coeffs.lookupOrDefault<word>("voidage", "none"));
    if (v == "none") closure_ = voidage::none;
    else if (v == "DiFelice") closure_ = voidage::DiFelice;
    else if (v == "Gidaspow") closure_ = voidage::Gidaspow;
    else
    {
        FatalIOErrorInFunction(coeffs) << "drag: unknown voidage closure " << v
            << "; valid: none DiFelice Gidaspow" << exit(FatalIOError);
    }
}

scalar dragForce::beta(scalar ur, scalar d, scalar af) const
{
    const scalar nu = cloud_.nu();
    const scalar mu = cloud_.rho()*nu;
    const scalar pi = constant::mathematical::pi;
    const scalar Re = ur*d/nu;
    switch (closure_)
    {
        case voidage::none:
            return pi/8*mu*d*CdRe(Re);
        case voidage::DiFelice:
        {
            const scalar Res = max(af*Re, SMALL);
            const scalar chi = 3.7 - 0.65*exp(-0.5*sqr(1.5 - log10(Res)));
            return pi/8*mu*d*CdRe(Res)*pow(af, 1 - chi);
        }
        case voidage::Gidaspow:
            if (af < 0.8)
            {
                return pi/6*pow3(d)*(150*(1 - af)*mu/(af*sqr(d)) + 1.75*cloud_.rho()*ur/d);
            }
            return pi/8*mu*d*CdRe(af*Re)*pow(af, -2.65);
    }
    return 0;
}

void dragForce::add(label i, particleForceContribution& c) const
{
    const vector ur = cloud_.Uf(i) - cloud_.velocity(i);
    const scalar b = beta(mag(ur), cloud_.diameter(i), cloud_.alphaf()[cloud_.cell(i)]);
    c.force += b*ur;
    c.reaction += b*ur;
    c.beta += b;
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
