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

namespace yade {

YADE_PLUGIN((Law2_ScGeom_AdhesivePhys_Capture)(CaptureEngine));
CREATE_LOGGER(CaptureEngine);

bool Law2_ScGeom_AdhesivePhys_Capture::go(shared_ptr<IGeom>& ig, shared_ptr<IPhys>& ip, Interaction*)
{
	auto* g = static_cast<ScGeom*>(ig.get());
	auto* p = static_cast<AdhesivePhys*>(ip.get());
	if (-g->penetrationDepth > p->adhRange) return false; // beyond the adhesive range: erase
	p->adhering    = !p->withWall && p->adhForce > 0;    // wall pairs: NearestWallAdhesion flags the nearest
	p->normalForce = Vector3r::Zero();
	p->shearForce  = Vector3r::Zero();
	return true;
}

namespace {
	bool isSphere(const Body* b) { return b && b->shape && b->shape->getClassIndex() == Sphere::getClassIndexStatic(); }

	std::string fmt(Real x)
	{
		std::ostringstream o;
		o.precision(4);
		o << x;
		return o.str();
	}
}

void CellGrid::cellRange(const Vector3r& lo, const Vector3r& hi, Vector3i& a, Vector3i& b) const
{
	for (int k = 0; k < 3; ++k) {
		a[k] = int(std::floor(lo[k] / h));
		b[k] = int(std::floor(hi[k] / h));
	}
}

namespace {
	long long cellKey(int i, int j, int k)
	{
		const long long o = 1 << 20; // 2^21 cells per axis: 0.3 m coils in 20 um cells fit
		return ((i + o) << 42) | ((j + o) << 21) | (k + o);
	}
}

void CellGrid::insert(int idx, const Vector3r& lo, const Vector3r& hi)
{
	Vector3i a, b;
	cellRange(lo, hi, a, b);
	for (int i = a[0]; i <= b[0]; ++i)
		for (int j = a[1]; j <= b[1]; ++j)
			for (int k = a[2]; k <= b[2]; ++k)
				cells[cellKey(i, j, k)].push_back(idx);
}

std::vector<int> CellGrid::near(const Vector3r& x, Real reach) const
{
	Vector3i a, b;
	cellRange(x - Vector3r::Constant(reach), x + Vector3r::Constant(reach), a, b);
	std::vector<int> out;
	for (int i = a[0]; i <= b[0]; ++i)
		for (int j = a[1]; j <= b[1]; ++j)
			for (int k = a[2]; k <= b[2]; ++k) {
				const auto it = cells.find(cellKey(i, j, k));
				if (it != cells.end()) out.insert(out.end(), it->second.begin(), it->second.end());
			}
	std::sort(out.begin(), out.end());
	out.erase(std::unique(out.begin(), out.end()), out.end());
	return out;
}

std::vector<Body::id_t> CaptureEngine::groupOf(Body::id_t id) const
{
	const int g = id < (Body::id_t)group.size() ? group[id] : -1;
	return g >= 0 ? members[g] : std::vector<Body::id_t>(1, id);
}

void CaptureEngine::translate(const std::vector<Body::id_t>& ids, const Vector3r& dx)
{
	for (Body::id_t i : ids)
		Body::byId(i, scene)->state->pos += dx;
}

void CaptureEngine::prune()
{
	who.resize(members.size());
	for (size_t g = 0; g < members.size(); ++g) {
		auto& G = members[g];
		auto& W = who[g];
		if (G.empty()) continue;
		W.resize(G.size());
		std::vector<Body::id_t>           keep;
		std::vector<boost::weak_ptr<Body>> keepW;
		for (size_t k = 0; k < G.size(); ++k) {
			const shared_ptr<Body> now = (G[k] < (Body::id_t)scene->bodies->size()) ? (*scene->bodies)[G[k]] : shared_ptr<Body>();
			const shared_ptr<Body> was = W[k].lock();
			if (now && (!was || was == now)) {
				keep.push_back(G[k]);
				keepW.push_back(now);
			} else if (G[k] < (Body::id_t)group.size())
				group[G[k]] = -1; // erased (its id may already be another crystal's)
		}
		if (keep.size() < 2) {
			for (Body::id_t i : keep)
				group[i] = -1;
			keep.clear();
			keepW.clear();
		}
		G = keep;
		W = keepW;
	}
}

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
	Real            t  = 0;
	if (adhForce > 0 && gap > 0) {
		const Real a = adhForce / M;
		t            = (std::sqrt(math::max(vn * vn + 2 * a * gap, Real(0))) - vn) / a;
	} else if (vn > 0)
		t = gap / vn;
	return pullInTravel ? Vector3r(towards * gap + vt * t) : Vector3r(towards * gap);
}

