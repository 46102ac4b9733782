#include "yadeLink.H"
#include "Pstream.H"
#include "boundBox.H"
#include <fstream>
#include <thread>
#include <chrono>
#include <csignal>
#include <cerrno>
#include <unistd.h>
#include <fcntl.h>

namespace Foam
{

yadeLink::yadeLink(const fvMesh& mesh, bool relaxDrag)
:
    parent_(MPI_COMM_NULL),
    intra_(MPI_COMM_NULL),
    nYade_(0),
    fluidSize_(Pstream::nProcs()),
    fluidRank_(Pstream::myProcNo()),
    standalone_(true),
    relax_(relaxDrag)
{
    MPI_Comm_get_parent(&parent_);
    if (parent_ == MPI_COMM_NULL)
    {
        Info<< "yadeLink: not spawned by YADE; running the fluid alone" << endl;
        return;
    }
    standalone_ = false;
    {
        // Our output to a log in the case, not into YADE's terminal.
        const std::string log = "log.scalePimpleFoam" + (fluidRank_ ? "." + std::to_string(fluidRank_) : std::string());
        std::cout.flush();
        const int fd = ::open(log.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
        if (fd >= 0) { ::dup2(fd, 1); ::dup2(fd, 2); ::close(fd); }
    }
    startWatchdog();
    MPI_Comm_set_errhandler(parent_, MPI_ERRORS_ARE_FATAL);
    MPI_Intercomm_merge(parent_, 1, &intra_);  // YADE ranks first, then ours
    MPI_Comm_set_errhandler(intra_, MPI_ERRORS_ARE_FATAL);
    MPI_Comm_remote_size(parent_, &nYade_);
    if (nYade_ != 1)
    {
        FatalErrorInFunction
            << "only a single (serial) YADE process is supported, got " << nYade_
            << exit(FatalError);
    }

    // The local mesh bounding box, to every YADE rank.
    const boundBox bb(mesh.points(), false);
    double buf[6] = {bb.min().x(), bb.min().y(), bb.min().z(), bb.max().x(), bb.max().y(), bb.max().z()};
    for (int r = 0; r < nYade_; ++r)
    {
        MPI_Send(buf, 6, MPI_DOUBLE, r, BBOX, intra_);
    }
}


void yadeLink::startWatchdog()
{
    // A dead YADE leaves us blocked in MPI_Recv: watch its pid (written by scaledem/coupling/yadefoam.py)
    // and leave within a second. Our own pid lets YADE watch us the same way.
    {
        std::ofstream(".fluid." + std::to_string(fluidRank_) + ".pid") << ::getpid() << std::endl;
    }
    long pid = 0;
    std::ifstream in(".yade.pid");
    if (!(in >> pid) || pid <= 0) return;
    std::thread([pid]()
    {
        while (true)
        {
            std::this_thread::sleep_for(std::chrono::milliseconds(500));
            if (::kill(pid_t(pid), 0) != 0 && errno == ESRCH)
            {
                std::cerr << "scalePimpleFoam: YADE (pid " << pid << ") is gone; exiting" << std::endl;
                ::_exit(3);
            }
        }
    }).detach();
}


bool yadeLink::receiveParticles(List<scalar>& data)
{
    data.clear();
    if (standalone_) return true;
    std::vector<int> counts(fluidSize_);
    MPI_Status st;
    MPI_Recv(counts.data(), fluidSize_, MPI_INT, 0, COUNT, intra_, &st);
    const int n = counts[fluidRank_];
    if (n == -999) return false;
    if (n > 0)
    {
        MPI_Probe(0, DATA, intra_, &st);
        int len = 0;
        MPI_Get_count(&st, MPI_DOUBLE, &len);
        if (len != nPrtData()*n)
        {
            FatalErrorInFunction << "YADE sent " << len << " values for " << n << " particles, expected "
                << nPrtData() << " each (pos, vel, angVel, radius, id" << (relax_ ? ", mean drag, steps" : "")
                << "): YADE must be built with toolchain/patches/yade/0002-foamcoupling-send-body-ids.patch"
                << (relax_ ? " and 0006 (drag relaxation), with FoamCoupling.relaxDrag set as couplingProperties dragRelaxation" : "")
                << exit(FatalError);
        }
        data.setSize(len);
        MPI_Recv(data.data(), len, MPI_DOUBLE, 0, DATA, intra_, &st);
    }
    return true;
}


void yadeLink::sendFound(const UList<label>& cellOf)
{
    if (standalone_ || cellOf.empty()) return;
    std::vector<int> found(cellOf.size());
    forAll(cellOf, i) found[i] = cellOf[i] >= 0 ? 1 : -1;  // never 0: YADE reads <0 miss, >0 hit
    MPI_Send(found.data(), int(found.size()), MPI_INT, 0, FOUND, intra_);

    // Shared-particle records: a count, then that many variable-length messages. We own
    // a particle by findCell alone, so they are read and dropped.
    MPI_Status st;
    int nShared = 0;
    MPI_Recv(&nShared, 1, MPI_INT, 0, SHARED, intra_, &st);
    for (int k = 0; k < nShared; ++k)
    {
        int len = 0;
        MPI_Probe(0, SHARED, intra_, &st);
        MPI_Get_count(&st, MPI_INT, &len);
        std::vector<int> rec(std::max(len, 1));
        MPI_Recv(rec.data(), len, MPI_INT, 0, SHARED, intra_, &st);
    }
}


void yadeLink::sendForces(const UList<vector>& F, const UList<vector>& T, const UList<scalar>& beta, const UList<vector>& Uf)
{
    if (standalone_ || F.empty()) return;
    const int per = relax_ ? 10 : 6;
    std::vector<double> buf(per*F.size());
    forAll(F, i)
    {
        for (int c = 0; c < 3; ++c)
        {
            buf[per*i + c] = F[i][c];
            buf[per*i + 3 + c] = T[i][c];
            if (relax_) buf[per*i + 7 + c] = Uf[i][c];
        }
        if (relax_) buf[per*i + 6] = beta[i];
    }
    MPI_Send(buf.data(), int(buf.size()), MPI_DOUBLE, 0, FORCE, intra_);
}


scalar yadeLink::exchangeDeltaT(scalar fluidDt)
{
    if (standalone_) return fluidDt;
    double dt = fluidDt;
    if (fluidRank_ == 0)
    {
        MPI_Send(&dt, 1, MPI_DOUBLE, 0, FLUID_DT, intra_);
    }
    double yadeDt = 0;
    MPI_Bcast(&yadeDt, 1, MPI_DOUBLE, 0, intra_);
    return yadeDt;
}


void yadeLink::disconnect()
{
    // No MPI_Comm_disconnect: OpenMPI 4.1 hangs in it when the parent is a singleton.
    // We finalize together with YADE; the watchdog keeps a vanished YADE from blocking us.
    standalone_ = true;
}

} // End namespace Foam
