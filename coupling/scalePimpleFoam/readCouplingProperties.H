// constant/couplingProperties, read once: the solver's settings below, and the cloud's
// (alphaMin, voidFraction, forceModels), which keeps a reference to it.
const IOdictionary couplingProperties
(
    IOobject("couplingProperties", runTime.constant(), mesh, IOobject::MUST_READ, IOobject::NO_WRITE)
);
// d(alpha_f)/dt in continuity: the fluid displaced by particles. A crystal injected inside
// the mesh, or moving its volume to the next cell, then pushes the whole incompressible column
// within one step (pressure spikes of rho L V_p/(A dt^2)); "false" keeps div(alpha_f U) = 0.
const scalar ddtAlphaWeight =
    couplingProperties.lookupOrDefault<bool>("displacementContinuity", true) ? 1.0 : 0.0;
const wordList dpPatches
(
    couplingProperties.lookupOrDefault<wordList>("pressureDropPatches", wordList({"inlet", "outlet"}))
);
// particles 0..nTrace-1 traced to postProcessing/particles.<rank>.csv by the rank holding them
const label nTrace = couplingProperties.lookupOrDefault<label>("traceParticles", 0);