void CaptureEngine::addDeposit(Body::id_t id)
{
	const Body* b = Body::byId(id, scene).get();
	const Real  r = static_cast<const Sphere*>(b->shape.get())->radius;
	depositRMax   = math::max(depositRMax, r);
	depositGrid.insert(int(depositEntries.size()), b->state->pos, b->state->pos);
	depositEntries.push_back(DepositEntry { id, b->state->pos });
}

std::vector<Body::id_t> CaptureEngine::depositsNear(const Vector3r& x, Real reach)
{
	if (depositBuilt < 0 || scene->iter - depositBuilt >= depositRebuild || scene->iter < depositBuilt) {
		Real                          rMax = 0;
		const std::vector<Body::id_t> present(presentBodyIds(scene));
		for (Body::id_t i : present) {
			const Body* b = (*scene->bodies)[i].get();
			if (isSphere(b)) rMax = math::max(rMax, static_cast<const Sphere*>(b->shape.get())->radius);
		}
		if (!(depositGrid.h > 0)) depositGrid.h = gridCell > 0 ? gridCell : 2 * rMax + minRange;
		if (!(depositGrid.h > 0)) depositGrid.h = 1;   // no spheres and no range: one cell holds them all
		depositGrid.clear();
		depositEntries.clear();
		depositRMax = 0;
		for (Body::id_t i : present) {
			const Body* b = (*scene->bodies)[i].get();
			if (isSphere(b) && !b->isDynamic()) addDeposit(i);
		}
		depositBuilt = scene->iter;
	}
	std::vector<Body::id_t> out;
	for (int k : depositGrid.near(x, reach + depositRMax)) {
		const DepositEntry& e = depositEntries[k];
		const Body*         b = e.id < (Body::id_t)scene->bodies->size() ? (*scene->bodies)[e.id].get() : nullptr;
		if (isSphere(b) && !b->isDynamic() && b->state->pos == e.pos) out.push_back(e.id);
	}
	if (!held.empty())
		for (int k : heldGrid.near(x, reach + heldRMax))
			out.push_back(heldCode(k));
	std::sort(out.begin(), out.end());
	out.erase(std::unique(out.begin(), out.end()), out.end());
	return out;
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
	const AdhesiveFrictMat* adhMat(const Body* b) { return dynamic_cast<const AdhesiveFrictMat*>(b->material.get()); }
}

const std::vector<Body::id_t>& CaptureEngine::facets()
{
	if (facetIds.empty())
		for (const auto& b : *scene->bodies)
			if (b && b->shape && b->shape->getClassIndex() == Facet::getClassIndexStatic()) {
				Real R = 0; // its vertices' farthest distance from its position
				for (const auto& v : static_cast<const Facet*>(b->shape.get())->vertices)
					R = math::max(R, v.norm());
				facetIds.push_back(b->id);
				facetReach.push_back(R);
			}
	if (facetGrid.empty() && !facetIds.empty()) {   // cells of about one wall element
		facetGrid.h = *std::max_element(facetReach.begin(), facetReach.end());
		if (!(facetGrid.h > 0)) facetGrid.h = 1;
		for (size_t k = 0; k < facetIds.size(); ++k) {
			const Vector3r& c = Body::byId(facetIds[k], scene)->state->pos;
			facetGrid.insert(int(k), c - Vector3r::Constant(facetReach[k]), c + Vector3r::Constant(facetReach[k]));
		}
	}
	return facetIds;
}

