// The capture engine (Capture.hpp): its registration, the capture model's interaction law, the step
// (CaptureEngine::action, which runs the other files' parts) and the capture records for Python.
// The parts: CaptureAgglomerates.cpp (agglomerates in flight), CaptureIndex.cpp (the deposit and
// wall grids), CaptureLanding.cpp (landing, capture and settling), CaptureHeld.cpp (held spheres
// and seam images), CaptureCopies.cpp (morphological copies), CaptureRolling.cpp (rolling on walls,
// bouncing); the pure formulas are in CapturePhysics.hpp.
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

YADE_PLUGIN((Law2_ScGeom_AdhesivePhys_Capture)(CaptureEngine));
CREATE_LOGGER(CaptureEngine);

using namespace capture_detail;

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
			const Real e = capture_physics::bilinearRestitution(p->kn, p->kUnload);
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

boost::python::list CaptureEngine::counterNames()
{
	boost::python::list out;
	for (const std::string& name : checkpointCounters)
		out.append(name);
	return out;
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
