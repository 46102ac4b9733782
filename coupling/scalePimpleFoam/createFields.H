// Fields of the volume-fraction (alpha_f) weighted PIMPLE solver (seed eq. 1-2).
Info<< "Reading transportProperties\n" << endl;
IOdictionary transportProperties
(
    IOobject("transportProperties", runTime.constant(), mesh, IOobject::MUST_READ_IF_MODIFIED, IOobject::NO_WRITE)
);
const dimensionedScalar rhoF("rho", dimDensity, transportProperties);
const dimensionedScalar nuF("nu", dimViscosity, transportProperties);

Info<< "Reading field p (kinematic, without hydrostatic part)\n" << endl;
volScalarField p
(
    IOobject("p", runTime.timeName(), mesh, IOobject::MUST_READ, IOobject::AUTO_WRITE),
    mesh
);

Info<< "Reading field U\n" << endl;
volVectorField U
(
    IOobject("U", runTime.timeName(), mesh, IOobject::MUST_READ, IOobject::AUTO_WRITE),
    mesh
);

#include "createPhi.H"

// Fluid volume fraction; recomputed from the particles at each exchange.
volScalarField alphaf
(
    IOobject("alphaf", runTime.timeName(), mesh, IOobject::READ_IF_PRESENT, IOobject::AUTO_WRITE),
    mesh,
    dimensionedScalar("one", dimless, 1.0),
    zeroGradientFvPatchScalarField::typeName
);
alphaf.oldTime();

surfaceScalarField alphafF("alphafF", fvc::interpolate(alphaf));
surfaceScalarField alphaPhi("alphaPhi", alphafF*phi);

label pRefCell = 0;
scalar pRefValue = 0.0;
setRefCell(p, pimple.dict(), pRefCell, pRefValue);
mesh.setFluxRequired(p.name());

singlePhaseTransportModel laminarTransport(U, phi);

autoPtr<PhaseIncompressibleTurbulenceModel<singlePhaseTransportModel>> turbulence
(
    PhaseIncompressibleTurbulenceModel<singlePhaseTransportModel>::New
    (
        alphaf, U, alphaPhi, phi, laminarTransport
    )
);
// nu_t from the initial k and epsilon (else 0 until the first correct(): the first step's momentum
// equation and the dispersion model's first walk would see a laminar flow)
turbulence->validate();
