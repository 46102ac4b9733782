// Detection of particle-wall pairs within an adhesive range, without inflating the spheres:
// the facet's bounding box grows by `range` (walls are few and fixed), and the facet-sphere
// geometry exists while the surface gap is at most `range`. Particle-particle pairs use YADE's
// Ig2_Sphere_Sphere_ScGeom with interactionDetectionFactor (their range is about one diameter).
#pragma once

#include <core/Dispatching.hpp>
#include <core/GlobalEngine.hpp>
#include <pkg/common/Facet.hpp>
#include <pkg/common/Sphere.hpp>
#include <pkg/dem/ScGeom.hpp>

namespace yade {

class Bo1_Facet_RangeAabb : public BoundFunctor {
public:
	void go(const shared_ptr<Shape>& cm, shared_ptr<Bound>& bv, const Se3r& se3, const Body*) override;
	FUNCTOR1D(Facet);
	// clang-format off
	YADE_CLASS_BASE_DOC_ATTRS(Bo1_Facet_RangeAabb, BoundFunctor,
		"Axis-aligned box of a :yref:`Facet` grown by `range` on every side, so that the collider pairs it with "
		"spheres whose surface is within `range` of it (particle-wall adhesion) while sphere boxes stay tight.",
		((Real, range, 0, , "Growth of the box [m]; set it to the largest particle-wall adhesive range."))
	);
	// clang-format on
};
REGISTER_SERIALIZABLE(Bo1_Facet_RangeAabb);

class Ig2_Facet_Sphere_RangeScGeom : public IGeomFunctor {
public:
	bool go(const shared_ptr<Shape>& cm1, const shared_ptr<Shape>& cm2, const State& state1, const State& state2, const Vector3r& shift2,
	        const bool& force, const shared_ptr<Interaction>& c) override;
	bool goReverse(const shared_ptr<Shape>& cm1, const shared_ptr<Shape>& cm2, const State& state1, const State& state2, const Vector3r& shift2,
	               const bool& force, const shared_ptr<Interaction>& c) override;
	FUNCTOR2D(Facet, Sphere);
	DEFINE_FUNCTOR_ORDER_2D(Facet, Sphere);
	// clang-format off
	YADE_CLASS_BASE_DOC_ATTRS(Ig2_Facet_Sphere_RangeScGeom, IGeomFunctor,
		":yref:`ScGeom` of a facet and a sphere from the exact closest point of the triangle to the sphere centre "
		"(face, edge or vertex). Unlike :yref:`Ig2_Facet_Sphere_ScGeom`, a new interaction is created whenever the "
		"surface gap is at most `range` (penetrationDepth >= -range), so a contact law can act before contact.",
		((Real, range, 0, , "Largest surface gap at which a new interaction is created [m]."))
	);
	// clang-format on
};
REGISTER_SERIALIZABLE(Ig2_Facet_Sphere_RangeScGeom);

} // namespace yade