std::vector<CaptureEngine::Plane> CaptureEngine::wallPlanes(const Vector3r& x, const Vector3r& inside, Real reach)
{
	// the planes of the wall elements within reach of x (not only those the collider paired a
	// crystal with: a landing may move it farther than the collider's sweep), each oriented
	// towards the wall from `inside`, a point the crystal had in the fluid (in flight): the side a
	// crossed plane is seen from would not tell
	std::vector<Plane> out;
	const std::vector<Body::id_t>& F = facets();
	if (F.empty()) return out;
	for (const int k : facetGrid.near(x, reach)) {
		const Body* o = Body::byId(F[k], scene).get();
		const auto* f = static_cast<const Facet*>(o->shape.get());
		if ((o->state->pos - x).norm() > facetReach[k] + reach) continue;
		const Vector3r nw = o->state->ori * f->normal, p0 = o->state->pos + o->state->ori * f->vertices[0];
		out.push_back(Plane { F[k], p0, nw.dot(p0 - inside) < 0 ? Vector3r(-nw) : nw });
	}
	return out;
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
		P.push_back(Pull { false, xj, Vector3r::Zero(), r + rj, rg, F, r * rj / (r + rj) });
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
		if (t.norm() * r <= muR * rollR * (G - t).norm() || t.norm() <= 1e-12 * G.norm()) break;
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

bool CaptureEngine::freeAt(const Vector3r& x, Real r, const Vector3r& inside)
{
	// no deposit crystal and no wall element overlaps a sphere r at x
	for (Body::id_t j : depositsNear(x, r))
		if ((depPos(j) - x).norm() < r + depRadius(j)) return false;
	for (const Plane& pl : wallPlanes(x, inside, r))
		if (pl.w.dot(pl.p0 - x) < r) return false;
	return true;
}

void CaptureEngine::addClones(Body::id_t id, const Vector3r& normal, const Vector3r& inside, Body::id_t wall)
{
	if (!ledger) throw std::invalid_argument("CaptureEngine.morphFactor > 1 needs CaptureEngine.ledger (the copies are counted there)");
	if (!(morphSpread >= 0)) throw std::invalid_argument("CaptureEngine.morphSpread must be >= 0");
	if (!seeded) {
		rng.seed((unsigned long)seed);
		seeded = true;
	}
	std::uniform_real_distribution<Real> U(0, 1);
	const shared_ptr<Body>& src = Body::byId(id, scene);
	const Real              r   = static_cast<const Sphere*>(src->shape.get())->radius;
	// the copies owed: M - 1 per captured crystal; one that finds no place here stays owed and is
	// placed at a later capture (the deposit's volume is kept; its place moves to where there is room)
	cloneDebt += morphFactor - 1;
	const Vector3r nn = normal.normalized(), e1 = nn.unitOrthogonal(), e2 = nn.cross(e1);
	FoamCoupling*  fc = coupling ? dynamic_cast<FoamCoupling*>(coupling.get()) : nullptr;
	int            attempts = 2 * int(std::ceil(morphFactor - 1));   // catches up as many owed copies as it owes itself
	while (cloneDebt >= 1 && attempts-- > 0) {
		shared_ptr<Body> b(new Body);
		b->shape          = shared_ptr<Sphere>(new Sphere(r));
		b->material       = src->material;
		b->state->mass    = src->state->mass;
		b->state->inertia = src->state->inertia;
		b->bound          = shared_ptr<Aabb>(new Aabb);
		b->groupMask      = depositMask != 0 ? depositMask : src->groupMask;
		bool placed       = false;   // dynamic until placed: not yet a deposit crystal to itself
		bool started      = false;
		for (int k = 0; k < maxCloneTries && !placed; ++k) {
			// from beside where the crystal was in flight, or farther back (a diameter more each try:
			// its own earlier copies, or the deposit around the path, may sit there), along the normal it
			// was captured along; later tries closer to its own path, which was free
			const Real shrink = 1 - Real(k) / maxCloneTries;
			const Real rho = morphSpread * 2 * r * std::sqrt(U(rng)) * shrink, th = 2 * M_PI * U(rng), back = 2 * r * k;
			const Vector3r S   = inside - back * nn + rho * (std::cos(th) * e1 + std::sin(th) * e2);
			if (!freeAt(S, r, inside)) continue;
			started       = true;
			b->state->pos = S;
			if (b->id < 0) scene->bodies->insert(b);
			const std::vector<Body::id_t> one(1, b->id);
			std::map<Body::id_t, Vector3r> from;
			from[b->id]      = S;
			const Vector3r dx = (back + math::max(Real(0), nn.dot(src->state->pos - inside)) + 4 * r) * nn;
			const Real     t  = sweep(one, dx, from);
			if (!(t < 1)) continue;   // nothing to land on within two diameters past the crystal's landing
			b->state->pos = S + t * dx;
			if (settle) settleCrystal(b->id, S);
			placed = true;
		}
		if (!placed) {   // no room here: the copy stays owed
			if (b->id >= 0) scene->bodies->erase(b->id, false);
			(started ? nClonesNoLanding : nClonesNoStart) += 1;
			break;
		}
		cloneDebt -= 1;
		b->setDynamic(false);
		addDeposit(b->id);
		if ((Body::id_t)anchor.size() <= b->id) anchor.resize(b->id + 1, notCaptured);
		anchor[b->id] = wall;
		if ((Body::id_t)group.size() <= b->id) group.resize(b->id + 1, -1);
		ledger->recordAdded(b->id, b->state->mass);
		if (fc) fc->insertBodyId(b->id);
		nClones += 1;
	}
}

std::string CaptureEngine::rngState() const
{
	std::ostringstream o;
	o << rng << " " << int(seeded);
	return o.str();
}

void CaptureEngine::restoreRng(const std::string& state)
{
	std::istringstream in(state);
	int s = 0;
	in >> rng >> s;
	if (in.fail()) throw std::invalid_argument("CaptureEngine.restoreRng: not a state of rngState()");
	seeded = s != 0;
}

boost::python::dict CaptureEngine::anchorsPy() const
{
	boost::python::dict d;
	for (Body::id_t i = 0; i < (Body::id_t)anchor.size(); ++i) {
		const Body* b = i < (Body::id_t)scene->bodies->size() ? (*scene->bodies)[i].get() : nullptr;
		if (b && isSphere(b) && !b->isDynamic() && anchor[i] != notCaptured) d[i] = anchor[i];
	}
	return d;
}

void CaptureEngine::setAnchors(const boost::python::dict& anchors)
{
	const boost::python::list keys = anchors.keys();
	for (int k = 0; k < boost::python::len(keys); ++k) {
		const Body::id_t i = boost::python::extract<Body::id_t>(keys[k]);
		if ((Body::id_t)anchor.size() <= i) anchor.resize(i + 1, notCaptured);
		anchor[i] = boost::python::extract<Body::id_t>(anchors[keys[k]]);
	}
}

void CaptureEngine::join(Body::id_t a, Body::id_t b, const Vector3r& nab, Real gap)
{
	const std::vector<Body::id_t> A = groupOf(a), B = groupOf(b);
	for (Body::id_t i : A) stopRolling(i);   // a roller met by a crystal in flight flies on with it
	for (Body::id_t i : B) stopRolling(i);
	Real                          ma = 0, mb = 0;
	Vector3r                      pa = Vector3r::Zero(), pb = Vector3r::Zero();
	for (Body::id_t i : A) {
		const State* s = Body::byId(i, scene)->state.get();
		ma += s->mass;
		pa += s->mass * s->vel;
	}
	for (Body::id_t i : B) {
		const State* s = Body::byId(i, scene)->state.get();
		mb += s->mass;
		pb += s->mass * s->vel;
	}
	// the pair's approach speed along the normal, with its reduced mass (the energy a join must hold)
	approachSqrtMassSeen = math::max(approachSqrtMassSeen, std::abs((pa / ma - pb / mb).dot(nab)) * std::sqrt(ma * mb / (ma + mb)));
	// close the gap about the centre of mass; one velocity that keeps the momentum
	translate(A, nab * gap * mb / (ma + mb));
	translate(B, -nab * gap * ma / (ma + mb));
	const Vector3r v = (pa + pb) / (ma + mb);
	int            g = group[a] >= 0 ? group[a] : group[b];
	if (g < 0) {
		g = int(members.size());
		for (size_t k = 0; k < members.size(); ++k)
			if (members[k].empty()) {
				g = int(k);
				break;
			}
		if (g == int(members.size())) members.emplace_back();
	}
	const int ga = group[a], gb = group[b];
	std::vector<Body::id_t> all(A);
	all.insert(all.end(), B.begin(), B.end());
	if (ga >= 0 && ga != g) members[ga].clear();
	if (gb >= 0 && gb != g) members[gb].clear();
	members[g] = all;
	who.resize(members.size());
	who[g].clear();
	for (Body::id_t i : all)
		who[g].push_back(Body::byId(i, scene));
	for (Body::id_t i : all) {
		group[i]         = g;
		State* s         = Body::byId(i, scene)->state.get();
		s->vel           = v;
		s->angVel        = Vector3r::Zero();
	}
	nJoins += 1;
}

void CaptureEngine::action()
{
	const size_t nb = scene->bodies->size();
	if (group.size() < nb) group.resize(nb, -1);
	if (!(minRange > 0)) {
		Real r = std::numeric_limits<Real>::infinity();
		for (const auto& m : scene->materials) {
			const auto* a = dynamic_cast<const AdhesiveFrictMat*>(m.get());
			if (!a) continue;
			if (a->adhRangePP > 0) r = math::min(r, a->adhRangePP);
			if (a->adhRangePW > 0) r = math::min(r, a->adhRangePW);
		}
		if (!std::isfinite(r))
			throw std::runtime_error("CaptureEngine: no AdhesiveFrictMat with an adhesive range > 0: the capture model needs adhRangePP or adhRangePW");
		minRange = r;
	}
	prune();
	const int adhesive = AdhesivePhys::getClassIndexStatic();
	for (const auto& I : *scene->interactions) {
		if (!I->isReal() || I->phys->getClassIndex() != adhesive) continue;
		const auto* p   = static_cast<const AdhesivePhys*>(I->phys.get());
		const auto* geo = static_cast<const ScGeom*>(I->geom.get());
		const Real  gap = -geo->penetrationDepth;
		if (gap > p->adhRange) continue;
		const Body::id_t  id1 = I->getId1(), id2 = I->getId2();
		const Body*       b1 = Body::byId(id1, scene).get();
		const Body*       b2 = Body::byId(id2, scene).get();
		const bool        s1 = isSphere(b1), s2 = isSphere(b2);
		const bool        f1 = s1 && b1->isDynamic(), f2 = s2 && b2->isDynamic(); // in flight
		// a crystal in flight within the entrance is neither captured nor joined yet
		if ((f1 && inEntrance(b1->state->pos)) || (f2 && inEntrance(b2->state->pos)))
			continue;
		const Vector3r&   n  = geo->normal;                                         // from 1 to 2
		const Real        close = math::max(gap, Real(0));
		if (f1 && f2 && group[id1] >= 0 && group[id1] == group[id2]) continue;
		if (bounce && (f1 || f2) && rollerKey(f1 ? id1 : id2) < 0) { // a roller's wall pair is its path, not an arrival
			const Real e = p->kUnload > 0 ? std::sqrt(p->kn / p->kUnload) : Real(1);
			if (f1 ? escapes(id1, f2 ? id2 : -1, n, p->adhForce, p->adhRange, e, close) : escapes(id2, -1, -n, p->adhForce, p->adhRange, e, close))
				continue;
			if (!(f1 && f2) && s1 && s2 && rollsOff(f1 ? id1 : id2, f1 ? n : Vector3r(-n), p->adhForce, p->rollRadius, p->muR))
				continue;
		}
		if (f1 && f2) {
			join(id1, id2, n, close);
		} else if (f1) { // towards a deposit crystal (straight onto it) or a wall (pulled in along it; or a roll)
			if (s2) capture(id1, n, n * close, Vector3r::Zero(), id2);
			else meetWall(id1, n, close, p->adhForce, id2);
		} else if (f2) {
			if (s1) capture(id2, -n, -n * close, Vector3r::Zero(), id1);
			else meetWall(id2, -n, close, p->adhForce, id1);
		}
	}
	if (!held.empty()) captureOnHeld();
	moveRollers();
	for (const auto& pr : toErase) {
		const shared_ptr<Interaction> I = scene->interactions->find(pr.first, pr.second);
		if (I) scene->interactions->erase(pr.first, pr.second, I->linIx);
	}
	toErase.clear();
	// agglomerates: one acceleration for all members, no spin (read every force first: an
	// addForce unsyncs the container)
	scene->forces.sync();
	largestGroup     = 1;
	largestGroupMass = 0;
	Real vsm         = 0;
	std::vector<Body::id_t> ids;
	std::vector<Vector3r>   dF, dT;
	for (const auto& G : members) {
		if (G.size() < 2) continue;
		Vector3r F = Vector3r::Zero();
		Real     M = 0;
		for (Body::id_t i : G) {
			F += scene->forces.getForce(i);
			M += Body::byId(i, scene)->state->mass;
		}
		for (Body::id_t i : G) {
			ids.push_back(i);
			dF.push_back(Body::byId(i, scene)->state->mass / M * F - scene->forces.getForce(i));
			dT.push_back(-scene->forces.getTorque(i));
			Body::byId(i, scene)->state->angVel = Vector3r::Zero();
		}
		if ((int)G.size() > largestGroup) largestGroup = int(G.size());
		vsm = math::max(vsm, Body::byId(G[0], scene)->state->vel.norm() * std::sqrt(M));
		largestGroupMass = math::max(largestGroupMass, M);
	}
	for (size_t k = 0; k < ids.size(); ++k) {
		scene->forces.addForce(ids[k], dF[k]);
		scene->forces.addTorque(ids[k], dT[k]);
	}
	// the swept test: no crystal may cross a capture surface within one step
	Real        vmax = 0;
	Body::id_t  fastest = -1;
	for (Body::id_t id : presentBodyIds(scene)) {
		const shared_ptr<Body>& b = (*scene->bodies)[id];
		if (!isSphere(b.get()) || !b->isDynamic()) continue;
		if (b->state->vel.norm() > vmax) {
			vmax    = b->state->vel.norm();
			fastest = id;
		}
		if (b->id < (Body::id_t)group.size() && group[b->id] < 0) {
			largestGroupMass = math::max(largestGroupMass, b->state->mass);
			vsm              = math::max(vsm, b->state->vel.norm() * std::sqrt(b->state->mass));
		}
	}
	maxSpeed          = vmax;
	speedSqrtMass     = vsm;
	speedSqrtMassSeen = math::max(speedSqrtMassSeen, vsm);
	maxSpeedSeen    = math::max(maxSpeedSeen, vmax);
	largestMassSeen = math::max(largestMassSeen, largestGroupMass);
	if (2 * vmax * scene->dt > sweptFraction * minRange) {
		// what drives it, for a diagnosis: its velocity, this step's force, and (relaxed drag) the fluid
		// velocity and drag coefficient of the last exchange it relaxes towards (the agglomerates'
		// addForce above unsynced the container: reading it unsynced throws instead of this message)
		scene->forces.sync();
		const State* s   = Body::byId(fastest, scene)->state.get();
		auto         vec = [](const Vector3r& v) { return "(" + fmt(v[0]) + " " + fmt(v[1]) + " " + fmt(v[2]) + ")"; };
		std::string  why = "; its velocity " + vec(s->vel) + " m/s, force " + vec(scene->forces.getForce(fastest)) + " N, mass " + fmt(s->mass) + " kg";
		const auto*  fc  = coupling ? dynamic_cast<const FoamCoupling*>(coupling.get()) : nullptr;
		if (fc && (size_t)fastest < fc->relaxUf.size())
			why += ", fluid velocity of the last exchange " + vec(fc->relaxUf[fastest]) + " m/s, drag coefficient " + fmt(fc->relaxBeta[fastest]) + " kg/s";
		throw std::runtime_error(
		        "CaptureEngine: a crystal in flight (body " + std::to_string(fastest) + " at " + vec(s->pos) + ", "
		        + std::to_string(groupOf(fastest).size()) + " in its agglomerate) moves at " + fmt(vmax) + " m/s: with O.dt = " + fmt(scene->dt)
		        + " s a pair could cross its capture surface (adhesive range " + fmt(minRange) + " m) within one step; O.dt must be below "
		        + fmt(sweptFraction * minRange / (2 * vmax)) + " s (CaptureEngine.sweptFraction = " + fmt(sweptFraction) + ")" + why);
	}
}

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
	return math::min(m->rollingFriction, om->rollingFriction) * (m->fAdh < om->fAdh ? m : om)->adhesion(b->state->mass)
	        / (momentFactor * M_PI * fluidViscosity * a * a);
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
	const Real     M  = b >= 0 ? ma * mb / (ma + mb) : ma;
	if (vn <= 0) return !(adhForce > 0 && range > 0) || vn * vn > 2 * adhForce / M * math::max(range - gap, Real(0));
	if (!(e > 0 && e < 1) || !(adhForce > 0) || !(range > 0)) return false; // no finite edge: sticks
	// pulled in over delta (v1^2 = vn^2 + k, k = 2 F_adh delta / M), rebound at e v1, slowed again
	// over delta on the way out: it escapes iff e^2 (vn^2 + k) > k, at sqrt(e^2 (vn^2 + k) - k)
	const Real k = 2 * adhForce * range / M;
	if (e * e * (vn * vn + k) <= k) return false;
	const Real dv = vn + std::sqrt(e * e * (vn * vn + k) - k); // the normal relative velocity reversed, momentum kept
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
	if (6 * M_PI * fluidViscosity * r * r * vt.norm() <= muR * rollR * adhForce) return false;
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
		sum += 6 * ai * h * h + 4 * ai * ai * ai;
		vol += ai * ai * ai;
	}
	ae = std::cbrt(vol);
	return sum / (10 * a * a * a);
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
		const Vector3r v = (Real(10) / 14) * a * (g - Gc) / g * G;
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

