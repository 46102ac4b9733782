// CaptureEngine (Capture.hpp): the agglomerates in flight: members, joins, and their Python state.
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
	approachSqrtMassSeen = math::max(approachSqrtMassSeen, std::abs((pa / ma - pb / mb).dot(nab)) * std::sqrt(capture_physics::reducedMass(ma, mb)));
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

} // namespace yade
