#include "RangeGeometry.hpp"
#include <core/Scene.hpp>
#include <core/Aabb.hpp>

namespace yade {

YADE_PLUGIN((Bo1_Facet_RangeAabb)(Ig2_Facet_Sphere_RangeScGeom));

void Bo1_Facet_RangeAabb::go(const shared_ptr<Shape>& cm, shared_ptr<Bound>& bv, const Se3r& se3, const Body*)
{
	if (!bv) bv = shared_ptr<Bound>(new Aabb);
	Aabb*          aabb = static_cast<Aabb*>(bv.get());
	const Facet*   f    = static_cast<const Facet*>(cm.get());
	const Matrix3r R    = se3.orientation.toRotationMatrix();
	Vector3r       lo   = Vector3r::Constant(std::numeric_limits<Real>::max()), hi = -lo;
	for (const Vector3r& v : f->vertices) {
		const Vector3r x = se3.position + R * v;
		lo               = lo.cwiseMin(x);
		hi               = hi.cwiseMax(x);
	}
	aabb->min = lo - Vector3r::Constant(range);
	aabb->max = hi + Vector3r::Constant(range);
}

namespace {
	// Closest point of triangle (a,b,c) to p, by the Voronoi region of p (vertex, edge or face).
	Vector3r closestOnTriangle(const Vector3r& p, const Vector3r& a, const Vector3r& b, const Vector3r& c)
	{
		const Vector3r ab = b - a, ac = c - a, ap = p - a;
		const Real     d1 = ab.dot(ap), d2 = ac.dot(ap);
		if (d1 <= 0 && d2 <= 0) return a;
		const Vector3r bp = p - b;
		const Real     d3 = ab.dot(bp), d4 = ac.dot(bp);
		if (d3 >= 0 && d4 <= d3) return b;
		const Real vc = d1 * d4 - d3 * d2;
		if (vc <= 0 && d1 >= 0 && d3 <= 0) return a + ab * (d1 / (d1 - d3));
		const Vector3r cp = p - c;
		const Real     d5 = ab.dot(cp), d6 = ac.dot(cp);
		if (d6 >= 0 && d5 <= d6) return c;
		const Real vb = d5 * d2 - d1 * d6;
		if (vb <= 0 && d2 >= 0 && d6 <= 0) return a + ac * (d2 / (d2 - d6));
		const Real va = d3 * d6 - d5 * d4;
		if (va <= 0 && (d4 - d3) >= 0 && (d5 - d6) >= 0) return b + (c - b) * ((d4 - d3) / ((d4 - d3) + (d5 - d6)));
		const Real den = 1 / (va + vb + vc);
		return a + ab * (vb * den) + ac * (vc * den);
	}
}

bool Ig2_Facet_Sphere_RangeScGeom::go(
        const shared_ptr<Shape>&       cm1,
        const shared_ptr<Shape>&       cm2,
        const State&                   state1,
        const State&                   state2,
        const Vector3r&                shift2,
        const bool&                    force,
        const shared_ptr<Interaction>& c)
{
	const Facet*   f = static_cast<const Facet*>(cm1.get());
	const Real     r = static_cast<const Sphere*>(cm2.get())->radius;
	const Vector3r x = state2.pos + shift2;
	const Matrix3r R = state1.ori.toRotationMatrix();
	const Vector3r a = state1.pos + R * f->vertices[0], b = state1.pos + R * f->vertices[1], cc = state1.pos + R * f->vertices[2];
	const Vector3r q    = closestOnTriangle(x, a, b, cc);
	Vector3r       n    = x - q;
	const Real     dist = n.norm();
	const Real     pen  = r - dist;
	if (pen < -range && !c->isReal() && !force) return false;
	if (dist > 0) n /= dist;
	else { // centre on the facet plane: use the facet normal
		n = (R * f->normal).normalized();
	}
	const bool         isNew = !c->geom;
	shared_ptr<ScGeom> g     = isNew ? shared_ptr<ScGeom>(new ScGeom()) : YADE_PTR_CAST<ScGeom>(c->geom);
	g->contactPoint          = x - (r - 0.5 * pen) * n;
	g->penetrationDepth      = pen;
	g->radius1               = 2 * r; // as YADE's facet geometry: the facet acts as a larger sphere
	g->radius2               = r;
	if (isNew) c->geom = g;
	g->precompute(state1, state2, scene, c, n, isNew, shift2, false);
	return true;
}

bool Ig2_Facet_Sphere_RangeScGeom::goReverse(
        const shared_ptr<Shape>&       cm1,
        const shared_ptr<Shape>&       cm2,
        const State&                   state1,
        const State&                   state2,
        const Vector3r&                shift2,
        const bool&                    force,
        const shared_ptr<Interaction>& c)
{
	c->swapOrder();
	return go(cm2, cm1, state2, state1, -shift2, force, c);
}

} // namespace yade