Vector3r CaptureEngine::depPos(Body::id_t j) const { return j < 0 ? held[heldIndex(j)].pos : Body::byId(j, scene)->state->pos; }

Real CaptureEngine::depRadius(Body::id_t j) const
{
	return j < 0 ? held[heldIndex(j)].radius : static_cast<const Sphere*>(Body::byId(j, scene)->shape.get())->radius;
}

Real CaptureEngine::depMass(Body::id_t j) const { return j < 0 ? held[heldIndex(j)].mass : Body::byId(j, scene)->state->mass; }

const Material* CaptureEngine::depMaterial(Body::id_t j) const
{
	return j < 0 ? held[heldIndex(j)].material.get() : Body::byId(j, scene)->material.get();
}

void CaptureEngine::addHeld(const Held& h)
{
	const auto* m = dynamic_cast<const AdhesiveFrictMat*>(h.material.get());
	if (!(heldGrid.h > 0)) {   // cells of about the reach of a capture (the in-flight lists query twice that)
		heldGrid.h = 2 * h.radius + (m ? m->adhRangePP : 0);
		if (!(heldGrid.h > 0)) heldGrid.h = 1;
	}
	heldRMax = math::max(heldRMax, h.radius);
	heldGrid.insert(int(held.size()), h.pos, h.pos);
	held.push_back(h);
	held.back().rangePP = m ? m->adhRangePP : std::numeric_limits<Real>::infinity();
	if (!h.image) addSeamImages(held.back());
}

