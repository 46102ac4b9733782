// Capture model (contact model "capture"): where adhesion dominates, a crystal whose gap to a
// wall or a deposit falls to delta_adh is captured, and two crystals in flight within delta_pp
// join into an agglomerate; no contact springs, so the DEM step is not set by the stiffness.
#pragma once

#include <core/Dispatching.hpp>
#include <core/GlobalEngine.hpp>
#include <pkg/dem/ScGeom.hpp>
#include "ConstantAdhesion.hpp"
#include "Injection.hpp"
#include "CaptureIndex.hpp"
#include "CapturePhysics.hpp"
#include <boost/weak_ptr.hpp>
#include <random>
#include <unordered_map>
#include <string>
#include <vector>

namespace yade {

// The engine's parts, one file each (CaptureEngine's members below are grouped alike):
//   Capture.cpp              registration, the law functor, action() (the step), the capture records
//   CaptureAgglomerates.cpp  agglomerates in flight: members, joins
//   CaptureIndex.cpp         the grids of the deposit crystals and of the wall elements (CellGrid: CaptureIndex.hpp)
//   CaptureLanding.cpp       landing (pull-in, roll, sweep), capture and settling
//   CaptureHeld.cpp          held spheres and their seam images
//   CaptureCopies.cpp        the morphological factor's copies
//   CaptureRolling.cpp       rolling on walls; bouncing and rolling off deposit crystals (bounce)
//   CapturePhysics.hpp       the pure formulas (also static methods of CaptureEngine in Python)
//   CaptureDetail.hpp        helpers shared by the Capture*.cpp files

class Law2_ScGeom_AdhesivePhys_Capture : public LawFunctor {
public:
	bool go(shared_ptr<IGeom>& ig, shared_ptr<IPhys>& ip, Interaction* I) override;
	FUNCTOR2D(ScGeom, AdhesivePhys);
	// clang-format off
	YADE_CLASS_BASE_DOC(Law2_ScGeom_AdhesivePhys_Capture, LawFunctor,
		"The interactions of the capture model: no force. A pair lives while its surface gap is at most the adhesive "
		"range (then :yref:`CaptureEngine` acts on it) and particle-particle pairs within range are flagged "
		":yref:`AdhesivePhys::adhering`, as the full law flags them, for :yref:`DepositTracker`.");
	// clang-format on
};
REGISTER_SERIALIZABLE(Law2_ScGeom_AdhesivePhys_Capture);

class CaptureEngine : public GlobalEngine {
public:
	void action() override;
	boost::python::list groupsPy() const;
	void                setGroups(const boost::python::list& groups);
	boost::python::dict capturedSizesPy() const;
	void                setCapturedSizes(const boost::python::dict& sizes);
	// clang-format off
	YADE_CLASS_BASE_DOC_ATTRS_INIT_CTOR_PY(CaptureEngine, GlobalEngine,
		"Capture events of the capture model, run after the fluid coupling and before the integrator. Each step, over "
		"the interactions within their adhesive range (:yref:`Law2_ScGeom_AdhesivePhys_Capture`):\\n\\n"
		"- a crystal in flight (or any member of an agglomerate) within range of a wall or of a deposit crystal (a "
		"non-dynamic sphere) is captured: its agglomerate is moved along the pair's normal until that gap is closed "
		"and along the surface by what it travels while the full law's adhesion pulls it in (pullInTravel), a lone "
		"crystal on a wall then by its roll after the impact (rollTime), stopping where a member first touches a "
		"deposit crystal on the way (no crystal passes through the deposit), and becomes deposit: non-dynamic, at "
		"rest;\\n"
		"- a lone captured crystal then settles (settle): it rolls, quasi-statically and without slip, down the sum of "
		"the adhesive pulls it feels (F_adh along the nearest wall's normal within the wall range, F_adh towards each "
		"deposit crystal within the particle range), on one contact (sphere or wall) and then in the groove of two, "
		"until it has three contacts or the drive along its free direction falls to the rolling limit mu_r R* over r "
		"of the load. The full law does the same within microseconds (adhesion is 1e5 weights). Left out: drag and "
		"gravity (below 1e-3 of the pulls in the DTB) and the impact's energy (the full law's crystal arrives at up to "
		"sqrt(2 a delta) and may bounce over a shallow barrier, a pocket's rim, that the settling does not cross). A "
		"captured agglomerate settles as its members, one by one from the one that touched outwards (the full law "
		"pulls each member to the wall on its own);\\n"
		"- two crystals in flight within range join into one agglomerate: the gap is closed about their centre of "
		"mass and both take the momentum-conserving velocity.\\n\\n"
		"An agglomerate moves as one rigid body without rotation: each member gets m_i/M of the members' total force "
		"(the sum of their drags, shielding neglected, and contact-free; gravity is per mass in the integrator) and "
		"no torque or spin. No detachment: a deposit never moves again. The step is checked: a crystal moving "
		"faster than sweptFraction*minRange/dt relative to a capture surface could cross it within one step, an error.\n\n"
		"Held spheres (hold, setHeld): deposit crystals taken out of the body list (the study's [deposit] surface = "
		"\"held\"). A crystal in flight within the particle range of a held sphere is captured on the nearest one "
		"(straight onto it, as on a deposit body), and landing, settling and the copies see held spheres as deposit "
		"crystals; each crystal in flight tests the held spheres within twice its capture reach of where its list was "
		"made, remade once it has moved by that reach or the held set changed.\n\n"
		"Rolling on walls (fluidViscosity > 0 and the walls' shear rates set by setWallShear): a lone crystal landing "
		"on a wall element whose shear rate G exceeds the critical one G_c = mu_r F_adh / (momentFactor pi mu a^2) (the "
		"flow's moment about the contact point, momentFactor pi mu a^3 G, beats the rolling limit mu_r a F_adh) is not "
		"captured: it lands (pull-in) and rolls along the wall, without slip, in the direction of the wall's shear at "
		"v = (10/14) G a (1 - G_c/G) (the steady rolling of the full law in a shear flow with free-space Stokes drag and "
		"rotational drag: tests/test_contact_law.py), kinematically (its translations blocked, forces "
		"ignored; the fluid still feels its drag), kept at contact with the nearest wall element within range. It is "
		"captured where it meets a deposit crystal (touching it) or reaches a wall element with G <= G_c, joins a "
		"crystal in flight that meets it (then flies on in the agglomerate), and flies on when no wall element is "
		"within range (an edge). An agglomerate (rollAgglomerates) that lands on one member, the others above the wall's "
		"range, rolls on that member's contact (radius a, rolling limit mu_r a F_adh) under the flow's moment about it, "
		"its members at rest at heights h_i: sum_i pi mu G (6 a_i h_i^2 + 4 a_i^3) (each one's Stokes drag at its centre "
		"times its lever, and its rotational drag; 10 pi mu a^3 G for a lone crystal), so G_c is the lone crystal's "
		"times 10 a^3 / sum_i (6 a_i h_i^2 + 4 a_i^3): a doublet standing on the wall rolls at a seventh of a crystal's "
		"G_c. One lying on two members is captured (tipping it over lifts a contact against F_adh over a lever of a "
		"diameter). It moves at v = (10/14) G a_e (1 - G_c/G), a_e its volume-equivalent radius, all members alike and "
		"without turning (its tumbling and the members' shielding are left out). Sliding is left out: its edge mu_s F_adh / (6 pi mu a^2) lies above G_c whenever "
		"mu_r < 1.67 mu_s. The rolling state is not part of a checkpoint: a roller resumes in flight at the wall and "
		"lands again at the next step.\n\n"
		"Bouncing (bounce): a body that enters a capture or join range faster, along the pair's normal, than the sticking "
		"edge v* = sqrt(2 F_adh delta / M) sqrt(1 - e^2) / e (adhesion pulls it in over delta, the impact keeps e of the "
		"speed, adhesion must stop it within delta; M the body's mass, the reduced mass for two bodies in flight; e the "
		"pair's restitution) is not captured: it leaves along the normal at the full law's exit speed "
		"sqrt(e^2 (v_n^2 + k) - k), k = 2 F_adh delta / M (pulled in over delta, rebound at e, slowed over delta on the "
		"way out), momentum kept, and flies on (the full law's edge: one crystal sticks up to 1.0 v* and bounces at 1.4 v*, "
		"bench/capture_vs_full.json part sticking). With bounce, a body within range at gap g moving away from its "
		"partner at w escapes it (is not captured) iff w^2 > k (delta - g) / delta, adhesion then cannot pull it back "
		"(a bounced body leaves from the range's edge); otherwise it is captured. With bounce and fluidViscosity > 0, a lone crystal arriving at a "
		"deposit crystal does not stay where the drag of its tangential velocity (the flow's, which it follows), "
		"6 pi mu a^2 |v_t| about the contact point, beats the pair's rolling limit mu_r R* F_adh (R* = r_i r_j / (r_i + "
		"r_j)): it goes on past it (its normal velocity removed), as the full law's crystal rolls over a deposit "
		"crystal that sticks out into the flow (the rotational drag of the local vorticity is left out there).",
		// landing and settling
		((bool, pullInTravel, true, , "Land a body captured by a wall where the full law's adhesion would bring it: moved along the wall by its tangential velocity times the pull-in time t = (sqrt(v_n^2 + 2 a gap) - v_n)/a, a = F_adh/M (false: straight onto the wall). Onto a deposit crystal it always lands straight: a translation along a sphere's tangent would leave it hanging off the sphere."))
		((Real, rollTime, 0, , "After landing on a wall, a lone crystal rolls along it by v_t rollTime (v_t its velocity along the wall at capture), up to the first deposit crystal in its way: the full law's roll after the impact, linear in v_t (scaledem/study/capture_roll.py measures rollTime with the full law; 0: no roll) [s]."))
		((bool, settle, true, , "Let a lone captured crystal roll to rest under the adhesive pulls (false: it stays where it was captured)."))
		((Real, settleStep, 0.02, , "Rolling step of the settling over the crystal's radius (a new contact within a step is found by bisection)."))
		((Real, maxSettleTravel, 4, , "Largest settling travel over the crystal's diameter; a crystal still rolling there stops (counted in nSettleTruncated)."))
		((long, nSettled, 0, , "Captured crystals that rolled while settling; set on resume."))
		((long, nSettleTruncated, 0, , "Settlings stopped at maxSettleTravel; set on resume."))
		((Real, settleTravel, 0, , "Summed settling travel of all captured crystals [m]; set on resume."))
		// capture surfaces, the inlet slab and the swept test
		((int, depositMask, 0, , "groupMask given to a crystal when it is captured (0: unchanged). With the walls' mask equal to it and sharing a bit with the collider's avoidSelfInteractionMask, deposit-deposit and deposit-wall pairs are never made: a captured crystal's own such pairs are erased at capture, so the deposit costs the collider nothing (SPEC.md section 4)."))
		((Vector3r, entrancePoint, Vector3r::Zero(), , "A point of the inlet plane [m] (with entranceNormal and entranceLength)."))
		((Vector3r, entranceNormal, Vector3r::UnitX(), , "Unit normal of the inlet plane, into the domain."))
		((Real, entranceLength, 0, , "Crystals in flight whose centre is within this distance downstream of the inlet plane (a slab: not upstream of it, where a scene like the valve, injecting mid-domain, has walls to capture on) are neither captured nor joined: crystals appear there (the injection slab), already within the adhesive ranges of the wall and of the crystals injected next to them; captured at birth they build a pile in the slab that stops the injection (seen, bench/deposit_cost.py). 0: none [m]."))
		((Real, sweptFraction, 0.5, , "Largest fraction of the smallest adhesive range a crystal may move in one step, at twice the fastest crystal's speed (a pair approaching head-on)."))
		((Real, minRange, 0, Attr::readonly, "Smallest adhesive range of the crystals' materials [m] (set on the first step)."))
		((Real, maxSpeed, 0, Attr::readonly, "Fastest crystal in flight at the last step [m/s]."))
		// counters and largest values (the checkpointed ones: checkpointCounters)
		((long, nCaptured, 0, , "Crystals captured so far (members of captured agglomerates included); set on resume."))
		((long, nCaptureEvents, 0, , "Capture events (one per captured agglomerate or lone crystal); set on resume."))
		((long, nJoins, 0, , "Joins of crystals or agglomerates in flight; set on resume."))
		((int, largestGroup, 1, Attr::readonly, "Members of the largest agglomerate in flight at the last step."))
		((Real, largestGroupMass, 0, Attr::readonly, "Mass of the largest agglomerate (or lone crystal) in flight at the last step [kg]."))
		((Real, maxSpeedSeen, 0, , "Largest maxSpeed since it was last reset (set it to 0 to restart) [m/s]."))
		((Real, speedSqrtMass, 0, Attr::readonly, "Largest v sqrt(M) over the agglomerates and lone crystals in flight at the last step [m/s kg^0.5]: the escape speed of a body held by one contact falls as 1/sqrt(M), so this is what the energy margin compares (scaledem/study/capture_validity.py)."))
		((Real, speedSqrtMassSeen, 0, , "Largest speedSqrtMass since it was last reset."))
		((Real, approachSqrtMassSeen, 0, , "Largest v_n sqrt(M) over the capture events and joins so far: v_n the approach speed along the pair's normal at the range's edge (relative, for a join), M the mass the one contact holds (the captured body's; the reduced mass, for a join) [m/s kg^0.5]. The energy margin compares it (scaledem/study/capture_validity.py): the full law's sticking edge is a normal speed (bench/capture_vs_full.json part sticking). Set on resume."))
		((Real, largestMassSeen, 0, , "Largest largestGroupMass since it was last reset [kg]."))
		// the deposit grid
		((int, depositRebuild, 200, , "Steps between rebuilds of the deposit crystals' grid from the bodies (the engine adds its own captures as they happen; a non-dynamic sphere made elsewhere, e.g. restored on resume, is seen from the next rebuild; the first step builds it)."))
		((long, depositBuilt, -1, Attr::noSave | Attr::readonly, "Iteration of the last rebuild of the deposit grid (-1: none yet)."))
		((Real, gridCell, 0, , "Cell size of the deposit grid [m] (0: twice the largest sphere radius plus the smallest adhesive range, at the first build)."))
		// morphological copies
		((Real, morphFactor, 1, , "Morphological factor M: each captured crystal adds the volume of M crystals to the deposit, itself and M - 1 copies that land beside it, while the crystals in flight stay as many as the flow brings: the deposit grows at M times its rate, and deposit time is M times flow time (sediment-transport morphological acceleration). A copy starts where the captured crystal was in flight, offset sideways (across the capture's normal) by up to morphSpread diameters and one diameter farther back along the approach at each try, moves along that normal until it meets a deposit crystal or a wall (at most two diameters past the crystal's landing) and settles; a copy that finds no free start or nothing to land on in maxCloneTries tries stays owed (cloneDebt) and is placed at a later capture, so the deposit's volume is kept and only its place moves to where there is room."))
		((Real, morphSpread, 1, , "Largest sideways offset of a copy's approach over the crystal's diameter (uniform over the disc)."))
		((int, maxCloneTries, 20, , "Tries to place a copy before it is dropped."))
		((long, seed, 1, , "Random seed of the copies' placement (and their fraction)."))
		((shared_ptr<MassLedger>, ledger, , , "Ledger the copies are recorded in (MassLedger.addedMass); required when morphFactor > 1."))
		((shared_ptr<Engine>, coupling, , , "FoamCoupling engine the copies join (optional: a deposit felt as particles)."))
		((long, nClones, 0, , "Copies placed by the morphological factor; set on resume."))
		((Real, cloneDebt, 0, , "Copies owed: (M - 1) per crystal captured while morphFactor = M, minus those placed; a copy without room at its capture is placed at a later one; set on resume."))
		((long, nClonesNoStart, 0, , "Placements deferred for want of a free start within maxCloneTries tries; set on resume."))
		((long, nClonesNoLanding, 0, , "Placements deferred with a free start but nothing to land on; set on resume."))
		// bouncing
		((bool, bounce, false, , "Bodies arriving faster than the sticking edge bounce instead of sticking (see the class doc)."))
		((long, nBounces, 0, , "Bounces so far; set on resume."))
		((long, nRollOffs, 0, , "Arrivals at a deposit crystal that went on past it (the flow's moment above the rolling limit); set on resume."))
		// rolling on walls
		((Real, fluidViscosity, 0, , "Dynamic viscosity mu of the fluid for the rolling criterion on walls [Pa s] (0: no rolling, every landing on a wall is a capture)."))
		((Real, momentFactor, 10, , "The flow's moment about the contact point of a sphere at rest on a wall, over pi mu a^3 G: 10 with free-space Stokes drag at the centre and rotational drag (the coupled solver's forces), 13.98 with Goldman, Cox & Brenner's wall corrections."))
		((bool, rollAgglomerates, true, , "Agglomerates perched on one wall contact roll too (see the class doc); false: an agglomerate landing on a wall is captured."))
		((long, nRollStarts, 0, , "Landings on a wall that started a roll instead of a capture; set on resume."))
		((long, nRollStops, 0, , "Rolls that ended in a capture (a deposit crystal met, or a wall element with G <= G_c); set on resume."))
		((long, nRollReleased, 0, , "Rolls that ended with no wall element within range (the crystal flies on); set on resume."))
		((Real, rollTravel, 0, , "Summed travel of the rolling crystals [m]; set on resume."))
		((int, nRolling, 0, Attr::readonly, "Crystals rolling on walls at the last step."))
		// held spheres across sector seams
		((shared_ptr<Engine>, seams, , , "SectorSeams of a sector scene (optional): a held sphere within its capture reach (its diameter plus its particle range) of a seam gets a rotated image beyond the other seam, so a crystal in flight near one seam is captured on, lands on and settles against the deposit held near the other, as across the whole ring. Deposit crystals still in the body list (captured since the last hold) and crystals in flight have no images: the study holds the deposit at every output, and joins across a seam are left out (dilute).")),
		/*init*/,
		/*ctor*/,
		.def("groups", &CaptureEngine::groupsPy, "Agglomerates in flight: a list of member-id lists (two or more members each), for a checkpoint.")
		.def("setGroups", &CaptureEngine::setGroups, (boost::python::arg("groups")), "Restores the agglomerates of groups() (with the crystals' new ids); members take their common velocity at the next step.")
		.def("capturedSizes", &CaptureEngine::capturedSizesPy, "{members: count} of the capture events so far (1: a lone crystal).")
		.def("setCapturedSizes", &CaptureEngine::setCapturedSizes, (boost::python::arg("sizes")), "Restores capturedSizes() (a checkpoint's).")
		.def("anchors", &CaptureEngine::anchorsPy, "{crystal id: wall element id} of the captured crystals: the wall (facet) a crystal was captured on, or that of the deposit crystal it was captured on (-1 if that had none). A deposit's region is its anchor's.")
		.def("setAnchors", &CaptureEngine::setAnchors, (boost::python::arg("anchors")), "Restores anchors() (a checkpoint's, with the crystals' new ids).")
		.def("hold", &CaptureEngine::hold, (boost::python::arg("ids")), "Deposit crystals (captured, non-dynamic spheres) that are about to leave YADE's body list (the caller erases them): the engine keeps each as a held sphere (centre, radius, mass, material, the wall of its chain) that crystals in flight are captured on, land on and settle against as on a deposit body, so the deposit's surface costs YADE's collider and integrator nothing. Returns nothing.")
		.def("setHeld", &CaptureEngine::setHeld, (boost::python::arg("pos"), boost::python::arg("radius"), boost::python::arg("mass"), boost::python::arg("anchor"), boost::python::arg("material")), "Replaces the held spheres (a checkpoint's: lists of centres, radii, masses and anchor walls, one material for all).")
		.def("nHeld", &CaptureEngine::nHeld, "Held spheres now (seam images not counted).")
		.def("nSeamImages", &CaptureEngine::nSeamImages, "Seam images of the held spheres now (see seams).")
		.def("setWallShear", &CaptureEngine::setWallShear, (boost::python::arg("ids"), boost::python::arg("shear")), "Shear rate vectors of the wall elements (list of facet ids, list of Vector3: the wall shear stress over mu, along the wall, in the direction of the near-wall flow) [1/s]; a wall element not set has none (a landing there is a capture).")
		.def("rollingIds", &CaptureEngine::rollingIds, "Ids of the crystals rolling on walls now.")
		.def("criticalShear", &CaptureEngine::criticalShear, (boost::python::arg("crystal"), boost::python::arg("wall")), "G_c of a crystal on a wall element (body ids) [1/s].")
		.def("rngState", &CaptureEngine::rngState, "State of the copies' random generator (text), for a checkpoint.")
		.def("restoreRng", &CaptureEngine::restoreRng, (boost::python::arg("state")), "Restores rngState().")
		.def("pullInTime", &capture_physics::pullInTime, (boost::python::arg("vn"), boost::python::arg("gap"), boost::python::arg("adhForce"), boost::python::arg("M")), "Pull-in time t = (sqrt(v_n^2 + 2 a gap) - v_n)/a, a = F_adh/M, from the range's edge (gap/v_n without adhesion, 0 if not approaching) [s]: CaptureEngine's landing.").staticmethod("pullInTime")
		.def("reducedMass", &capture_physics::reducedMass, (boost::python::arg("ma"), boost::python::arg("mb")), "Reduced mass m_a m_b/(m_a + m_b) [kg].").staticmethod("reducedMass")
		.def("effectiveRadius", &capture_physics::effectiveRadius, (boost::python::arg("ri"), boost::python::arg("rj")), "Effective radius R* = r_i r_j/(r_i + r_j) of two spheres in contact [m].").staticmethod("effectiveRadius")
		.def("bilinearRestitution", &capture_physics::bilinearRestitution, (boost::python::arg("kn"), boost::python::arg("kUnload")), "Restitution e = sqrt(k_n/k_unload) of a bilinear normal spring (1 if kUnload <= 0): the e of a pair in the bounce test.").staticmethod("bilinearRestitution")
		.def("escapesReceding", &capture_physics::escapesReceding, (boost::python::arg("vn"), boost::python::arg("adhForce"), boost::python::arg("M"), boost::python::arg("range"), boost::python::arg("gap")), "A body within range moving apart (approach speed vn <= 0) escapes iff vn^2 > 2 F_adh/M max(range - gap, 0) (always without adhesion or range).").staticmethod("escapesReceding")
		.def("adhesiveSpeedSquared", &capture_physics::adhesiveSpeedSquared, (boost::python::arg("adhForce"), boost::python::arg("range"), boost::python::arg("M")), "k = 2 F_adh delta/M: the squared speed adhesion adds over the range delta [m^2/s^2].").staticmethod("adhesiveSpeedSquared")
		.def("sticksOnImpact", &capture_physics::sticksOnImpact, (boost::python::arg("vn"), boost::python::arg("e"), boost::python::arg("k")), "An arrival at approach speed vn sticks iff e^2 (vn^2 + k) <= k, i.e. vn <= v* = sqrt(k) sqrt(1 - e^2)/e (k: adhesiveSpeedSquared).").staticmethod("sticksOnImpact")
		.def("bounceExitSpeed", &capture_physics::bounceExitSpeed, (boost::python::arg("vn"), boost::python::arg("e"), boost::python::arg("k")), "Exit speed sqrt(e^2 (vn^2 + k) - k) of a bounce (where sticksOnImpact is false) [m/s].").staticmethod("bounceExitSpeed")
		.def("rollingLimit", &capture_physics::rollingLimit, (boost::python::arg("muR"), boost::python::arg("rollR"), boost::python::arg("load")), "Rolling limit mu_r R* F: the largest moment a contact resists [N m].").staticmethod("rollingLimit")
		.def("dragMomentAboutContact", &capture_physics::dragMomentAboutContact, (boost::python::arg("viscosity"), boost::python::arg("a"), boost::python::arg("vt")), "Moment 6 pi mu a^2 |v_t| of the Stokes drag of the flow a sphere follows, about its contact point [N m].").staticmethod("dragMomentAboutContact")
		.def("criticalWallShear", &capture_physics::criticalWallShear, (boost::python::arg("muR"), boost::python::arg("adhForce"), boost::python::arg("momentFactor"), boost::python::arg("viscosity"), boost::python::arg("a")), "Critical wall shear rate G_c = mu_r F_adh/(momentFactor pi mu a^2) of a crystal on a wall [1/s] (criticalShear's formula).").staticmethod("criticalWallShear")
		.def("memberMoment", &capture_physics::memberMoment, (boost::python::arg("ai"), boost::python::arg("h")), "6 a_i h^2 + 4 a_i^3: the flow's moment over pi mu G about a wall contact on a member at rest at height h [m^3].").staticmethod("memberMoment")
		.def("loneMoment", &capture_physics::loneMoment, (boost::python::arg("a")), "10 a^3: a lone crystal's moment over pi mu G about its wall contact [m^3] (momentRatio = sum of memberMoment / loneMoment).").staticmethod("loneMoment")
		.def("rollingVelocity", &capture_physics::rollingVelocity, (boost::python::arg("a"), boost::python::arg("g"), boost::python::arg("Gc"), boost::python::arg("G")), "Rolling velocity (10/14) a (g - Gc)/g G of a crystal on a wall in the shear G (g = |G|) [m/s].").staticmethod("rollingVelocity")
		.def("counterNames", &CaptureEngine::counterNames, "Names of the counters a checkpoint saves and restores (scaledem/study/checkpoint.py).").staticmethod("counterNames")
	);
	// clang-format on
	DECLARE_LOGGER;

