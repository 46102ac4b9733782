// One exchange with YADE, after its particles are received (tWait): locate them and update
// alpha_f, reply the found flags, evaluate the force models, send forces and torques back,
// then the time-step exchange. Timings for coupling.csv: tLocate, tForces, tExchange.
cloud.setParticles(data, link.nPrtData());
const scalar tLocate = clock.timeIncrement();
link.sendFound(SubList<label>(cloud.cells(), cloud.nExchanged()));
const scalar tFound = clock.timeIncrement();   // includes waiting for YADE's replies
cloud.computeForces();
const scalar tForces = clock.timeIncrement();
link.sendForces(SubList<vector>(cloud.force(), cloud.nExchanged()), SubList<vector>(cloud.torque(), cloud.nExchanged()),
    SubList<scalar>(cloud.beta(), cloud.nExchanged()), SubList<vector>(cloud.fluidVelocity(), cloud.nExchanged()));
// the trace rows here: u_f before the fluid step, and the time before a deltaT change below
for (label i = 0; i < min(nTrace, cloud.nExchanged()); ++i)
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