void CaptureEngine::addSeamImages(Held h)
{
	const auto* S = dynamic_cast<const SectorSeams*>(seams.get());
	if (!S) return;
	// a crystal in flight inside the sector meets h across a seam only if h is within its capture
	// reach of that seam: r + h.radius + range, with r = h.radius (one crystal size)
	const Real     reach = 2 * h.radius + (std::isfinite(h.rangePP) ? h.rangePP : 0);
	const Vector3r k     = S->axis.normalized();
	const Vector3r e1    = (S->seam0 - S->seam0.dot(k) * k).normalized();
	const Vector3r d     = h.pos - S->axisPoint;
	const Real     rho   = (d - d.dot(k) * k).norm();
	const Real     th    = std::atan2(d.dot(k.cross(e1)), d.dot(e1));
	// distance to the half-plane of each seam (theta = 0 and theta = angle)
	const Real toSeam0 = th < M_PI / 2 ? rho * std::sin(math::max(th, Real(0))) : rho;
	const Real toSeam1 = S->angle - th < M_PI / 2 ? rho * std::sin(math::max(S->angle - th, Real(0))) : rho;
	for (const Real turn : { toSeam0 <= reach ? S->angle : Real(0), toSeam1 <= reach ? -S->angle : Real(0) }) {
		if (turn == 0) continue;
		Held img  = h;
		img.pos   = S->axisPoint + S->rotation(turn) * d;
		img.image = true;
		heldGrid.insert(int(held.size()), img.pos, img.pos);
		held.push_back(img);
		nImages += 1;
	}
}

