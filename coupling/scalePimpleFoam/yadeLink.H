/*  The fluid side of YADE's FoamCoupling protocol (YADE spawns us with MPI_Comm_spawn).
    Per fluid step: counts (tag 1003; all -999 = stop), particle data (1002, nPrtData = 11
    doubles: pos, vel, angVel, radius, body id; the id needs toolchain/patches/yade/0002), found flags (1004), shared-particle records (1080, drained),
    forces and torques (1005, 6 doubles), then our dt (1050) and YADE's dt (broadcast).
    With drag relaxation (couplingProperties dragRelaxation true; YADE patch 0006, FoamCoupling
    relaxDrag): 15 doubles per particle (+ the mean drag YADE applied over the last interval and
    its step count) and 10 back (+ the drag coefficient beta and the fluid velocity).
    See coupling/PROTOCOL.md.
*/
#ifndef yadeLink_H
#define yadeLink_H

#include "fvMesh.H"
#include <mpi.h>

namespace Foam
{

class yadeLink
{
    MPI_Comm parent_;
    MPI_Comm intra_;
    int nYade_;       // YADE ranks (1: serial YADE)
    int fluidSize_;   // our ranks
    int fluidRank_;
    bool standalone_; // no parent: run without particles (tests, baseline timing)
    const bool relax_; // drag relaxation: the longer messages

    void startWatchdog();

public:
    //- Doubles per particle in the tag-1002 message.
    int nPrtData() const { return relax_ ? 15 : 11; }

    enum tags { BBOX = 1001, DATA = 1002, COUNT = 1003, FOUND = 1004, FORCE = 1005, FLUID_DT = 1050, SHARED = 1080 };

    //- Connect to the parent (if any) and send this rank's mesh bounding box.
    yadeLink(const fvMesh& mesh, bool relaxDrag);

    bool standalone() const { return standalone_; }

    //- Receive this step's particles (nPrtData doubles each) into data.
    //  Returns false when YADE asked us to stop.
    bool receiveParticles(List<scalar>& data);

    //- Reply found flags (1/-1) and drain the shared-particle records.
    void sendFound(const UList<label>& cellOf);

    //- Send force (3) and torque (3) per received particle, with drag relaxation also beta (1)
    //  and the fluid velocity (3); zeros where not owned.
    void sendForces(const UList<vector>& F, const UList<vector>& T, const UList<scalar>& beta, const UList<vector>& Uf);

    //- Send our time step; return YADE's.
    scalar exchangeDeltaT(scalar fluidDt);

    //- Leave the coupling cleanly.
    void disconnect();
};

} // End namespace Foam

#endif
