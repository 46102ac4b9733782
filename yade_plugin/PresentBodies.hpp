// The ids of the bodies present in a scene. YADE never reuses an erased body's id, so the container
// keeps a slot for every body ever inserted (every crystal injected, in a long study), and a loop
// over the slots at every step costs O(all bodies ever); YADE keeps the list of non-null ids itself.
#pragma once

#include <core/Scene.hpp>
#include <vector>

namespace yade {

inline std::vector<Body::id_t> presentBodyIds(Scene* scene)
{
	BodyContainer& B = *scene->bodies;
	if (B.enableRedirection) {
		B.updateRealBodies();
		return B.realBodies;   // a copy: the caller may insert or erase while it loops
	}
	std::vector<Body::id_t> ids;
	for (const auto& b : B)
		if (b) ids.push_back(b->id);
	return ids;
}

} // namespace yade
