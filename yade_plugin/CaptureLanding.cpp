// CaptureEngine (Capture.hpp): landing and settling: the pull-in, the roll after the impact, the sweep
// to the first contact, the capture itself and the settling of a captured crystal.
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

Vector3r CaptureEngine::pullIn(Body::id_t id, const Vector3r& towards, Real gap, Real adhForce) const
{
	// the full law's pull-in: from the range's edge the adhesive force closes the gap in
	// t = (sqrt(v_n^2 + 2 a gap) - v_n)/a, a = F_adh/M, while the body keeps its velocity along the
	// surface (the drag over t ~ 1e-5 s changes it little): it lands that much downstream
	const std::vector<Body::id_t> G = groupOf(id);
	Real                          M = 0;
	for (Body::id_t i : G)
		M += Body::byId(i, scene)->state->mass;
	const Vector3r& v  = Body::byId(id, scene)->state->vel;
	const Real      vn = v.dot(towards);
	const Vector3r  vt = v - vn * towards;
	const Real      t  = capture_physics::pullInTime(vn, gap, adhForce, M);
	return pullInTravel ? Vector3r(towards * gap + vt * t) : Vector3r(towards * gap);
}

Real CaptureEngine::sweep(const std::vector<Body::id_t>& ids, const Vector3r& dx, const std::map<Body::id_t, Vector3r>& inside)
{
	// first fraction of dx at which a moving member touches a deposit crystal, |d + t dx| = r_i + r_j,
	// or a wall element's plane (a polygon's corner met before the wall it was captured on)
	const Real aa = dx.squaredNorm();
	sweptOntoDeposit = false;
	if (!(aa > 0)) return 0;
	Real tMin = 1;
	for (Body::id_t i : ids) {
		const Body*    bi = Body::byId(i, scene).get();
		const Real     ri = static_cast<const Sphere*>(bi->shape.get())->radius;
		const Vector3r pi = bi->state->pos;
		for (const Plane& pl : wallPlanes(pi, inside.at(i), ri + std::sqrt(aa))) {
			const Real toward = pl.w.dot(dx);
			if (toward <= 1e-9 * std::sqrt(aa)) continue; // along the plane (a roll on it): round-off must not stop it
			const Real t = (pl.w.dot(pl.p0 - pi) - ri) / toward;
			if (t < tMin) {
				tMin             = math::max(t, Real(0));
				sweptOntoDeposit = false;
			}
		}
		for (Body::id_t j : depositsNear(pi, ri + std::sqrt(aa))) {
			const Real     R  = ri + depRadius(j);
			const Vector3r d  = pi - depPos(j);
			const Real     b  = 2 * d.dot(dx);
			if (b >= 0) continue; // not moving towards it
			const Real c = d.squaredNorm() - R * R;
			if (c <= 0) { // touching already
				sweptOntoDeposit = true;
				return 0;
			}
			const Real disc = b * b - 4 * aa * c;
			if (disc < 0) continue;
			const Real t = (-b - std::sqrt(disc)) / (2 * aa);
			if (t < tMin) {
				tMin             = math::max(t, Real(0));
				sweptOntoDeposit = true;
			}
		}
	}
	return tMin;
}

namespace {
	struct Pull { // an adhesive partner of a settling crystal: a deposit sphere or a wall plane
		bool     wall;
		Vector3r c;      // sphere centre, or a point of the plane
		Vector3r w;      // plane: unit normal towards the wall
		Real     reach;  // sphere: r + r_j (contact distance); plane: r
		Real     range;  // adhesive range (surface gap)
		Real     force;  // F_adh
		Real     rollR;  // R* of the contact
		Real     gap(const Vector3r& x) const { return wall ? w.dot(c - x) - reach : (c - x).norm() - reach; }
		Vector3r towards(const Vector3r& x) const { return wall ? w : Vector3r((c - x).normalized()); }
	};
}

