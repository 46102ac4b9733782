// CaptureEngine (Capture.hpp): held spheres (deposit crystals out of the body list) and their seam
// images: the deposit partner accessors, hold/setHeld, and the captures on held spheres.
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
				if (rollsOff(Body::id_t(id), n, F, capture_physics::effectiveRadius(r, held[best].radius), math::min(mat->rollingFriction, hm->rollingFriction)))
					continue;
			}
		}
		capture(Body::id_t(id), n, n * math::max(gapBest, Real(0)), Vector3r::Zero(), heldCode(best));
	}
}

} // namespace yade
