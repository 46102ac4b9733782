#include "SectorSeams.hpp"
#include "Capture.hpp"
#include "PresentBodies.hpp"
#include <core/Scene.hpp>
#include <pkg/common/Sphere.hpp>
#include <pkg/openfoam/FoamCoupling.hpp>
#include <cmath>
#include <set>

namespace yade {

YADE_PLUGIN((SectorSeams));
CREATE_LOGGER(SectorSeams);

Quaternionr SectorSeams::rotation(Real a) const { return Quaternionr(AngleAxisr(a, axis.normalized())); }

void SectorSeams::action()
{
	if (!(angle > 0 && angle <= M_PI)) throw std::invalid_argument("SectorSeams.angle must be in (0, pi], got " + std::to_string(angle));
	const Vector3r k  = axis.normalized();
	Vector3r       e1 = seam0 - seam0.dot(k) * k;
	if (!(e1.norm() > 0)) throw std::invalid_argument("SectorSeams.seam0 must not be parallel to the axis");
	e1.normalize();
	const Vector3r e2  = k.cross(e1);
	auto*          cap = dynamic_cast<CaptureEngine*>(capture.get());
	auto*          fc  = coupling ? dynamic_cast<FoamCoupling*>(coupling.get()) : nullptr;
	BodyContainer&       B = *scene->bodies;
	std::set<Body::id_t> done;
	for (Body::id_t id : presentBodyIds(scene)) {
		const shared_ptr<Body>& b = B[id];
		if (!b || !b->isDynamic() || !b->shape || b->shape->getClassIndex() != Sphere::getClassIndexStatic()) continue;
		const std::vector<Body::id_t> G = cap ? cap->groupOf(id) : std::vector<Body::id_t>(1, id);
		// an agglomerate is handled at its first member (only members go in `done`: lone crystals,
		// nearly all of them, cost no set insertion per step)
		if (G.size() > 1 && !done.insert(G[0]).second) continue;
		Real     M = 0;
		Vector3r C = Vector3r::Zero();
		for (Body::id_t i : G) {
			const State& s = *B[i]->state;
			M += s.mass;
			C += s.mass * s.pos;
		}
		C /= M;
		const Vector3r d  = C - axisPoint;
		const Real     th = std::atan2(d.dot(e2), d.dot(e1));   // in (-pi, pi]
		if (th >= 0 && th < angle) continue;
		// by whole sectors back into 0 <= theta < angle: one turn for a crossing, several for a body
		// placed outside the sector (an injector over the whole ring at the sector's share of the rate)
		const Real        turn = -std::floor(th / angle) * angle;
		const Quaternionr q    = rotation(turn);
		for (Body::id_t i : G) {
			State& s = *B[i]->state;
			s.pos    = axisPoint + q * (s.pos - axisPoint);
			s.vel    = q * s.vel;
			s.angVel = q * s.angVel;
			s.ori    = (q * s.ori).normalized();
			// the fluid's data of the last exchange, held until the next, turn with the body
			if (scene->forces.getPermForceUsed()) { // (reading an unused container's permanent forces is out of bounds)
				scene->forces.setPermForce(i, q * Vector3r(scene->forces.getPermForce(i)));
				scene->forces.setPermTorque(i, q * Vector3r(scene->forces.getPermTorque(i)));
			}
			if (fc && (size_t)i < fc->relaxUf.size()) fc->relaxUf[i] = q * fc->relaxUf[i];
		}
		nCrossed += 1;   // a body folded in from several sectors away counts once
		massCrossed += M;
		scene->doSort = true;   // the collider re-bins the moved bodies
	}
}

} // namespace yade
