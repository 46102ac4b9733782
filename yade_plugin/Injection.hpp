// Continuous injection of crystals over an inlet disc or annulus, removal at an outlet, and a
// mass ledger kept exactly: injected = present (suspended + adhered) + removed + lost.
#pragma once

#include <core/Body.hpp>
#include <core/GlobalEngine.hpp>
#include <lib/serialization/Serializable.hpp>
#include <random>

namespace yade {

class MassLedger : public Serializable {
public:
	void recordLost(const std::string& reason, Real mass);
	long presentCount(const Scene* scene) const;
	Real presentMass(const Scene* scene) const;
	std::vector<char> tracked; // by body id: inserted by an injector and still present
	// clang-format off
	YADE_CLASS_BASE_DOC_ATTRS_INIT_CTOR_PY(MassLedger, Serializable,
		"Counts and masses of injected, removed and lost particles. Present = injected - removed - lost, and "
		"present is also counted directly (presentCount/presentMass), so the balance is checked, not assumed.",
		((long, injectedCount, 0, Attr::readonly, "Particles injected."))
		((Real, injectedMass, 0, Attr::readonly, "Mass injected [kg]."))
		((long, removedCount, 0, Attr::readonly, "Particles removed at an outlet."))
		((Real, removedMass, 0, Attr::readonly, "Mass removed at an outlet [kg]."))
		((std::vector<std::string>, lostReasons, , Attr::readonly, "Why particles were lost (escaped, nan, ...)."))
		((std::vector<int>, lostCounts, , Attr::readonly, "Particles lost, per reason."))
		((std::vector<Real>, lostMasses, , Attr::readonly, "Mass lost, per reason [kg]."))
		((long, addedCount, 0, Attr::readonly, "Particles added to a deposit by the morphological factor (CaptureEngine.morphFactor): present + removed + lost = injected + added."))
		((Real, addedMass, 0, Attr::readonly, "Mass added to a deposit by the morphological factor [kg].")),
		/*init*/,
		/*ctor*/,
		.def("presentCount", &MassLedger::presentCountPy, "Tracked particles present in the scene now.")
		.def("presentMass", &MassLedger::presentMassPy, "Mass of the tracked particles present now [kg].")
		.def("restore", &MassLedger::restore, (boost::python::arg("state"), boost::python::arg("trackedIds")),
		     "Resume from a checkpoint: state is a dict with the attributes above (injectedCount, injectedMass, "
		     "removedCount, removedMass, lostReasons, lostCounts, lostMasses, and addedCount, addedMass if present); "
		     "trackedIds are the bodies re-created for the particles that were present.")
	);
	// clang-format on
	long presentCountPy() const;
	Real presentMassPy() const;
	void restore(const boost::python::dict& state, const std::vector<int>& trackedIds);
	void recordAdded(Body::id_t id, Real mass); // a particle the morphological factor added (tracked)
};
REGISTER_SERIALIZABLE(MassLedger);

class CrystalInjector : public GlobalEngine {
public:
	void action() override;
	std::mt19937_64 rng;
	bool            seeded = false;
	std::vector<Body::id_t> recent; // inserted lately, checked for overlap
	Real drawDiameter();
	Real        fluxWeightedRadius(Real u) const;
	Real        annularShape(Real rr) const; // developed annular profile between fluxInnerRadius and fluxRadius, 0 at both walls
	Real        annularMean() const;         // its mean over the annulus
	std::string rngState() const;
	void        restoreState(const std::string& rngText, const std::vector<Body::id_t>& recentIds);
	// clang-format off
	YADE_CLASS_BASE_DOC_ATTRS_INIT_CTOR_PY(CrystalInjector, GlobalEngine,
		"Inserts spheres at `massRate` over a disc (or annulus) of the inlet plane, at random positions that overlap "
		"no sphere inserted before and still near the inlet. Diameters: `diameter`, or log-normal with geometric "
		"standard deviation exp(`sizeSigma`) when sizeSigma > 0. New spheres get `velocity`, `material`, join "
		"`ledger` and, if `coupling` (a FoamCoupling) is set, the fluid coupling.",
		((Real, massRate, 0, , "Solid mass rate [kg/s]."))
		((Real, diameter, 0, , "Median diameter [m]."))
		((Real, sizeSigma, 0, , "Log-normal sigma (of ln d); 0 = one size."))
		((Vector3r, centre, Vector3r::Zero(), , "Centre of the inlet disc [m]."))
		((Vector3r, normal, Vector3r::UnitX(), , "Inlet normal, pointing into the domain."))
		((Real, outerRadius, 0, , "Outer radius of the disc/annulus where centres are placed [m]."))
		((Real, innerRadius, 0, , "Inner radius (annulus) [m]."))
		((Real, depth, 0, , "Centres are placed between 0 and depth along the normal (0: one diameter) [m]."))
		((Real, arcAngle, 2 * M_PI, , "Centres are placed at angles 0 to arcAngle about the normal, from `arcStart` (a sector of the disc or annulus) [rad]."))
		((Vector3r, arcStart, Vector3r::Zero(), , "Direction of angle 0 (projected on the inlet plane); zero: any direction perpendicular to the normal."))
		((Vector3r, velocity, Vector3r::Zero(), , "Initial velocity [m/s]; with fluxRadius > 0, the mean velocity of the Poiseuille profile."))
		((Real, fluxRadius, 0, , "0: centres uniform over the disc's area, all at `velocity`. > 0: the radius R of a tube whose Poiseuille flow brings the crystals: centres distributed as the flux, weight 1 - r^2/R^2 per area (crystals arrive as the fluid does), each at the local velocity 2 velocity (1 - r^2/R^2) [m]."))
		((Real, fluxInnerRadius, 0, , "> 0 (with fluxRadius): the flow is the developed laminar one of the annulus between fluxInnerRadius and fluxRadius (Bird, Stewart & Lightfoot 2.4; the valve's annulus): centres distributed as its flux, each at the local velocity, `velocity` being the annulus' mean [m]."))
		((shared_ptr<Material>, material, , , "Material of the new spheres (its density gives the mass)."))
		((shared_ptr<MassLedger>, ledger, , , "Ledger to record injections."))
		((shared_ptr<Engine>, coupling, , , "FoamCoupling engine to add the new spheres to (optional)."))
		((int, maxAttempts, 50, , "Random positions tried per sphere before it is deferred to the next step."))
		((long, seed, 1, , "Random seed (reproducible runs)."))
		((long, deferred, 0, Attr::readonly, "Insertions deferred for lack of space (the mass stays due)."))
		((int, mask, 1, , "groupMask of the new spheres."))
		((Real, massDebt, 0, , "Mass due but not yet inserted [kg]; part of a checkpoint.")),
		/*init*/,
		/*ctor*/,
		/*py*/
		.def("rngState", &CrystalInjector::rngState, "The random generator's state as text (seeded first if it was not), for a checkpoint.")
		.def("restoreState", &CrystalInjector::restoreState, (boost::python::arg("rng"), boost::python::arg("recent")), "Continue a checkpointed run: the generator's state (rngState()) and the spheres still near the inlet (their new ids), checked for overlap like recent insertions.")
	);
	// clang-format on
	DECLARE_LOGGER;
};
REGISTER_SERIALIZABLE(CrystalInjector);

class OutletRemover : public GlobalEngine {
public:
	void action() override;
	// clang-format off
	YADE_CLASS_BASE_DOC_ATTRS(OutletRemover, GlobalEngine,
		"Deletes tracked spheres whose centre crossed the outlet plane (point, outward normal): removed. Spheres "
		"outside the box [domainMin, domainMax] or with a non-finite position are deleted as lost ('escaped', 'nan'). "
		"Only spheres that can move are tested each step: the list of them is rebuilt every rescanInterval steps (a "
		"deposit at rest cannot cross the outlet; a loop over every body each step cost 0.38 ms per step at 5000 "
		"bodies, bench/deposit_cost.py), so a sphere that starts moving is seen within rescanInterval steps.",
		((Vector3r, point, Vector3r::Zero(), , "A point of the outlet plane [m]."))
		((Vector3r, normal, Vector3r::UnitX(), , "Outward normal of the outlet."))
		((Real, outletRadius, std::numeric_limits<Real>::infinity(), , "Only crossings within this distance of `point` count as the outlet [m]."))
		((Vector3r, domainMin, Vector3r::Constant(-std::numeric_limits<Real>::infinity()), , "Lower corner of the domain box [m]."))
		((Vector3r, domainMax, Vector3r::Constant(std::numeric_limits<Real>::infinity()), , "Upper corner of the domain box [m]."))
		((shared_ptr<MassLedger>, ledger, , , "Ledger shared with the injector."))
		((shared_ptr<Engine>, coupling, , , "FoamCoupling engine to remove deleted spheres from (optional)."))
		((int, rescanInterval, 20, , "Steps between rebuilds of the list of spheres that can move (dynamic or with a velocity); new crystals enter at the inlet, far more than rescanInterval steps of travel from the outlet. 1: every body every step."))
		((long, lastScan, -1, Attr::noSave, "Iteration of the last rebuild (-1: none yet)."))
		((std::vector<Body::id_t>, movable, , Attr::noSave | Attr::readonly, "Ids tested each step (rebuilt every rescanInterval steps)."))
	);
	// clang-format on
};
REGISTER_SERIALIZABLE(OutletRemover);

} // namespace yade
