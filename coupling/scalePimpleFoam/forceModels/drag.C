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
    else if (v == "GidaspowBlended") closure_ = voidage::GidaspowBlended;
    else
    {
        FatalIOErrorInFunction(coeffs) << "drag: unknown voidage closure " << v
            << "; valid: none DiFelice Gidaspow GidaspowBlended" << exit(FatalIOError);
    }
    const word w(coeffs.lookupOrDefault<word>("wallCorrection", "none"));
    if (w == "none") wall_ = wall::none;
    else if (w == "FaxenBrenner") wall_ = wall::FaxenBrenner;
    else
    {
        FatalIOErrorInFunction(coeffs) << "drag: unknown wallCorrection " << w
            << "; valid: none FaxenBrenner" << exit(FatalIOError);
    }
    minGap_ = coeffs.lookupOrDefault<scalar>("minGap", 0.1);
    if (!(minGap_ > 0))
    {
        FatalIOErrorInFunction(coeffs) << "drag: minGap (gap over radius) must be > 0, got " << minGap_
            << exit(FatalIOError);
    }
    if (wall_ != wall::none) cloud.requireWallDistance();
}


scalar dragForce::faxenParallel(scalar hOverA)
{
    const scalar k = 1/hOverA;
    return 1/(1 - 9.0/16*k + 1.0/8*pow3(k) - 45.0/256*pow4(k) - 1.0/16*pow5(k));
}


scalar dragForce::brennerNormal(scalar hOverA)
{
    // far away the series loses its digits to sinh(alpha)*small; the reflection form is exact
    // to O((a/h)^4) there
    if (hOverA > 100)
    {
        const scalar k = 1/hOverA;
        return 1/(1 - 9.0/8*k + 0.5*pow3(k));
    }
    const scalar al = acosh(hOverA);
    const scalar sa = sinh(al), s2a = sinh(2*al);
    scalar sum = 0;
    for (label n = 1; n < 100000; ++n)
    {
        const scalar m = 2*n + 1;
        if (m*al > 600) break;
        const scalar t = n*(n + 1.0)/((2*n - 1.0)*(2*n + 3.0))
            *((2*sinh(m*al) + m*s2a)/(4*sqr(sinh(0.5*m*al)) - sqr(m*sa)) - 1);
        sum += t;
        if (mag(t) < 1e-15*mag(sum)) break;
    }
    return 4.0/3*sa*sum;
}

scalar dragForce::beta(scalar ur, scalar d, scalar af) const
{
    const scalar nu = cloud_.nu();
    const scalar mu = cloud_.rho()*nu;
    const scalar pi = constant::mathematical::pi;
    const scalar Re = ur*d/nu;
    // Gidaspow's two branches, switched or blended
    const auto ergun = [&]() { return pi/6*pow3(d)*(150*(1 - af)*mu/(af*sqr(d)) + 1.75*cloud_.rho()*ur/d); };
    const auto wenYu = [&]() { return pi/8*mu*d*CdRe(af*Re)*pow(af, -2.65); };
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
            return af < 0.8 ? ergun() : wenYu();
        case voidage::GidaspowBlended:
        {
            // (1 - af) - 0.2 is the solid fraction past the switch
            const scalar psi = 0.5 + atan(262.5*(0.8 - af))/pi;
            return psi*ergun() + (1 - psi)*wenYu();
        }
    }
    return 0;
}

void dragForce::add(label i, particleForceContribution& c) const
{
    const vector ur = cloud_.Uf(i) - cloud_.velocity(i);
    const scalar b = beta(mag(ur), cloud_.diameter(i), cloud_.alphaf()[cloud_.cell(i)]);
    if (wall_ == wall::none)
    {
        c.force += b*ur;
        c.reaction += b*ur;
        c.beta += b;
        return;
    }
    vector n;
    const scalar a = 0.5*cloud_.diameter(i);
    const scalar hw = cloud_.wallDistance(i, n);
    const scalar h = max(hw, a*(1 + minGap_));
    const vector uf = cloud_.Uf(i), up = cloud_.velocity(i);
    const vector ufn = (uf & n)*n, upn = (up & n)*n;
    // the shear factor is finite at contact (no lubrication divergence): no floor but contact
    const scalar fs = shearParallel(max(hw, a)/a);
    const vector F = b*(fs*(uf - ufn) - faxenParallel(h/a)*(up - upn) + brennerNormal(h/a)*(ufn - upn));
    c.force += F;
    c.reaction += F;
    c.beta += b*fs;  // the implicit part; the rest of F is explicit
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
