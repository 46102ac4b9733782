// Constant-adhesion contact model for scale crystals (SPEC.md §2, seed eq. 11):
// Walton-Braun linear hysteresis in the normal direction, linear tangential spring with
// static/dynamic Coulomb limit, and a constant attractive force f_adh*g*min(m_i,m_j)
// acting whenever the surface gap is at most delta_adh.
#pragma once

#include <core/Dispatching.hpp>
#include <core/GlobalEngine.hpp>
#include <pkg/common/ElastMat.hpp>
#include <pkg/dem/FrictPhys.hpp>
#include <pkg/dem/ScGeom.hpp>

#include "ScaledemPhysics.hpp"

namespace yade {

// standardGravity, g in F_adh = f_adh*g*min(m_i,m_j): the seed gives f_adh as adhesion over weight,
// so g is the standard g as a unit, whatever the scene's gravity. Generated at build time from
// scaledem/physics.py (STANDARD_GRAVITY), the one definition of it.

class AdhesiveFrictMat : public FrictMat {
public:
	virtual ~AdhesiveFrictMat() = default;
	//- F_adh of a particle of this material and mass against an infinitely heavy partner [N].
	Real adhesion(Real mass) const { return fAdh * standardGravity * mass; }
	// clang-format off
	YADE_CLASS_BASE_DOC_ATTRS_CTOR(AdhesiveFrictMat, FrictMat,
		"Material of the constant-adhesion model (scale crystals and the walls they foul). "
		":yref:`ElastMat::young` is Young's modulus E [Pa]; :yref:`ElastMat::poisson` is the ratio ks/kn of "
		"tangential to loading stiffness. :yref:`FrictMat::frictionAngle` is ignored: friction comes from "
		"staticFriction and dynamicFriction. Walls (facets) carry this material too; their mass counts as infinite, "
		"and a wall material's restitution is the one of its particle-wall pairs.",
		((Real, restitution, 0.3, , "Normal restitution coefficient e in (0,1]; unloading stiffness K2 = K1/e^2. For a particle-wall pair the wall material's e is used."))
		((Real, staticFriction, 0.7, , "Static Coulomb coefficient mu_s: the limit a sticking contact must exceed to start sliding."))
		((Real, dynamicFriction, 0.7, , "Dynamic Coulomb coefficient mu_d: the limit while sliding."))
		((Real, fAdh, 0, , "Adhesive force over particle weight f_adh [-]: F_adh = f_adh*g*min(m_i,m_j)."))
		((Real, adhRangePP, 0, , "Adhesive range delta_adh for particle-particle pairs, an absolute surface gap [m]."))
		((Real, adhRangePW, 0, , "Adhesive range delta_adh for particle-wall pairs, an absolute surface gap [m]."))
		((Real, rollingFriction, 0, , "Rolling-friction coefficient mu_r [-] (Ai et al. 2011, type C): the rolling moment is capped at mu_r R* F_e. 0: no rolling resistance (a sphere rolls freely).")),
		createIndex();
	);
	// clang-format on
	REGISTER_CLASS_INDEX(AdhesiveFrictMat, FrictMat);
};
REGISTER_SERIALIZABLE(AdhesiveFrictMat);

class AdhesivePhys : public FrictPhys {
public:
	virtual ~AdhesivePhys() = default;
	// clang-format off
	YADE_CLASS_BASE_DOC_ATTRS_CTOR(AdhesivePhys, FrictPhys,
		"Physics of the constant-adhesion model. :yref:`NormPhys::kn` is the loading stiffness K1.",
		((Real, kUnload, 0, , "Unloading/reloading stiffness K2 = K1/e^2 [N/m]."))
		((Real, maxOverlap, 0, , "Largest overlap reached in the current contact [m]."))
		((Real, muS, 0.7, , "Static friction coefficient of the pair."))
		((Real, muD, 0.7, , "Dynamic friction coefficient of the pair."))
		((Real, adhForce, 0, , "Magnitude of the constant adhesive force F_adh [N]."))
		((Real, adhRange, 0, , "Surface gap up to which adhesion acts and the interaction lives [m]."))
		((bool, sliding, false, , "True while the tangential force is at the dynamic limit."))
		((bool, withWall, false, , "True for a particle-wall pair."))
		((bool, adhering, false, , "True when the adhesive force acted at the last step (for a wall pair: this is the particle's nearest wall element)."))
		((Real, muR, 0, , "Rolling-friction coefficient mu_r of the pair."))
		((Real, kRoll, 0, , "Rolling stiffness k_r = 2.25 K1 mu_r^2 R*^2 [N m/rad] (Ai et al. 2011)."))
		((Real, rollRadius, 0, , "Rolling radius R* = r1 r2/(r1 + r2); a sphere's radius against a wall [m]."))
		((Vector3r, rollMoment, Vector3r::Zero(), , "Rolling moment on body 1 [N m], perpendicular to the normal; part of a checkpoint.")),
		createIndex();
	);
	// clang-format on
	REGISTER_CLASS_INDEX(AdhesivePhys, FrictPhys);
};
REGISTER_SERIALIZABLE(AdhesivePhys);

class Ip2_AdhesiveFrictMat_AdhesiveFrictMat_AdhesivePhys : public IPhysFunctor {
public:
	void go(const shared_ptr<Material>& m1, const shared_ptr<Material>& m2, const shared_ptr<Interaction>& I) override;
	FUNCTOR2D(AdhesiveFrictMat, AdhesiveFrictMat);
	// clang-format off
	YADE_CLASS_BASE_DOC_ATTRS(Ip2_AdhesiveFrictMat_AdhesiveFrictMat_AdhesivePhys, IPhysFunctor,
		"Builds :yref:`AdhesivePhys`. Loading stiffness K1 = 2 k1 k2/(k1+k2) with k_i = E_i r_i (r_i the sphere "
		"radius; a wall takes the sphere's radius), i.e. K1 = E r for two equal spheres, as YADE's "
		":yref:`Ip2_FrictMat_FrictMat_FrictPhys`. K2 = K1/e^2 with e the smaller restitution of two particles, the "
		"wall material's restitution for a particle-wall pair. ks = K1 * min(poisson). F_adh = fAdh*g*min(m_i,m_j) "
		"(g = standardGravity, the unit of f_adh), a wall counting as infinitely heavy; fAdh and the range are the smaller of "
		"the two materials' values (adhRangePW for a particle-wall pair).",
	);
	// clang-format on
};
REGISTER_SERIALIZABLE(Ip2_AdhesiveFrictMat_AdhesiveFrictMat_AdhesivePhys);

class Law2_ScGeom_AdhesivePhys_ConstantAdhesion : public LawFunctor {
public:
	bool go(shared_ptr<IGeom>& ig, shared_ptr<IPhys>& ip, Interaction* I) override;
	FUNCTOR2D(ScGeom, AdhesivePhys);
	// clang-format off
	YADE_CLASS_BASE_DOC_ATTRS(Law2_ScGeom_AdhesivePhys_ConstantAdhesion, LawFunctor,
		"Walton-Braun hysteresis (no viscous damping) + Coulomb friction (static/dynamic) + constant adhesion. "
		"With overlap u: loading F = K1 u; unloading/reloading F = K2 (u - u0), u0 = u_max (1 - K1/K2); "
		"F = max(0, min(K1 u, K2 (u - u0))). The adhesive force F_adh pulls the pair together whenever the gap "
		"-u <= adhRange, in contact too. The interaction is erased when the gap exceeds adhRange. "
		"The Coulomb limit is mu times the repulsive (elastic) normal force, which balances adhesion at rest. "
		"Rolling resistance (Ai et al. 2011, type C without its viscous part): an elastic-plastic rolling moment "
		"M_r, incremented by -k_r times the relative rolling rotation (omega_1 - omega_2 without its normal part) "
		"times dt and capped at mu_r R* F_e (F_e the elastic normal force), holds a sphere on an incline below "
		"tan(theta) = mu_r and lets it roll at a = 5/7 g (sin(theta) - mu_r cos(theta)) above. "
		"Particle-particle adhesion is applied here; particle-wall adhesion by :yref:`NearestWallAdhesion`, once per "
		"particle, because a particle is within range of several facets of one wall.",
		((bool, sphericalBodies, true, , "Branch vectors from radii (spheres and facets); set false for other shapes."))
	);
	// clang-format on
};
REGISTER_SERIALIZABLE(Law2_ScGeom_AdhesivePhys_ConstantAdhesion);

class NearestWallAdhesion : public GlobalEngine {
public:
	void action() override;
	// clang-format off
	YADE_CLASS_BASE_DOC(NearestWallAdhesion, GlobalEngine,
		"Applies the particle-wall adhesive force F_adh of :yref:`AdhesivePhys` once per particle, along the normal of "
		"its nearest wall element (facet) within the adhesive range. Place it right after the InteractionLoop. "
		"Without it, walls do not adhere; with it, a tessellated wall pulls like one surface.");
	// clang-format on
	std::vector<Real>         bestGap; // per body, reset after use
	std::vector<Interaction*> best;
	std::vector<Body::id_t>   touched;
};
REGISTER_SERIALIZABLE(NearestWallAdhesion);

class AdhesiveTimeStep : public GlobalEngine {
public:
	void action() override;
	Real criticalStep() const;
	// clang-format off
	YADE_CLASS_BASE_DOC_ATTRS_INIT_CTOR_PY(AdhesiveTimeStep, GlobalEngine,
		"Critical time step of the constant-adhesion model and its check. dtCrit = 2/omega_max with "
		"omega_max^2 = 4 max(E r)/(e_min^2 m_min) over the spheres carrying :yref:`AdhesiveFrictMat`, e_min over the "
		"materials of the spheres and of the walls: a bound on the unloading (stiffest) branch K2 = K1/e^2 of any pair, "
		"particle-particle or particle-wall (K1 <= 2 E r, m_eff >= m_min/2). With `automatic` the "
		"engine sets O.dt = safetyFactor*dtCrit; otherwise a given O.dt above dtCrit is an error naming both.",
		((bool, automatic, true, , "Set O.dt to safetyFactor*dtCrit; if false, only check the O.dt given."))
		((Real, safetyFactor, 0.1, , "Fraction of dtCrit used when automatic (0.1 resolves a contact in about 30 steps at e = 0.3)."))
		((long, interval, 1000, , "Recompute every so many steps (new particles may be injected)."))
		((Real, dtCrit, NaN, Attr::readonly, "Last critical step computed [s].")),
		/*init*/,
		/*ctor*/,
		.def("critical", &AdhesiveTimeStep::criticalStep, "Compute and return dtCrit for the current bodies.")
	);
	// clang-format on
	long lastIter = -1;
};
REGISTER_SERIALIZABLE(AdhesiveTimeStep);

} // namespace yade
