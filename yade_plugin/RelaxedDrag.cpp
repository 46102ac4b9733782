#include "RelaxedDrag.hpp"
#include <core/Scene.hpp>
#include <pkg/openfoam/FoamCoupling.hpp>
#include <stdexcept>

namespace yade {

YADE_PLUGIN((RelaxedDrag));

void RelaxedDrag::action()
{
	auto* fc = coupling ? dynamic_cast<FoamCoupling*>(coupling.get()) : nullptr;
	if (!fc) throw std::runtime_error("RelaxedDrag.coupling must be the FoamCoupling engine");
	if (!fc->relaxDrag) throw std::runtime_error("RelaxedDrag: FoamCoupling.relaxDrag is off (the fluid's force then holds the drag)");
	const Real dt = scene->dt;
	scene->forces.sync();
	// read every force first: an addForce unsyncs the container
	std::vector<std::pair<Body::id_t, Vector3r>> add;
	if (seen.size() < fc->relaxBeta.size()) seen.resize(fc->relaxBeta.size(), -1);
	for (const Body::id_t id : fc->permForceIds) { // the bodies of the last exchange (twice if two ranks saw one)
		if ((size_t)id >= fc->relaxBeta.size() || seen[id] == scene->iter) continue;
		seen[id]        = scene->iter;
		const Real beta = fc->relaxBeta[id];
		if (!(beta > 0)) continue;
		const shared_ptr<Body>& b = Body::byId(Body::id_t(id), scene);
		if (!b) continue;
		const Vector3r& uf = fc->relaxUf[id];
		Vector3r        F;
		if (b->isDynamic() && b->state->mass > 0) {
			const Real     m  = b->state->mass;
			const Vector3r Fo = scene->forces.getForce(Body::id_t(id));
			const Vector3r v  = (b->state->vel + dt * (Fo / m + gravity) + dt * beta / m * uf) / (1 + dt * beta / m);
			F                 = beta * (uf - v);
		} else
			F = beta * (uf - b->state->vel);
		add.emplace_back(Body::id_t(id), F);
		fc->relaxDragSum[id] += F;
		fc->relaxSteps[id] += 1;
	}
	// a crystal coupled since the last exchange has no drag yet: carried at its velocity (the
	// injector's, the local flow's) until its first exchange, instead of falling free for up to
	// an exchange interval (10 mm/s per ms under gravity: bench/valve_exchange.json)
	if (carryNew)
		for (const int id : fc->bodyList) {
			if (id < 0 || ((size_t)id < seen.size() && seen[id] == scene->iter)) continue;
			if ((size_t)id < fc->relaxBeta.size() && fc->relaxBeta[id] > 0) continue;
			const shared_ptr<Body>& b = Body::byId(Body::id_t(id), scene);
			if (!b || !b->isDynamic() || !(b->state->mass > 0)) continue;
			add.emplace_back(Body::id_t(id), -scene->forces.getForce(Body::id_t(id)) - b->state->mass * gravity);
			nCarried += 1;
		}
	for (const auto& a : add)
		scene->forces.addForce(a.first, a.second);
	nApplied += long(add.size());
}

} // namespace yade