void CaptureEngine::hold(const boost::python::list& ids)
{
	for (int k = 0; k < boost::python::len(ids); ++k) {
		const Body::id_t        i = boost::python::extract<Body::id_t>(ids[k]);
		const shared_ptr<Body>& b = i >= 0 && i < (Body::id_t)scene->bodies->size() ? (*scene->bodies)[i] : shared_ptr<Body>();
		if (!isSphere(b.get()) || b->isDynamic() || i >= (Body::id_t)anchor.size() || anchor[i] == notCaptured)
			throw std::invalid_argument("CaptureEngine.hold: body " + std::to_string(i) + " is not a captured deposit crystal");
		addHeld(Held { b->state->pos, static_cast<const Sphere*>(b->shape.get())->radius, b->state->mass, anchor[i], b->material });
	}
	heldVersion += 1;
}

void CaptureEngine::setHeld(const boost::python::list& pos, const boost::python::list& radius, const boost::python::list& mass,
                            const boost::python::list& anchors, const shared_ptr<Material>& material)
{
	const int n = boost::python::len(pos);
	if (boost::python::len(radius) != n || boost::python::len(mass) != n || boost::python::len(anchors) != n)
		throw std::invalid_argument("CaptureEngine.setHeld: pos, radius, mass and anchor must have the same length");
	held.clear();
	heldGrid.clear();
	heldRMax = 0;
	nImages  = 0;
	for (int k = 0; k < n; ++k)
		addHeld(Held { boost::python::extract<Vector3r>(pos[k]), boost::python::extract<Real>(radius[k]), boost::python::extract<Real>(mass[k]),
		               boost::python::extract<Body::id_t>(anchors[k]), material });
	heldVersion += 1;
}

