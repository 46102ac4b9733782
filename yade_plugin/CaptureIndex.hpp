// The spatial index of the capture model (CaptureEngine, Capture.hpp): a uniform grid of cubic
// cells (defined in CaptureIndex.cpp).
#pragma once

#include <lib/base/Math.hpp>
#include <unordered_map>
#include <vector>

namespace yade {

// Indices in a uniform grid of cubic cells: the deposit crystals and wall elements near a capture
// event without a loop over all of them (that loop made each capture cost O(bodies)).
class CellGrid {
public:
	Real h = 0; // cell size [m]
	void clear() { cells.clear(); }
	bool empty() const { return cells.empty(); }
	void insert(int idx, const Vector3r& lo, const Vector3r& hi); // into every cell the box [lo, hi] overlaps
	std::vector<int> near(const Vector3r& x, Real reach) const;    // those in the cells of the box x +- reach, sorted, unique

private:
	std::unordered_map<long long, std::vector<int>> cells;
	void cellRange(const Vector3r& lo, const Vector3r& hi, Vector3i& a, Vector3i& b) const;
};

} // namespace yade