void CaptureEngine::settleCrystal(Body::id_t id, const Vector3r& inside)
{
	// quasi-static rolling of a captured crystal down its adhesive pulls (see the class doc)
	const shared_ptr<Body>& b   = Body::byId(id, scene);
	const auto*             mat = adhMat(b.get());
	if (!mat) return;
	const Real r = static_cast<const Sphere*>(b->shape.get())->radius, m = b->state->mass;
	const Real maxTravel = maxSettleTravel * 2 * r;
	Vector3r   x         = b->state->pos;
	std::vector<Pull> P;
	Real       muR = mat->rollingFriction;
	for (const Plane& pl : wallPlanes(x, inside, r + mat->adhRangePW + maxTravel)) {
		const auto* om = adhMat(Body::byId(pl.id, scene).get());
		if (!om) continue;
		P.push_back(Pull { true, pl.p0, pl.w, r, math::min(mat->adhRangePW, om->adhRangePW),
		                   (mat->fAdh < om->fAdh ? mat : om)->adhesion(m), r });
		muR = math::min(muR, om->rollingFriction);
	}
	const size_t nWall = P.size();
	for (Body::id_t j : depositsNear(x, r + mat->adhRangePP + maxTravel)) {
		if (j == id) continue;
		const auto* om = dynamic_cast<const AdhesiveFrictMat*>(depMaterial(j));
		if (!om) continue;
		const Real     rj = depRadius(j);
		const Real     rg = math::min(mat->adhRangePP, om->adhRangePP);
		const Vector3r xj = depPos(j);
		if ((xj - x).norm() > r + rj + rg + maxTravel) continue;
		const Real F = (mat->fAdh < om->fAdh ? mat : om)->adhesion(math::min(m, depMass(j)));
		P.push_back(Pull { false, xj, Vector3r::Zero(), r + rj, rg, F, capture_physics::effectiveRadius(r, rj) });
		muR = math::min(muR, om->rollingFriction);
	}
	const Real       tol = 1e-6 * r;
	std::vector<int> on; // the contacts
	for (size_t k = 0; k < P.size(); ++k)
		if (P[k].gap(x) <= tol) on.push_back(int(k));
	// onto every contact at once: alternating projections (exact in one pass for a single contact;
	// two or three converge geometrically), stopped once no gap exceeds a thousandth of tol
	auto project = [&](Vector3r y) {
		for (int it = 0; it < 20; ++it) {
			Real worst = 0;
			for (int k : on) {
				const Real g = P[k].gap(y);
				y += g * P[k].towards(y);
				worst = math::max(worst, math::abs(g));
			}
			if (worst <= 1e-3 * tol) break;
		}
		return y;
	};
	// start on the contacts: a landing moved along one wall element may have crossed the plane
	// of the next (a polygon's corner)
	x = project(x);
	auto nearestWall = [&](const Vector3r& y) {
		int best = -1;
		for (size_t k = 0; k < nWall; ++k)
			if (best < 0 || P[k].gap(y) < P[best].gap(y)) best = int(k);
		return best;
	};
	// the deposit pulls that can matter within 2 r of where they were gathered (a gap changes by at
	// most the distance moved): the loop below tests only these, gathered again after r of travel
	// (the same result as testing all P, which a dense deposit makes hundreds long)
	std::vector<int> A;
	Vector3r         x0;
	auto             gather = [&]() {
                A.clear();
                x0 = x;
                for (size_t k = 0; k < P.size(); ++k)
                        if (k < nWall || P[k].gap(x) <= math::max(P[k].range, Real(0)) + 2 * r) A.push_back(int(k));
	};
	gather();
	Real travel = 0;
	for (int iter = 0; !on.empty() && iter < 100 + int(10 * maxTravel / (settleStep * r)); ++iter) {
		if ((x - x0).norm() > r) gather();
		// the pulls: the nearest wall element within range, each deposit crystal within range
		Vector3r  G  = Vector3r::Zero();
		const int kw = nearestWall(x);
		if (kw >= 0 && P[kw].gap(x) <= P[kw].range) G += P[kw].force * P[kw].w;
		for (const int k : A)
			if (k >= int(nWall) && P[k].gap(x) <= P[k].range) G += P[k].force * P[k].towards(x);
		// a contact the pulls lift it off is left (one of two or more)
		if (on.size() > 1)
			on.erase(std::remove_if(on.begin(), on.end(), [&](int k) { return G.dot(P[k].towards(x)) < 0; }), on.end());
		if (on.size() > 2 || G.dot(P[on[0]].towards(x)) < 0) break;
		Vector3r t;
		if (on.size() == 1) {
			const Vector3r n = P[on[0]].towards(x);
			t                = G - G.dot(n) * n;
		} else {
			Vector3r d = P[on[0]].towards(x).cross(P[on[1]].towards(x));
			if (d.norm() < 1e-12) break;
			d.normalize();
			t = G.dot(d) * d;
		}
		Real rollR = P[on[0]].rollR;
		for (int k : on)
			rollR = math::min(rollR, P[k].rollR);
		if (t.norm() * r <= capture_physics::rollingLimit(muR, rollR, (G - t).norm()) || t.norm() <= 1e-12 * G.norm()) break;
		const Vector3r xn = project(x + settleStep * r * t.normalized());
		// a new contact within the step: bisect to it
		// a new contact within the step can only be one within about the step's length (the bisection
		// below tests only those)
		std::vector<int> B;
		const Real       stepReach = 2 * (xn - x).norm() + tol;
		for (const int k : A)
			if (P[k].gap(x) < stepReach && std::find(on.begin(), on.end(), k) == on.end()) B.push_back(k);
		auto touches = [&](const Vector3r& y) {
			for (const int k : B)
				if (P[k].gap(y) < 0) return true;
			return false;
		};
		Vector3r next = xn;
		if (touches(xn)) {
			// halved until the bracket is a quarter of tol long: the contact found is then within tol
			Real       lo = 0, hi = 1;
			const Real len = (xn - x).norm();
			for (int it = 0; it < 40 && (hi - lo) * len > 0.25 * tol; ++it) {
				const Real mid = 0.5 * (lo + hi);
				(touches(project(x + mid * (xn - x))) ? hi : lo) = mid;
			}
			next = project(x + lo * (xn - x));
			for (const int k : B)
				if (P[k].gap(next) <= tol) on.push_back(k);
		}
		travel += (next - x).norm();
		x = next;
		if (travel > maxTravel) {
			nSettleTruncated += 1;
			break;
		}
	}
	if (travel > 0) {
		nSettled += 1;
		settleTravel += travel;
	}
	b->state->pos = x;
}