void CaptureEngine::captureOnHeld()
{
	// a crystal in flight within range of a held sphere is captured on it, as on a deposit body
	// (the nearest one, straight onto it); each tests the held spheres within twice the reach of
	// where its list was made, remade once it has moved by the reach or the held set changed
	const size_t nb = scene->bodies->size();
	if (heldLists.size() < nb) heldLists.resize(nb);
	for (Body::id_t id : presentBodyIds(scene)) {
		const shared_ptr<Body>& b = (*scene->bodies)[id];
		if (!isSphere(b.get()) || !b->isDynamic()) continue;   // (one captured earlier in this loop is no longer dynamic)
		const Vector3r x = b->state->pos;
		if (inEntrance(x)) continue;
		const auto* mat = adhMat(b.get());
		if (!mat) continue;
		const Real r     = static_cast<const Sphere*>(b->shape.get())->radius;
		const Real reach = r + mat->adhRangePP + heldRMax;
		HeldList&  L     = heldLists[id];
		if (L.version != heldVersion || L.reach != reach || (x - L.at).norm() > reach) {
			L.k.clear();
			for (int k : heldGrid.near(x, 2 * reach))
				if ((held[k].pos - x).norm() <= 2 * reach) L.k.push_back(k);
			L.at      = x;
			L.reach   = reach;
			L.version = heldVersion;
		}
		int  best = -1;
		Real gapBest = 0;
		for (int k : L.k) {
			const Held& h     = held[k];
			const Real  range = math::min(mat->adhRangePP, h.rangePP);
			const Real  gap   = (h.pos - x).norm() - r - h.radius;
			if (gap <= range && (best < 0 || gap < gapBest)) {
				best    = k;
				gapBest = gap;
			}
		}
		if (best < 0) continue;
		const Vector3r n = (held[best].pos - x).normalized();
		if (bounce) {
			const auto* hm = dynamic_cast<const AdhesiveFrictMat*>(held[best].material.get());
			if (hm) {
				const Real F = (mat->fAdh < hm->fAdh ? mat : hm)->adhesion(math::min(b->state->mass, held[best].mass));
				if (escapes(Body::id_t(id), -1, n, F, math::min(mat->adhRangePP, hm->adhRangePP), math::min(mat->restitution, hm->restitution),
				            math::max(gapBest, Real(0))))
					continue;
				if (rollsOff(Body::id_t(id), n, F, r * held[best].radius / (r + held[best].radius), math::min(mat->rollingFriction, hm->rollingFriction)))
					continue;
			}
		}
		capture(Body::id_t(id), n, n * math::max(gapBest, Real(0)), Vector3r::Zero(), heldCode(best));
	}
}

