/*  scalePimpleFoam: incompressible, alpha_f-weighted PIMPLE solver coupled to YADE through
    FoamCoupling (4-way CFD-DEM, unresolved). Started by YADE with MPI_Comm_spawn, serial or
    -parallel; run alone (no parent) it solves the particle-free flow.

    Per fluid step: receive particles -> alpha_f and forces from the selected models -> forces
    back to YADE -> dt exchange -> PIMPLE step with the particle sources -> outputs
    (postProcessing/pressureDrop.csv, postProcessing/coupling.csv).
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

    const dimensionedScalar nuF("nu", dimViscosity, transportProperties);
    particleCloud cloud(mesh, U, p, alphaf, rhoF, nuF);
    yadeLink link(mesh);

    const IOdictionary coupling
    (
        IOobject("couplingProperties", runTime.constant(), mesh, IOobject::MUST_READ, IOobject::NO_WRITE)
    );
    // d(alpha_f)/dt in continuity: the fluid displaced by particles. A crystal injected inside
    // the mesh, or moving its volume to the next cell, then pushes the whole incompressible column
    // within one step (pressure spikes of rho L V_p/(A dt^2)); "false" keeps div(alpha_f U) = 0.
    const scalar ddtAlphaWeight = coupling.lookupOrDefault<bool>("displacementContinuity", true) ? 1.0 : 0.0;
    const wordList dpPatches(coupling.lookupOrDefault<wordList>("pressureDropPatches", wordList({"inlet", "outlet"})));

    const label nTrace = coupling.lookupOrDefault<label>("traceParticles", 0);
    // a restart (from a later time folder) appends to the outputs instead of overwriting them
    const bool restart = runTime.value() > 0;
    auto openCsv = [restart](const fileName& f, const string& header, autoPtr<OFstream>& os)
    {
        const bool append = restart && isFile(f);
        os.reset(new OFstream(f, IOstream::ASCII, IOstream::currentVersion, IOstream::UNCOMPRESSED, append));
        if (!append) os() << header.c_str() << endl;
    };
    autoPtr<OFstream> dpOut, cplOut, traceOut;
    if (nTrace > 0)
    {
        const fileName dir = runTime.globalPath()/"postProcessing";
        mkDir(dir);
        openCsv(dir/("particles." + Foam::name(Pstream::myProcNo()) + ".csv"),
                "time,index,x,y,z,up_x,up_y,up_z,uf_x,uf_y,uf_z,F_x,F_y,F_z", traceOut);
        traceOut().precision(12);
    }
    if (Pstream::master())
    {
        const fileName dir = runTime.globalPath()/"postProcessing";
        mkDir(dir);
        openCsv(dir/"pressureDrop.csv", "time,dp_Pa", dpOut);
        dpOut().precision(12);
        openCsv(dir/"coupling.csv", "time,n_particles,n_lost,n_overpacked,t_wait_s,t_fluid_s,t_exchange_s,t_locate_s,t_forces_s,"
            "F_particles_x,F_particles_y,F_particles_z,S_fluid_x,S_fluid_y,S_fluid_z", cplOut);
        cplOut().precision(15);
    }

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
        cloud.setParticles(data);
        const scalar tLocate = clock.timeIncrement();
        link.sendFound(cloud.cells());
        const scalar tFound = clock.timeIncrement();   // includes waiting for YADE's replies
        cloud.computeForces();
        const scalar tForces = clock.timeIncrement();
        link.sendForces(cloud.force(), cloud.torque());
        for (label i = 0; i < min(nTrace, cloud.size()); ++i)
        {
            if (cloud.cell(i) < 0) continue;
            const vector& x = cloud.position(i);
            const vector& up = cloud.velocity(i);
            const vector uf = cloud.Uf(i);
            const vector& F = cloud.force()[i];
            traceOut() << runTime.value() - runTime.deltaTValue() << "," << i << ","
                << x.x() << "," << x.y() << "," << x.z() << "," << up.x() << "," << up.y() << "," << up.z() << ","
                << uf.x() << "," << uf.y() << "," << uf.z() << "," << F.x() << "," << F.y() << "," << F.z() << nl;
        }
        const scalar dtY = link.exchangeDeltaT(runTime.deltaTValue());
        if (!dtChecked && !link.standalone())
        {
            // YADE runs floor(dtF/dtY) DEM steps per fluid step: keep both clocks equal.
            const scalar dtF = runTime.deltaTValue();
            const scalar k = max(1.0, std::floor(dtF/dtY + 1e-9));
            if (mag(k*dtY - dtF) > 1e-9*dtF)
            {
                WarningInFunction << "fluid deltaT " << dtF << " is not a multiple of YADE dt " << dtY
                    << "; using " << k*dtY << " from the next step" << endl;
                runTime.setDeltaT(k*dtY);
            }
            dtChecked = true;
        }
        const scalar tExchange = tLocate + tFound + tForces + clock.timeIncrement();

        alphafF = fvc::interpolate(alphaf);
        alphaPhi = alphafF*phi;
        while (pimple.loop())
        {
            #include "UEqn.H"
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
        const scalar dp = rhoF.value()*(patchMean(p, dpPatches[0]) - patchMean(p, dpPatches[1]));
        const scalar tFluid = clock.timeIncrement();
        const label nP = returnReduce(cloud.size() - cloud.nLost(), sumOp<label>());
        const label nLost = returnReduce(cloud.nLost(), sumOp<label>());
        const label nOver = returnReduce(cloud.nOverPacked(), sumOp<label>());
        const vector Fp = returnReduce(cloud.reactionSum(), sumOp<vector>());
        const vector Sf = returnReduce(cloud.sourceSum(), sumOp<vector>());
        if (traceOut.valid()) traceOut().flush();
        if (dpOut.valid())
        {
            dpOut() << runTime.value() << "," << dp << endl;
            cplOut() << runTime.value() << "," << nP << "," << nLost << "," << nOver << ","
                << tWait << "," << tFluid << "," << tExchange << "," << tLocate << "," << tForces << ","
                << Fp.x() << "," << Fp.y() << "," << Fp.z() << "," << Sf.x() << "," << Sf.y() << "," << Sf.z() << endl;
        }
        runTime.write();
        Info<< "Time = " << runTime.timeName() << "  dp = " << dp << " Pa  particles " << nP
            << "  ExecutionTime = " << runTime.elapsedCpuTime() << " s" << endl;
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