Vector3r CaptureEngine::roll(Body::id_t id, const Vector3r& towards) const
{
	// the full law's roll along the wall after the impact: v_t x rollTime (a lone crystal)
	if (groupOf(id).size() > 1) return Vector3r::Zero();
	const Vector3r& v = Body::byId(id, scene)->state->vel;
	return (v - v.dot(towards) * towards) * rollTime;
}

void CaptureEngine::capture(Body::id_t id, const Vector3r& normal, const Vector3r& dx, const Vector3r& rollDx, Body::id_t partner)
{
	const std::vector<Body::id_t> ids = groupOf(id);
	if (rollerKey(id) >= 0) {
		nRollStops += 1;
		stopRolling(id);
	}
	// the energy margin's speed: the approach along the capture's normal at the range's edge, of
	// the mass the one contact will hold
	Real M = 0;
	for (Body::id_t i : ids)
		M += Body::byId(i, scene)->state->mass;
	approachSqrtMassSeen = math::max(approachSqrtMassSeen, std::abs(Body::byId(id, scene)->state->vel.dot(normal)) * std::sqrt(M));
	std::map<Body::id_t, Vector3r> inFlight; // where each was before the landing (inside the fluid)
	for (Body::id_t i : ids)
		inFlight[i] = Body::byId(i, scene)->state->pos;
	translate(ids, sweep(ids, dx, inFlight) * dx);
	if (!sweptOntoDeposit && rollDx.squaredNorm() > 0) {
		// on the wall: the roll along it, along the corner where it landed on two wall elements
		const Vector3r x = Body::byId(id, scene)->state->pos;
		const Real     r = static_cast<const Sphere*>(Body::byId(id, scene)->shape.get())->radius;
		std::vector<Vector3r> on;
		for (const Plane& pl : wallPlanes(x, inFlight[id], r + rollDx.norm()))
			if (std::abs(pl.w.dot(pl.p0 - x) - r) <= 1e-6 * r) on.push_back(pl.w);
		Vector3r roll = rollDx;
		if (on.size() == 1) roll -= on[0].dot(roll) * on[0];
		else if (on.size() >= 2) {
			const Vector3r d = on[0].cross(on[1]);
			roll = d.norm() > 1e-9 ? Vector3r(roll.dot(d) / d.squaredNorm() * d) : Vector3r(roll - on[0].dot(roll) * on[0]);
		}
		translate(ids, sweep(ids, roll, inFlight) * roll);
	}
	const int g = group[id];
	for (Body::id_t i : ids) {
		const shared_ptr<Body>& b = Body::byId(i, scene);
		b->setDynamic(false);
		b->state->vel    = Vector3r::Zero();
		b->state->angVel = Vector3r::Zero();
		group[i]         = -1;
	}
	if (g >= 0) members[g].clear();
	// a lone crystal settles; so do an agglomerate's members, from the one that touched outwards
	// (each sees those settled before it)
	std::vector<Body::id_t> order(ids);
	const Vector3r          x0 = Body::byId(id, scene)->state->pos;
	std::sort(order.begin(), order.end(), [&](Body::id_t a, Body::id_t c) {
		return (Body::byId(a, scene)->state->pos - x0).squaredNorm() < (Body::byId(c, scene)->state->pos - x0).squaredNorm();
	});
	for (Body::id_t i : order) {
		if (settle) settleCrystal(i, inFlight[i]);
		addDeposit(i);
	}
	// the wall it rests on (for its region), and no more pairs with the deposit or the walls
	Body::id_t w = partner;
	if (partner < 0) w = held[heldIndex(partner)].anchor;
	else if (isSphere(Body::byId(partner, scene).get()))
		w = partner < (Body::id_t)anchor.size() && anchor[partner] != notCaptured ? anchor[partner] : -1;
	std::vector<Body::id_t> landed;   // the morphological factor's copies land beside each member
	for (Body::id_t i : ids) {
		if ((Body::id_t)anchor.size() <= i) anchor.resize(i + 1, notCaptured);
		anchor[i] = w;
		landed.push_back(i);
		const shared_ptr<Body>& b = Body::byId(i, scene);
		if (depositMask == 0) continue;
		b->groupMask = depositMask;
		for (const auto& kv : b->intrs) {
			const Body* o = Body::byId(kv.first, scene).get();
			if (o && !o->isDynamic()) toErase.emplace_back(i, kv.first);
		}
	}
	if (morphFactor > 1)
		for (Body::id_t i : landed)
			addClones(i, normal, inFlight[i], w);
	nCaptured += ids.size();
	nCaptureEvents += 1;
	capturedSize[int(ids.size())] += 1;
}

} // namespace yade