boost::python::list CaptureEngine::groupsPy() const
{
	boost::python::list out;
	for (const auto& G : members) {
		if (G.size() < 2) continue;
		boost::python::list g;
		for (Body::id_t i : G)
			g.append(i);
		out.append(g);
	}
	return out;
}

void CaptureEngine::setGroups(const boost::python::list& groups)
{
	members.clear();
	who.clear();
	std::fill(group.begin(), group.end(), -1);
	for (int k = 0; k < boost::python::len(groups); ++k) {
		const boost::python::list gl = boost::python::extract<boost::python::list>(groups[k]);
		std::vector<Body::id_t>   G;
		Real                      M = 0;
		Vector3r                  P = Vector3r::Zero();
		for (int j = 0; j < boost::python::len(gl); ++j) {
			const Body::id_t i = boost::python::extract<Body::id_t>(gl[j]);
			const shared_ptr<Body>& b = Body::byId(i, scene);
			if (!b || !isSphere(b.get())) throw std::invalid_argument("CaptureEngine.setGroups: no sphere with id " + std::to_string(i));
			if ((Body::id_t)group.size() <= i) group.resize(i + 1, -1);
			if (group[i] >= 0) throw std::invalid_argument("CaptureEngine.setGroups: body " + std::to_string(i) + " is in two agglomerates");
			group[i] = int(members.size());
			G.push_back(i);
			M += b->state->mass;
			P += b->state->mass * b->state->vel;
		}
		for (Body::id_t i : G)
			Body::byId(i, scene)->state->vel = P / M;
		members.push_back(G);
		who.emplace_back();
		for (Body::id_t i : G)
			who.back().push_back(Body::byId(i, scene));
	}
}

void CaptureEngine::setCapturedSizes(const boost::python::dict& sizes)
{
	capturedSize.clear();
	const boost::python::list keys = sizes.keys();
	for (int k = 0; k < boost::python::len(keys); ++k) {
		const int n              = boost::python::extract<int>(keys[k]);
		capturedSize[n] = boost::python::extract<long>(sizes[keys[k]]);
	}
}

boost::python::dict CaptureEngine::capturedSizesPy() const
{
	boost::python::dict d;
	for (const auto& kv : capturedSize)
		d[kv.first] = kv.second;
	return d;
}

} // namespace yade
