// The CSV outputs in postProcessing/: pressureDrop.csv and coupling.csv (master), and the
// particle trace particles.<rank>.csv (every rank, when traceParticles > 0).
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
    openCsv(dir/"coupling.csv", "time,n_particles,n_lost,n_overpacked,t_wait_s,t_fluid_s,t_exchange_s,t_locate_s,t_forces_s,fluid_solved,particle_courant,"
        "F_particles_x,F_particles_y,F_particles_z,S_fluid_x,S_fluid_y,S_fluid_z,F_deposit_x,F_deposit_y,F_deposit_z,n_imaged,"
        "continuity_local,continuity_global", cplOut);
    cplOut().precision(15);
}
