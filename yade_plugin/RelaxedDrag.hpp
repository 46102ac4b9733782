// Drag that relaxes between fluid exchanges (issue 13): the fluid's drag coefficient and velocity
// at each coupled crystal (FoamCoupling with relaxDrag, YADE patch 0006), applied every DEM step,
// semi-implicitly, so the exchange interval is no longer tied to the crystals' relaxation time.
#pragma once

#include <core/GlobalEngine.hpp>

namespace yade {

class RelaxedDrag : public GlobalEngine {
public:
	void action() override;
	std::vector<long> seen; // by body id: the iteration its drag was last applied
	// clang-format off
	YADE_CLASS_BASE_DOC_ATTRS(RelaxedDrag, GlobalEngine,
		"Applies each coupled body's drag F = beta (u_f - v) at every DEM step, with beta and u_f from the last "
		"fluid exchange (FoamCoupling.relaxDrag, which then holds only the rest of the fluid force between exchanges). "
		"Semi-implicit: v is the velocity the integrator will give the body at the end of this step, "
		"v = (v0 + dt (F_o/m + g) + dt beta u_f / m) / (1 + dt beta / m), F_o the body's other forces of this step, so a "
		"step far above the relaxation time m / beta relaxes the body to its terminal velocity instead of overshooting. "
		"Static bodies get beta (u_f - v). The applied drag is summed per body for the fluid (the mean over the interval is "
		"its momentum source). Put it after every other force (and before an engine that redistributes forces among "
		"agglomerate members) and before NewtonIntegrator, whose damping must be 0.",
		((shared_ptr<Engine>, coupling, , , "The FoamCoupling engine (relaxDrag must be on)."))
		((Vector3r, gravity, Vector3r::Zero(), , "The integrator's gravity [m/s2] (part of the body's other forces)."))
		((long, nApplied, 0, Attr::readonly, "Drag applications (bodies x steps) so far."))
		((bool, carryNew, true, , "A coupled body that no exchange has reached yet (inserted since the last one) keeps its velocity: its other forces and gravity are cancelled until its first exchange gives it beta and u_f (an injected crystal moves with the flow it was inserted into instead of falling free)."))
		((long, nCarried, 0, Attr::readonly, "Body-steps carried so far (carryNew)."))
	);
	// clang-format on
};
REGISTER_SERIALIZABLE(RelaxedDrag);

} // namespace yade
