// CaptureEngine (Capture.hpp): the spatial indices: CellGrid (CaptureIndex.hpp), the grid of the
// deposit crystals (addDeposit, depositsNear) and that of the wall elements (facets, wallPlanes).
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

} // namespace yade
