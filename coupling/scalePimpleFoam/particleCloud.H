/*  The particles received from YADE at one exchange, located in the mesh, and what the
    fluid gets back from them: the fluid volume fraction alpha_f and the momentum sources
    (implicit drag coefficient Kimp and explicit source Sexp, per unit volume).
    Deposit crystals: crystals taken out of the DEM (they no longer move) are listed in
    constant/depositCrystals (a count, then "id x y z d" per line; coupling/PROTOCOL.md §7),
    read again whenever it changes. How the fluid feels them (couplingProperties deposit
    { model ...; }):
      particles  they follow YADE's particles in the arrays, at rest, with every force model
                 applied, so the fluid feels them exactly as it felt them in the DEM;
      wallLayer  a porous layer on the wall, independent of the cell size (deposit/wallLayer.H).
    Either way they are not sent back.
*/
#ifndef particleCloud_H
#define particleCloud_H

#include "fvCFD.H"
#include "particleForce.H"
#include "voidFractionModel.H"
#include "dispersionModel.H"
#include "yadeLink.H"
#include "wallLayer.H"
#include <fstream>
#include <sstream>
#include <string>

namespace Foam
{

class particleCloud
{
    const fvMesh& mesh_;
    const dictionary& dict_;  // constant/couplingProperties, read and kept by the solver
    const volVectorField& U_;
    const volScalarField& p_;
    volScalarField& alphaf_;
    const dimensionedScalar rho_;
    const dimensionedScalar nu_;
    const scalar alphaMin_;   // floor of alpha_f
    // false: one-way coupling, the fluid does not feel the particles (alpha_f = 1, no momentum
    // sources); the particles still get the fluid's forces. For dilute scenes.
    const bool twoWay_;
    // the fluid velocity the force models see at a particle: its cell's centre value, or
    // interpolated to its centre (cellPoint: tets of cell centre and points, walls at 0)
    enum class interpolation { cell, cellPoint };
    interpolation velocityInterpolation_;

    PtrList<particleForce> forces_;
    autoPtr<voidFractionModel> voidFraction_;
    autoPtr<dispersionModel> dispersion_;   // empty: none (dispersion/dispersionModel.H)
    volScalarField alphap_;   // particle volume fraction before the floor (written for ParaView)

    // particle state of this exchange
    List<vector> pos_, vel_, omega_;
    scalarField d_;
    labelList id_;     // YADE body ids
    labelList cell_;
    List<vector> F_, T_;
    List<vector> Ufp_;  // fluid velocity at each particle for this exchange (computeForces)
    scalarField beta_;  // drag coefficient of each particle (computeForces)
    // drag relaxation (dragRelaxation true): YADE applies the drag beta (u_f - u_p) every DEM step
    // and sends the mean it applied over the last interval, which the fluid feels instead
    const bool relax_;
    List<vector> meanDrag_;
    labelList meanSteps_;   // DEM steps in meanDrag_; 0: none yet (the drag at this exchange is used)
    // by body id: the beta and u_f sent at the last exchange (-1: none), which turn the mean drag
    // back into the particle's mean velocity v = u_f - F/beta, so the fluid's drag stays implicit
    scalarField prevBeta_;
    List<vector> prevUf_;
    labelList prevRelaxIds_;
    scalar courant_ = 0;    // largest particle Courant number of this exchange, |u_p| dt / V_cell^(1/3)

    label nExchanged_ = 0;  // particles of this exchange that came from YADE (the first ones)
    const fileName depositFile_;
    scalar depositStamp_ = -1;     // modification time of the file last read
    List<vector> depPos_;          // deposit crystals located on this rank
    scalarField depD_;
    labelList depId_, depCell_;
    List<vector> filePos_;         // those of constant/depositCrystals
    scalarField fileD_;
    labelList fileId_, fileCell_;
    // constant/depositHistory, for replays (coupling/PROTOCOL.md §7): crystal k joins the deposit
    // at time histT_[k]; read once, located once
    scalarField histT_, histD_;
    List<vector> histPos_;
    labelList histId_, histCell_;
    label histActive_ = 0;
    // where the last read of a crystal file stopped: its header (count, generation) and the byte
    // offset after its last crystal line
    struct crystalFile { label count = 0; std::string gen; std::streamoff end = 0; };
    crystalFile depositRead_;
    //- Reads crystals from the file (centre, diameter, id; its time first when timed) and
    //  locates them on this rank. A header with the generation of the last read (st) and at
    //  least as many crystals means a file appended to (PROTOCOL.md §7): only the new lines are
    //  read, onto the lists, and it returns true; otherwise the lists are made anew.
    bool readCrystals(const fileName& f, bool timed, scalarField& t, List<vector>& pos, scalarField& d,
                      labelList& id, labelList& cell, crystalFile& st) const;
    //- (Re)builds the deposit if its file changed or crystals of the history joined it.
    void readDeposit();
    autoPtr<wallLayer> layer_;     // the deposit model wallLayer; empty for particles

    // a sector mesh's rotational seams (couplingProperties sectorImages { origin; axis; angle; }):
    // a particle found in no cell is tried at its images, rotated by +-angle (an agglomerate
    // member beyond a seam while the agglomerate's centre is inside, which SectorSeams folds
    // as a whole); it is then coupled at the image, in the image's frame, and its force, torque
    // and fluid velocity are turned back before they are sent
    bool images_ = false;
    point imgOrigin_ = Zero;
    tensor imgR_[2];           // rotation by +angle, -angle
    labelList imaged_;         // per particle of this exchange: -1 none, else index into imgR_
    label nImaged_ = 0;
    void toImage(label i, label s);