	// the counters a checkpoint saves and restores (scaledem/study/checkpoint.py reads this list)
	static inline const std::vector<std::string> checkpointCounters { "nCaptured", "nCaptureEvents", "nJoins", "maxSpeedSeen",
		                                                          "speedSqrtMassSeen", "approachSqrtMassSeen", "largestMassSeen",
		                                                          "nSettled", "nSettleTruncated", "settleTravel", "nClones", "cloneDebt",
		                                                          "nClonesNoStart", "nClonesNoLanding", "nBounces", "nRollStarts",
		                                                          "nRollStops", "nRollReleased", "rollTravel" };
	static boost::python::list                   counterNames(); // checkpointCounters as a list (Capture.cpp)

	// Capture.cpp: the step (action) and the capture records
	bool                                 inEntrance(const Vector3r& x) const
	{
		const Real s = (x - entrancePoint).dot(entranceNormal);
		return entranceLength > 0 && s >= 0 && s < entranceLength;
	}
	std::map<int, long>                  capturedSize;
	std::vector<Body::id_t>              anchor;  // by body id: the wall element it was captured on (-1: none)
	static constexpr Body::id_t          notCaptured = -2;
	std::vector<std::pair<Body::id_t, Body::id_t>> toErase; // deposit-deposit and deposit-wall pairs, erased after the loop
	boost::python::dict                  anchorsPy() const;
	void                                 setAnchors(const boost::python::dict& anchors);

