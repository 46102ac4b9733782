// CaptureEngine (Capture.hpp): the morphological factor's copies (addClones, freeAt) and their random
// generator's state.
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

} // namespace yade
