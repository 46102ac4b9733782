// After the fluid step: the pressure drop between the two dpPatches, the rank totals, and the
// rows of pressureDrop.csv and coupling.csv (master); the trace rows of this step are flushed.
const scalar dp = rhoF.value()*(patchMean(p, dpPatches[0]) - patchMean(p, dpPatches[1]));
const scalar tFluid = clock.timeIncrement();
const label nP = returnReduce(cloud.size() - cloud.nLost(), sumOp<label>());
const label nLost = returnReduce(cloud.nLost(), sumOp<label>());
const label nOver = returnReduce(cloud.nOverPacked(), sumOp<label>());
const label nImaged = returnReduce(cloud.nImaged(), sumOp<label>());
const vector Fp = returnReduce(cloud.reactionSum(), sumOp<vector>());
const vector Sf = returnReduce(cloud.sourceSum(), sumOp<vector>());
const vector Fdep = cloud.depositFileForce();
// the step's continuity residual d(af)/dt + div(af phi) (pEqn.H's equation): as OpenFOAM's
// continuityErrs, dt times its volume-weighted mean magnitude (local) and mean (global), both
// volume fractions of a cell per step
const volScalarField contErr(fvc::div(alphaPhi) + ddtAlphaWeight*fvc::ddt(alphaf));
const scalar contLocal = runTime.deltaTValue()*mag(contErr)().weightedAverage(mesh.V()).value();
const scalar contGlobal = runTime.deltaTValue()*contErr.weightedAverage(mesh.V()).value();
if (traceOut.valid()) traceOut().flush();
if (dpOut.valid())
{
    dpOut() << runTime.value() << "," << dp << endl;
    cplOut() << runTime.value() << "," << nP << "," << nLost << "," << nOver << ","
        << tWait << "," << tFluid << "," << tExchange << "," << tLocate << "," << tForces << "," << label(solveFlow) << "," << cloud.particleCourant() << ","
        << Fp.x() << "," << Fp.y() << "," << Fp.z() << "," << Sf.x() << "," << Sf.y() << "," << Sf.z() << ","
        << Fdep.x() << "," << Fdep.y() << "," << Fdep.z() << "," << nImaged << "," << contLocal << "," << contGlobal << endl;
}
