/*  scalePimpleFoam: incompressible, alpha_f-weighted PIMPLE solver coupled to YADE through
    FoamCoupling (4-way CFD-DEM, unresolved). Started by YADE with MPI_Comm_spawn, serial or
    -parallel; run alone (no parent) it solves the particle-free flow.

    Per fluid step: receive particles -> alpha_f and forces from the selected models -> forces
    back to YADE -> dt exchange (exchange.H) -> PIMPLE step with the particle sources (UEqn.H,
    pEqn.H), or the flow held while the deposit has not changed enough (flowHold/flowHold.H) ->
    outputs (writeOutputs.H: postProcessing/pressureDrop.csv, postProcessing/coupling.csv).
*/
#include "fvCFD.H"
#include "singlePhaseTransportModel.H"
#include "PhaseIncompressibleTurbulenceModel.H"
#include "pimpleControl.H"
#include "uniformDimensionedFields.H"
#include "OFstream.H"
#include "clockTime.H"
#include "yadeLink.H"
#include "particleCloud.H"
#include "flowHold.H"

namespace
{
// Area-weighted mean of a field over a named patch (all ranks).
Foam::scalar patchMean(const Foam::volScalarField& f, const Foam::word& patch)
{
    using namespace Foam;
    const label id = f.mesh().boundaryMesh().findPatchID(patch);
    if (id < 0)
    {
        FatalErrorInFunction << "pressure-drop patch " << patch << " not in the mesh" << exit(FatalError);
    }
    const scalarField& A = f.mesh().magSf().boundaryField()[id];
    return gSum(A*f.boundaryField()[id])/max(gSum(A), VSMALL);
}

Foam::scalar patchArea(const Foam::fvMesh& mesh, const Foam::word& patch)
{
    const Foam::label id = mesh.boundaryMesh().findPatchID(patch);
    return id < 0 ? 0 : Foam::gSum(mesh.magSf().boundaryField()[id]);
}

int runSolver(int argc, char* argv[])
{
    using namespace Foam;
    argList::addNote("alpha_f-weighted PIMPLE solver coupled to YADE (FoamCoupling)");
    #include "setRootCase.H"
    #include "createTime.H"
    #include "createMesh.H"
    pimpleControl pimple(mesh);
    #include "readGravitationalAcceleration.H"
    #include "createFields.H"
    #include "readCouplingProperties.H"

    particleCloud cloud(mesh, couplingProperties, U, p, alphaf, rhoF, nuF);
    yadeLink link(mesh, cloud.relaxDrag());

    #include "createOutputs.H"
    flowHold hold(couplingProperties);
    const scalar dpArea = patchArea(mesh, dpPatches[0]);
    scalar dpSolved = 0;   // dp of the last solved step

    Info<< "\nStarting time loop\n" << endl;
    bool dtChecked = false;
    List<scalar> data;
    clockTime clock;
    while (link.standalone() ? runTime.run() : true)
    {
        clock.timeIncrement();
        if (!link.receiveParticles(data))
        {
            Info<< "YADE asked to stop at t = " << runTime.timeName() << endl;
            break;
        }
        const scalar tWait = clock.timeIncrement();   // DEM time of YADE, seen from here
        runTime++;

        #include "exchange.H"

        const bool solveFlow = hold.solve(hold.enabled() ? cloud.depositDrag() : vector::zero, dpSolved*dpArea);
        if (solveFlow)
        {
            alphafF = fvc::interpolate(alphaf);
            alphaPhi = alphafF*phi;
        }

        // --- Pressure-velocity PIMPLE corrector loop
        while (solveFlow && pimple.loop())
        {
            #include "UEqn.H"

            // --- Pressure corrector loop
            while (pimple.correct())
            {
                #include "pEqn.H"
            }

            if (pimple.turbCorr())
            {
                laminarTransport.correct();
                turbulence->correct();
            }
        }

        #include "writeOutputs.H"
        if (solveFlow)
        {
            hold.solved(dp);
            dpSolved = dp;
        }

        runTime.write();

        Info<< "Time = " << runTime.timeName() << "  dp = " << dp << " Pa  particles " << nP
            << "  ExecutionTime = " << runTime.elapsedCpuTime() << " s" << endl;
    }
    if (hold.enabled())
    {
        Info<< "flowHold: " << hold.nHeld() << " steps held, " << hold.nSolved() << " solved" << endl;
    }
    if (!link.standalone()) runTime.writeNow();  // YADE stopped us: keep the last state
    link.disconnect();
    Info<< "End\n" << endl;
    return 0;
}
} // namespace


int main(int argc, char* argv[])
{
    // A serial solver spawned by YADE must join MPI itself (OpenFOAM only does so with -parallel).
    bool parallel = false;
    for (int i = 1; i < argc; ++i) parallel = parallel || std::string(argv[i]) == "-parallel";
    int flag = 0;
    if (!parallel)
    {
        MPI_Initialized(&flag);
        if (!flag) MPI_Init_thread(&argc, &argv, MPI_THREAD_SINGLE, &flag);
    }
    const int rc = runSolver(argc, argv);
    MPI_Initialized(&flag);
    int done = 0;
    MPI_Finalized(&done);
    if (flag && !done) MPI_Finalize();
    return rc;
}
