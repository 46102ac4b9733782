// CaptureEngine (Capture.hpp): rolling on walls (wall shear, critical shear, the rollers' moves) and
// the arrival tests of bounce: bouncing (escapes) and rolling off a deposit crystal (rollsOff).
#include "Capture.hpp"
#include "PresentBodies.hpp"
#include "SectorSeams.hpp"
#include <core/Scene.hpp>
#include <pkg/common/Facet.hpp>
#include <pkg/common/Sphere.hpp>
#include <core/Aabb.hpp>
#include <pkg/openfoam/FoamCoupling.hpp>
#include <algorithm>
#include <sstream>

#include "CaptureDetail.hpp"

namespace yade {

using namespace capture_detail;

Vector3r CaptureEngine::shearOn(Body::id_t wall, const Vector3r& n) const
{
	if (wall < 0 || wall >= (Body::id_t)wallShear.size()) return Vector3r::Zero();
	const Vector3r& G = wallShear[wall];
	return G - G.dot(n) * n;
}

Real CaptureEngine::criticalShear(Body::id_t crystal, Body::id_t wall) const
{
	// the flow's moment about the contact point, momentFactor pi mu a^3 G, against the rolling
	// limit mu_r a F_adh
	const Body* b  = Body::byId(crystal, scene).get();
	const Body* w  = Body::byId(wall, scene).get();
	const auto* m  = b ? adhMat(b) : nullptr;
	const auto* om = w ? adhMat(w) : nullptr;
	if (!isSphere(b) || !m || !om || !(fluidViscosity > 0)) return std::numeric_limits<Real>::infinity();
	if (!(momentFactor > 0)) throw std::invalid_argument("CaptureEngine.momentFactor must be > 0, got " + fmt(momentFactor));
	const Real a = static_cast<const Sphere*>(b->shape.get())->radius;
	return capture_physics::criticalWallShear(math::min(m->rollingFriction, om->rollingFriction), (m->fAdh < om->fAdh ? m : om)->adhesion(b->state->mass),
	                                          momentFactor, fluidViscosity, a);
}

void CaptureEngine::setWallShear(const boost::python::list& ids, const boost::python::list& shear)
{
	const int n = boost::python::len(ids);
	if (boost::python::len(shear) != n) throw std::invalid_argument("CaptureEngine.setWallShear: ids and shear must have the same length");
	for (int k = 0; k < n; ++k) {
		const Body::id_t i = boost::python::extract<Body::id_t>(ids[k]);
		const Body*      b = i >= 0 && i < (Body::id_t)scene->bodies->size() ? (*scene->bodies)[i].get() : nullptr;
		if (!b || !b->shape || b->shape->getClassIndex() != Facet::getClassIndexStatic())
			throw std::invalid_argument("CaptureEngine.setWallShear: body " + std::to_string(i) + " is not a wall element (Facet)");
		const Vector3r G = boost::python::extract<Vector3r>(shear[k]);
		if (!G.allFinite()) throw std::invalid_argument("CaptureEngine.setWallShear: the shear of wall element " + std::to_string(i) + " is not finite");
		if ((Body::id_t)wallShear.size() <= i) wallShear.resize(i + 1, Vector3r::Zero());
		wallShear[i] = G;
	}
}

boost::python::list CaptureEngine::rollingIds() const
{
	boost::python::list out;
	for (const auto& kv : rollers)
		out.append(kv.first);
	return out;
}

bool CaptureEngine::escapes(Body::id_t a, Body::id_t b, const Vector3r& n, Real adhForce, Real range, Real e, Real gap)
{
	// true: a (and b, in flight; b < 0: a fixed partner) do not stick: moving apart within range
	// faster than adhesion can stop over the rest of the range, or arriving faster than the
	// sticking edge (then bounced here)
	const std::vector<Body::id_t> A = groupOf(a), B = b >= 0 ? groupOf(b) : std::vector<Body::id_t>();
	Real                          ma = 0, mb = 0;
	for (Body::id_t i : A)
		ma += Body::byId(i, scene)->state->mass;
	for (Body::id_t i : B)
		mb += Body::byId(i, scene)->state->mass;
	const Vector3r va = Body::byId(a, scene)->state->vel, vb = b >= 0 ? Body::byId(b, scene)->state->vel : Vector3r::Zero();
	const Real     vn = (va - vb).dot(n); // approach speed along the normal a -> b
	const Real     M  = b >= 0 ? capture_physics::reducedMass(ma, mb) : ma;
	if (vn <= 0) return capture_physics::escapesReceding(vn, adhForce, M, range, gap);
	if (!(e > 0 && e < 1) || !(adhForce > 0) || !(range > 0)) return false; // no finite edge: sticks
	// pulled in over delta (v1^2 = vn^2 + k, k = 2 F_adh delta / M), rebound at e v1, slowed again
	// over delta on the way out: it escapes iff e^2 (vn^2 + k) > k, at sqrt(e^2 (vn^2 + k) - k)
	const Real k = capture_physics::adhesiveSpeedSquared(adhForce, range, M);
	if (capture_physics::sticksOnImpact(vn, e, k)) return false;
	const Real dv = vn + capture_physics::bounceExitSpeed(vn, e, k); // the normal relative velocity reversed, momentum kept
	for (Body::id_t i : A)
		Body::byId(i, scene)->state->vel -= (b >= 0 ? mb / (ma + mb) : Real(1)) * dv * n;
	for (Body::id_t i : B)
		Body::byId(i, scene)->state->vel += ma / (ma + mb) * dv * n;
	nBounces += 1;
	return true;
}

bool CaptureEngine::rollsOff(Body::id_t a, const Vector3r& n, Real adhForce, Real rollR, Real muR)
{
	// a lone crystal at a deposit crystal: the drag of the flow it follows, about the contact point,
	// against the pair's rolling limit; above it, it goes on past (normal velocity removed)
	if (!(fluidViscosity > 0) || groupOf(a).size() > 1) return false;
	const shared_ptr<Body>& b = Body::byId(a, scene);
	const Real              r = static_cast<const Sphere*>(b->shape.get())->radius;
	Vector3r&               v = b->state->vel;
	const Vector3r          vt = v - v.dot(n) * n;
	if (capture_physics::dragMomentAboutContact(fluidViscosity, r, vt.norm()) <= capture_physics::rollingLimit(muR, rollR, adhForce)) return false;
	if (v.dot(n) > 0) { // an arrival (the steps after it, while it passes within range, are not counted)
		v = vt;
		nRollOffs += 1;
	}
	return true;
}

Body::id_t CaptureEngine::rollerKey(Body::id_t id) const
{
	if (rollers.count(id)) return id;
	if (id < 0 || id >= (Body::id_t)group.size() || group[id] < 0) return -1;
	for (Body::id_t i : members[group[id]])
		if (rollers.count(i)) return i;
	return -1;
}

void CaptureEngine::stopRolling(Body::id_t id)
{
	const auto it = rollers.find(rollerKey(id));
	if (it == rollers.end()) return;
	for (const auto& w : it->second.all)
		if (const shared_ptr<Body> b = w.lock()) b->state->blockedDOFs = State::DOF_NONE;
	rollers.erase(it);
}

Real CaptureEngine::momentRatio(Body::id_t id, const Vector3r& n, Real& ae) const
{
	// the flow's moment about id's contact with the wall (normal n, towards it; id touching), each
	// member at rest at height h (its centre above the wall): Stokes drag 6 pi mu a_i G h times the
	// lever h, and the rotational drag 8 pi mu a_i^3 G/2; over a lone crystal's 10 pi mu a^3 G.
	// A member other than id within the wall range lies on the wall: the agglomerate cannot roll
	// on one contact (0). ae: the volume-equivalent radius (the rolling speed's)
	const Body* b   = Body::byId(id, scene).get();
	const Real  a   = static_cast<const Sphere*>(b->shape.get())->radius;
	const auto* mat = adhMat(b);
	const Real  rng = mat ? mat->adhRangePW : Real(0);
	Real        sum = 0, vol = 0;
	for (Body::id_t i : groupOf(id)) {
		const State* s  = Body::byId(i, scene)->state.get();
		const Real   ai = static_cast<const Sphere*>(Body::byId(i, scene)->shape.get())->radius;
		const Real   h  = a + (b->state->pos - s->pos).dot(n);
		if (i != id && h - ai <= rng) return 0;
		sum += capture_physics::memberMoment(ai, h);
		vol += ai * ai * ai;
	}
	ae = std::cbrt(vol);
	return sum / capture_physics::loneMoment(a);
}

void CaptureEngine::meetWall(Body::id_t id, const Vector3r& n, Real gap, Real adhForce, Body::id_t wall)
{
	// a crystal or an agglomerate within range of a wall element: captured, or (rolling on) a roll
	if (rollingOn() && (rollAgglomerates || groupOf(id).size() == 1)) {
		const auto it = rollers.find(rollerKey(id));
		if (it != rollers.end()) { // rolling: the nearest wall element within the range leads it
			if (id != it->first) { // another member of a rolling agglomerate within the range: it lies down there
				capture(id, n, pullIn(id, n, gap, adhForce), Vector3r::Zero(), wall);
				return;
			}
			if (it->second.wall < 0 || gap < it->second.gap) {
				it->second.wall = wall;
				it->second.n    = n;
				it->second.gap  = gap;
			}
			return;
		}
		const std::vector<Body::id_t>  ids = groupOf(id);
		std::map<Body::id_t, Vector3r> inside;
		for (Body::id_t i : ids)
			inside[i] = Body::byId(i, scene)->state->pos;
		const Vector3r dx = pullIn(id, n, gap, adhForce);
		const Real     G  = shearOn(wall, n).norm();
		Real           ae;
		// an agglomerate is judged by its members' heights where it lands (all land alike: they stay)
		const Real ratio = ids.size() == 1 ? Real(1) : momentRatio(id, n, ae);
		if (ratio > 0 && G > criticalShear(id, wall) / ratio) {
			translate(ids, sweep(ids, dx, inside) * dx);
			if (sweptOntoDeposit) { // its landing met a deposit crystal: held there
				capture(id, n, Vector3r::Zero(), Vector3r::Zero(), wall);
				return;
			}
			Roll R;
			R.who    = Body::byId(id, scene);
			R.inside = inside[id];
			R.wall   = wall;
			R.n      = n;
			R.gap    = 0;
			// moved by moveRollers, not by their forces (translations blocked; all of them blocked would
			// make it non-dynamic: a deposit crystal to every engine)
			for (Body::id_t i : ids) {
				R.all.push_back(Body::byId(i, scene));
				Body::byId(i, scene)->state->blockedDOFs = State::DOF_XYZ;
			}
			rollers[id] = R;
			nRollStarts += 1;
			return;
		}
	}
	capture(id, n, pullIn(id, n, gap, adhForce), roll(id, n), wall);
}

void CaptureEngine::moveRollers()
{
	std::vector<std::pair<Body::id_t, Roll>> stop;
	for (auto it = rollers.begin(); it != rollers.end();) {
		const Body::id_t       id = it->first;
		const shared_ptr<Body> b  = it->second.who.lock();
		Roll& R = it->second;
		if (!b || id >= (Body::id_t)scene->bodies->size() || (*scene->bodies)[id] != b || !b->isDynamic() || R.wall < 0) {
			// gone (the outlet: the members left behind fly on), or no wall element within range: off an
			// edge, it flies on
			for (const auto& w : R.all)
				if (const shared_ptr<Body> o = w.lock()) o->state->blockedDOFs = State::DOF_NONE;
			if (b && R.wall < 0) nRollReleased += 1;
			it = rollers.erase(it);
			continue;
		}
		const std::vector<Body::id_t> ids = groupOf(id);
		translate(ids, R.n * R.gap); // back onto the wall: a straight roll drifts off a curved one
		Real           a     = static_cast<const Sphere*>(b->shape.get())->radius;
		const Real     ratio = ids.size() > 1 ? momentRatio(id, R.n, a) : Real(1);
		const Vector3r G     = shearOn(R.wall, R.n);
		const Real     g = G.norm(), Gc = ratio > 0 ? criticalShear(id, R.wall) / ratio : std::numeric_limits<Real>::infinity();
		if (!(g > Gc)) {
			stop.emplace_back(id, R);
			++it;
			continue;
		}
		const Vector3r v = capture_physics::rollingVelocity(a, g, Gc, G);
		for (Body::id_t i : ids) {
			Body::byId(i, scene)->state->vel    = v;
			Body::byId(i, scene)->state->angVel = ids.size() > 1 ? Vector3r::Zero() : Vector3r(v.cross(R.n) / a); // agglomerates do not spin
		}
		rollTravel += v.norm() * scene->dt;
		R.wall = -1; // the next step's interaction loop finds it again
		++it;
	}
	for (const auto& s : stop) // onto a wall element where the flow cannot roll it: captured there
		capture(s.first, s.second.n, Vector3r::Zero(), Vector3r::Zero(), s.second.wall);
	nRolling = int(rollers.size());
}

} // namespace yade