	// CaptureAgglomerates.cpp: the agglomerates in flight
	std::vector<int>                     group;   // by body id: index in members, -1 for a lone crystal
	std::vector<std::vector<Body::id_t>> members; // agglomerates in flight (emptied when captured or merged)
	std::vector<std::vector<boost::weak_ptr<Body>>> who; // the same members: an erased one (outlet) is dropped, a reused id is not taken for it
	void                                 prune();
	void                                 translate(const std::vector<Body::id_t>& ids, const Vector3r& dx);
	std::vector<Body::id_t>              groupOf(Body::id_t id) const;
	void                                 join(Body::id_t a, Body::id_t b, const Vector3r& nab, Real gap);

	// CaptureIndex.cpp: the deposit grid and the wall elements
	// the deposit crystals (non-dynamic spheres): entries (id, position where it came to rest) in a
	// grid; an entry whose body is gone, moves or is dynamic (an id reused) is skipped
	struct DepositEntry {
		Body::id_t id;
		Vector3r   pos;
	};
	std::vector<DepositEntry>            depositEntries;
	CellGrid                             depositGrid;
	Real                                 depositRMax = 0;
	void                                 addDeposit(Body::id_t id);
	std::vector<Body::id_t>              depositsNear(const Vector3r& x, Real reach); // within reach + r_j of x: body ids, held ones as heldCode(k)
	struct Plane {
		Body::id_t id;
		Vector3r   p0, w; // a point, the unit normal towards the wall
	};
	std::vector<Plane>                   wallPlanes(const Vector3r& x, const Vector3r& inside, Real reach);
	std::vector<Body::id_t>              facetIds; // the wall elements, gathered once
	std::vector<Real>                    facetReach;
	CellGrid                             facetGrid;
	const std::vector<Body::id_t>&       facets();

