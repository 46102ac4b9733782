// Helpers shared by the capture engine's source files (Capture*.cpp) only: not part of its interface.
// (They were in an anonymous namespace of the one Capture.cpp; each file brings them in with
// `using namespace capture_detail;`.)
#pragma once

#include "Capture.hpp"
#include <core/Scene.hpp>
#include <pkg/common/Sphere.hpp>
#include <sstream>
#include <string>

namespace yade {
namespace capture_detail {
	inline bool isSphere(const Body* b) { return b && b->shape && b->shape->getClassIndex() == Sphere::getClassIndexStatic(); }

	inline std::string fmt(Real x)
	{
		std::ostringstream o;
		o.precision(4);
		o << x;
		return o.str();
	}

	inline const AdhesiveFrictMat* adhMat(const Body* b) { return dynamic_cast<const AdhesiveFrictMat*>(b->material.get()); }
} // namespace capture_detail
} // namespace yade
