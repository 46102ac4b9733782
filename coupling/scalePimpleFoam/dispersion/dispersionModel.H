/*  Turbulent dispersion: the fluctuation u' a particle sees on top of the RAS mean velocity, added
    to the fluid velocity the force models use (and the relaxed drag holds). Run-time selected in
    constant/couplingProperties: dispersion { model none | LangevinRAS; ... }. Without it a RAS
    flow carries crystals along its mean streamlines only and never to a wall by turbulence.

    LangevinRAS: each velocity component of the fluid seen is an Ornstein-Uhlenbeck process
    (Langevin model, the continuous random walk), variance sigma^2 = 2k/3 (isotropic) and
    Lagrangian time T_L = D/sigma^2, where D = nu_t/Sc_t is the turbulence model's own
    diffusivity (Sc_t, coefficient "Sct", default 0.9: T_L = 0.15 k/epsilon at C_mu = 0.09, the
    value Fluent's random-walk models use). The particle keeps u' held over a fluid step; what
    it is given is the exact mean of the process over that step, drawn jointly with the
    process's value at the step's end (Gaussian; moments of the integrated OU process), so a
    tracer's displacement has Taylor's (1921) variance 2 D [t - T_L (1 - exp(-t/T_L))] whatever
    the step is against T_L (holding the value at the step's start would give D times
    (a/2)(1+e)/(1-e), a = dt/T_L, e = exp(-a): +31% at a = 2). The state is kept per body id in units of sigma,
    so it follows the particle through cells of different k; a particle new to this rank starts
    from the stationary distribution. "drift" wellMixed (default) | none: where k and D vary a walk
    without drift collects tracers where they are small (at walls with wall functions: it
    over-predicts deposition), against Thomson's (1987) well-mixed condition. wellMixed gives
    the state w the drift grad(sigma) of the normalised Langevin equation (Wilson, Legg &
    Thomson 1983; exact well-mixed for steps << T_L: w relaxes to b = T_L grad(sigma)) and the
    particle the rest of the random displacement model's drift grad(D), weighted by 1 - g(a)
    (g = (1 - e^-a)/a, the part of a step's correlation the held sigma loses). To first order
    in the gradients a uniform suspension then has zero flux at any a = dt/T_L, for varying
    sigma and varying T_L (the state's mean at x is b - dt (sigma' g + sigma a' g_a)/(1 - e);
    the flux sigma g mu + (1-g) D' - (dt/2) (sigma^2 V(a))' cancels, V the interval mean's
    variance): what breaks it is a step comparable with k's length of variation (limit in
    scaledem/study/limits.py). Gradients: fvc::grad of the cell fields each exchange
    (tests/test_fluid.py checks uniform tracers stay uniform). "seed": the random
    generator's seed (each rank adds its number). "maxSigmas" c (default 6): the fluctuation given
    is clipped to c sigma in magnitude (the process itself is not), so a crystal's speed has a
    bound the capture model's swept check can use; at 6 it clips 7.5e-8 of the draws.
*/
#ifndef dispersionModel_H
#define dispersionModel_H

#include "fvCFD.H"
#include "Random.H"
#include "runTimeSelectionTables.H"

namespace Foam
{

class particleCloud;

class dispersionModel
{
protected:
    const particleCloud& cloud_;
    const dictionary coeffs_;

public:
    TypeName("dispersionModel");

    declareRunTimeSelectionTable
    (
        autoPtr, dispersionModel, dictionary,
        (const particleCloud& cloud, const dictionary& coeffs),
        (cloud, coeffs)
    );

    dispersionModel(const particleCloud& cloud, const dictionary& coeffs) : cloud_(cloud), coeffs_(coeffs) {}
    virtual ~dispersionModel() = default;

    //- The model named by dict's "model"; empty for none (nothing is built, nothing costs).
    static autoPtr<dispersionModel> New(const particleCloud& cloud, const dictionary& dict);

    //- Once per exchange on every rank, before the particles (collective field evaluations).
    virtual void correct() {}

    //- The fluctuation particle i sees over the coming fluid step dt (advances its state).
    virtual vector fluctuation(label i, scalar dt) = 0;
};


class LangevinRAS : public dispersionModel
{
    const scalar Sct_;
    const scalar maxSigmas_;
    Random rnd_;
    const volScalarField* k_ = nullptr;
    const volScalarField* nut_ = nullptr;
    const bool drift_;
    volVectorField gradSigma_, gradD_;   // this exchange's (zero with drift none)
    // by body id: the process's value in units of sigma, and the exchange that set it
    List<vector> w_;
    labelList seen_;
    label exchange_ = 0;

    static bool driftSwitch(const dictionary& coeffs);
    vector gauss() { return vector(rnd_.GaussNormal<scalar>(), rnd_.GaussNormal<scalar>(), rnd_.GaussNormal<scalar>()); }

public:
    TypeName("LangevinRAS");
    LangevinRAS(const particleCloud& cloud, const dictionary& coeffs);
    void correct() override;
    vector fluctuation(label i, scalar dt) override;

    //- Coefficients of the exact step of the unit OU process over a = dt/T_L: given w0,
    //  w1 = e w0 + s1 z1 and the step's mean m = g w0 + c z1 + s2 z2 (z1, z2 standard normal).
    static void stepCoefficients(scalar a, scalar& e, scalar& s1, scalar& g, scalar& c, scalar& s2);
};

} // End namespace Foam

#endif