	// CaptureLanding.cpp: landing, capture and settling
	Vector3r                             pullIn(Body::id_t id, const Vector3r& towards, Real gap, Real adhForce) const;
	Vector3r                             roll(Body::id_t id, const Vector3r& towards) const;
	bool                                 sweptOntoDeposit = false; // the last sweep stopped at a deposit crystal
	Real                                 sweep(const std::vector<Body::id_t>& ids, const Vector3r& dx, const std::map<Body::id_t, Vector3r>& inside);
	void                                 settleCrystal(Body::id_t id, const Vector3r& inside);
	void                                 capture(Body::id_t id, const Vector3r& normal, const Vector3r& dx, const Vector3r& rollDx, Body::id_t partner);

	// CaptureHeld.cpp: held spheres and seam images
	// held spheres (hold()): deposit crystals out of the body list; a deposit partner j < 0 is held
	// sphere -(j + 1), and the accessors below read either kind
	struct Held {
		Vector3r                pos;
		Real                    radius, mass;
		Body::id_t              anchor;
		shared_ptr<Material>    material;
		Real                    rangePP = 0; // the material's particle range (+inf if not adhesive), read once by addHeld: not per step
		bool                    image = false; // a seam image of the held sphere before it (not counted, not written)
	};
	std::vector<Held>                    held;
	CellGrid                             heldGrid;
	Real                                 heldRMax = 0;
	long                                 heldVersion = 0;
	// per body id: the held spheres within reach of where the list was made (a crystal in flight
	// tests only these until it has moved by more than the list's skin, or the held set changed)
	struct HeldList {
		Vector3r         at;
		Real             reach = -1;
		long             version = -1;
		std::vector<int> k;
	};
	std::vector<HeldList>                heldLists;
	static Body::id_t                    heldCode(int k) { return -(k + 1); }
	static int                           heldIndex(Body::id_t j) { return -j - 1; } // heldCode's inverse
	void                                 addHeld(const Held& h);
	void                                 hold(const boost::python::list& ids);
	void                                 setHeld(const boost::python::list& pos, const boost::python::list& radius, const boost::python::list& mass,
	                                             const boost::python::list& anchor, const shared_ptr<Material>& material);
	long                                 nHeld() const { return long(held.size()) - nImages; }
	long                                 nImages = 0;
	long                                 nSeamImages() const { return nImages; }
	void                                 addSeamImages(Held h); // (a copy: it appends to held)
	void                                 captureOnHeld();
	Vector3r                             depPos(Body::id_t j) const;
	Real                                 depRadius(Body::id_t j) const;
	Real                                 depMass(Body::id_t j) const;
	const Material*                      depMaterial(Body::id_t j) const;