    labelList prevCell_;    // by body id: cell at the previous exchange, -1 if none (search hint)
    labelList prevIds_;     // ids set in prevCell_ at the previous exchange

    //- Cell of p searched from the hint cell and its neighbours; -1 if not there.
    label findNear(const point& p, label hint) const;

    volScalarField Kimp_;   // sum of beta/V [kg/m3/s]
    volVectorField Sexp_;   // explicit reaction [N/m3]
    label nLost_ = 0, nOverPacked_ = 0;
    vector reactionSum_ = Zero;  // sum of the coupled forces on this rank's particles [N]
    vector sourceSum_ = Zero;    // integral of the fluid's momentum source at the current U [N]

    // fields shared by the force models: evaluated on first request, dropped by computeForces
    mutable tmp<volVectorField> curlU_;
    mutable tmp<volVectorField> gradP_;
    mutable tmp<volTensorField> gradU_;
    // nearest-wall distance of the cell centres and the unit normal pointing away from the wall:
    // the mesh is static, so built once, on the first request
    mutable autoPtr<volScalarField> yWall_;
    mutable autoPtr<volVectorField> nWall_;

public:
    //- dict: the solver's couplingProperties (alphaMin, voidFraction, forceModels); it must
    //  outlive the cloud.
    particleCloud(const fvMesh& mesh, const dictionary& dict, const volVectorField& U, const volScalarField& p,
                  volScalarField& alphaf, const dimensionedScalar& rho, const dimensionedScalar& nu);

    //- Take stride (yadeLink::nPrtData) doubles per particle, locate the particles, update alpha_p
    //  and alpha_f.
    void setParticles(const List<scalar>& data, label stride);
    bool relaxDrag() const { return relax_; }

    //- Evaluate the force models for every located particle and build the fluid sources.
    //  Drops the shared fields (curlU, gradP, gradU) at the end.
    void computeForces();

    // Access used by the force models
    const fvMesh& mesh() const { return mesh_; }
    const volVectorField& U() const { return U_; }
    const volScalarField& p() const { return p_; }
    const volScalarField& alphaf() const { return alphaf_; }
    const volScalarField& alphap() const { return alphap_; }
    scalar rho() const { return rho_.value(); }
    scalar nu() const { return nu_.value(); }
    const vector& position(label i) const { return pos_[i]; }
    const vector& velocity(label i) const { return vel_[i]; }
    const vector& omega(label i) const { return omega_[i]; }
    scalar diameter(label i) const { return d_[i]; }
    label id(label i) const { return id_[i]; }
    scalar volume(label i) const { return constant::mathematical::pi/6*pow3(d_[i]); }
    label cell(label i) const { return cell_[i]; }
    //- Fluid velocity at particle i (velocityInterpolation); valid inside computeForces and after.
    //  With a dispersion model it includes the particle's turbulent fluctuation.
    const vector& Uf(label i) const { return Ufp_[i]; }

    //- Fields of the fluid shared by the force models, each evaluated once per exchange on its
    //  first request and kept until the end of computeForces: a model that is not selected costs
    //  nothing, and models that need the same field share one evaluation. The evaluation is
    //  collective (processor patches), so a model asks for them in correct(), which runs on
    //  every rank, and never first in add(), which runs only for this rank's particles.
    const volVectorField& curlU() const;   // fvc::curl(U)
    const volVectorField& gradP() const;   // fvc::grad(p)
    const volTensorField& gradU() const;   // fvc::grad(U)

    //- Builds the wall-distance fields (meshWave, all wall patches); collective: call it on every
    //  rank, from a model's constructor, before wallDistance.
    void requireWallDistance() const;
    //- Distance of particle i's centre to the nearest wall, along n, the unit normal away from
    //  that wall: the cell centre's distance plus the offset of the particle along n.
    scalar wallDistance(label i, vector& n) const;

    label size() const { return pos_.size(); }
    //- The first nExchanged() particles are YADE's; the rest are deposit crystals.
    label nExchanged() const { return nExchanged_; }
    label nDeposit() const { return depId_.size(); }
    //- The deposit as a wall layer (deposit model wallLayer), or nullptr.
    const wallLayer* layer() const { return layer_.get(); }
    const labelList& cells() const { return cell_; }
    const List<vector>& force() const { return F_; }
    const List<vector>& torque() const { return T_; }
    const scalarField& beta() const { return beta_; }
    const List<vector>& fluidVelocity() const { return Ufp_; }
    //- Largest |u_p| dt / V_cell^(1/3) of YADE's particles this exchange (all ranks).
    scalar particleCourant() const { return courant_; }
    const volScalarField& Kimplicit() const { return Kimp_; }
    const volVectorField& Sexplicit() const { return Sexp_; }
    //- The fluid's force on the deposit (all ranks): the particles at rest (static in YADE, the
    //  deposit crystals) and the wall layer's resistance at the current velocity. Collective.
    vector depositDrag() const;
    //- The fluid's force on the crystals of the deposit files and the wall layer (all ranks; not
    //  sent to YADE, which does not hold them). Collective.
    vector depositFileForce() const;
    label nLost() const { return nLost_; }
    //- Particles of this exchange coupled at a seam image (this rank).
    label nImaged() const { return nImaged_; }
    label nOverPacked() const { return nOverPacked_; }
    //- Action and reaction on this rank: sourceSum = -reactionSum to round-off.
    const vector& reactionSum() const { return reactionSum_; }
    const vector& sourceSum() const { return sourceSum_; }
};

} // End namespace Foam

#endif