	// CaptureCopies.cpp: the morphological factor's copies
	std::mt19937_64                      rng;
	bool                                 seeded = false;
	std::string                          rngState() const;
	void                                 restoreRng(const std::string& state);
	void                                 addClones(Body::id_t id, const Vector3r& normal, const Vector3r& inside, Body::id_t wall);
	bool                                 freeAt(const Vector3r& x, Real r, const Vector3r& inside);

	// CaptureRolling.cpp: rolling on walls, bouncing and rolling off deposit crystals
	// rolling on walls: each roller's nearest wall pair within range, found by the interaction loop
	struct Roll {
		boost::weak_ptr<Body> who;
		Vector3r              inside;       // a point it had in the fluid (wallPlanes' side)
		Body::id_t            wall = -1;    // the nearest wall element within range at this step (-1: none)
		Vector3r              n;            // towards it
		Real                  gap = 0;
		std::vector<boost::weak_ptr<Body>> all; // its members (the crystal itself, alone), unblocked when it stops
	};
	std::map<Body::id_t, Roll>           rollers;
	std::vector<Vector3r>                wallShear; // by facet id
	bool                                 rollingOn() const { return fluidViscosity > 0 && !wallShear.empty(); }
	Vector3r                             shearOn(Body::id_t wall, const Vector3r& n) const; // along the wall
	Real                                 criticalShear(Body::id_t crystal, Body::id_t wall) const;
	void                                 setWallShear(const boost::python::list& ids, const boost::python::list& shear);
	boost::python::list                  rollingIds() const;
	void                                 meetWall(Body::id_t id, const Vector3r& n, Real gap, Real adhForce, Body::id_t wall);
	void                                 stopRolling(Body::id_t id); // of the roll id or its agglomerate is in
	Body::id_t                           rollerKey(Body::id_t id) const; // the roll id or its agglomerate is in (-1: none)
	Real                                 momentRatio(Body::id_t id, const Vector3r& n, Real& ae) const; // the flow's moment on id's agglomerate on its one wall contact over a lone crystal's (0: it lies on two)
	void                                 moveRollers();
	bool                                 escapes(Body::id_t a, Body::id_t b, const Vector3r& n, Real adhForce, Real range, Real e, Real gap);
	bool                                 rollsOff(Body::id_t a, const Vector3r& n, Real adhForce, Real rollR, Real muR);
};
REGISTER_SERIALIZABLE(CaptureEngine);

} // namespace yade
