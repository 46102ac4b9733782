#include "Injection.hpp"
#include <sstream>
#include <core/Omega.hpp>
#include <core/Scene.hpp>
#include <core/Aabb.hpp>
#include <lib/pyutil/gil.hpp>
#include <pkg/common/Sphere.hpp>
#include <pkg/openfoam/FoamCoupling.hpp>

namespace yade {

YADE_PLUGIN((MassLedger)(CrystalInjector)(OutletRemover));
CREATE_LOGGER(CrystalInjector);

void MassLedger::recordLost(const std::string& reason, Real mass)
{
	auto   it = std::find(lostReasons.begin(), lostReasons.end(), reason);
	size_t k  = size_t(it - lostReasons.begin());
	if (it == lostReasons.end()) {
		lostReasons.push_back(reason);
		lostCounts.push_back(0);
		lostMasses.push_back(0);
	}
	lostCounts[k] += 1;
	lostMasses[k] += mass;
}

long MassLedger::presentCount(const Scene* scene) const
{
	long n = 0;
	for (size_t i = 0; i < tracked.size() && i < scene->bodies->size(); ++i)
		if (tracked[i] && (*scene->bodies)[i]) ++n;
	return n;
}

Real MassLedger::presentMass(const Scene* scene) const
{
	Real m = 0;
	for (size_t i = 0; i < tracked.size() && i < scene->bodies->size(); ++i)
		if (tracked[i] && (*scene->bodies)[i]) m += (*scene->bodies)[i]->state->mass;
	return m;
}

void MassLedger::restore(const boost::python::dict& st, const std::vector<int>& trackedIds)
{
	namespace py = boost::python;
	injectedCount = py::extract<long>(st["injectedCount"]);
	injectedMass  = py::extract<Real>(st["injectedMass"]);
	removedCount  = py::extract<long>(st["removedCount"]);
	removedMass   = py::extract<Real>(st["removedMass"]);
	addedCount    = st.has_key("addedCount") ? py::extract<long>(st["addedCount"])() : 0;
	addedMass     = st.has_key("addedMass") ? py::extract<Real>(st["addedMass"])() : 0;
	lostReasons.clear();
	lostCounts.clear();
	lostMasses.clear();
	const py::list reasons(st["lostReasons"]), counts(st["lostCounts"]), masses(st["lostMasses"]);
	for (long k = 0; k < py::len(reasons); ++k) {
		lostReasons.push_back(py::extract<std::string>(reasons[k]));
		lostCounts.push_back(py::extract<int>(counts[k]));
		lostMasses.push_back(py::extract<Real>(masses[k]));
	}
	tracked.assign(tracked.size(), 0);
	for (int id : trackedIds) {
		if (id < 0) throw std::invalid_argument("MassLedger.restore: negative body id");
		if ((int)tracked.size() <= id) tracked.resize(id + 1, 0);
		tracked[id] = 1;
	}
}

void MassLedger::recordAdded(Body::id_t id, Real mass)
{
	if ((Body::id_t)tracked.size() <= id) tracked.resize(id + 1, 0);
	tracked[id] = 1;
	addedCount += 1;
	addedMass += mass;
}

long MassLedger::presentCountPy() const { return presentCount(Omega::instance().getScene().get()); }
Real MassLedger::presentMassPy() const { return presentMass(Omega::instance().getScene().get()); }

namespace {
	void requireThat(bool ok, const std::string& what)
	{
		if (!ok) throw std::invalid_argument(what);
	}
	FoamCoupling* couplingOf(const shared_ptr<Engine>& e) { return e ? dynamic_cast<FoamCoupling*>(e.get()) : nullptr; }
}

Real CrystalInjector::drawDiameter()
{
	if (sizeSigma <= 0) return diameter;
	std::lognormal_distribution<Real> dist(std::log(diameter), sizeSigma);
	return dist(rng);
}

Real CrystalInjector::fluxWeightedRadius(Real u) const
{
	// s = r^2/R^2 has density (1 - s) on [s_i, s_o]: invert its CDF
	const Real R2 = fluxRadius * fluxRadius;
	const Real a  = 1 - innerRadius * innerRadius / R2, b = 1 - outerRadius * outerRadius / R2;
	const Real s  = 1 - std::sqrt(a * a - u * (a * a - b * b));
	return fluxRadius * std::sqrt(s);
}

Real CrystalInjector::annularShape(Real rr) const
{
	const Real k = fluxInnerRadius / fluxRadius, x = rr / fluxRadius;
	return std::max(Real(0), 1 - x * x + (1 - k * k) * std::log(x) / std::log(1 / k));
}

Real CrystalInjector::annularMean() const
{
	const Real k = fluxInnerRadius / fluxRadius, L = std::log(1 / k);
	return 0.5 * ((1 - k * k * k * k) / (1 - k * k) - (1 - k * k) / L);
}

std::string CrystalInjector::rngState() const
{
	std::ostringstream o;
	if (seeded) o << rng;
	else o << std::mt19937_64((unsigned long)seed);
	return o.str();
}

void CrystalInjector::restoreState(const std::string& rngText, const std::vector<Body::id_t>& recentIds)
{
	std::istringstream in(rngText);
	in >> rng;
	if (in.fail()) throw std::invalid_argument("CrystalInjector.restoreState: rng is not a state written by rngState()");
	seeded = true;
	recent = recentIds;
}

void CrystalInjector::action()
{
	requireThat(massRate >= 0, "CrystalInjector.massRate must be >= 0");
	requireThat(diameter > 0, "CrystalInjector.diameter must be > 0");
	requireThat(sizeSigma >= 0, "CrystalInjector.sizeSigma must be >= 0");
	requireThat(outerRadius > innerRadius && innerRadius >= 0, "CrystalInjector: need outerRadius > innerRadius >= 0");
	requireThat(normal.norm() > 0, "CrystalInjector.normal must be non-zero");
	requireThat(fluxRadius == 0 || fluxRadius >= outerRadius, "CrystalInjector.fluxRadius must be 0 or >= outerRadius");
	requireThat(fluxInnerRadius == 0 || (fluxRadius > 0 && fluxInnerRadius <= innerRadius),
	            "CrystalInjector.fluxInnerRadius must be 0, or with fluxRadius > 0 at most innerRadius");
	const bool annular = fluxRadius > 0 && fluxInnerRadius > 0;
	Real       shapeMax = 0; // the annular profile's largest value over the placement radii (rejection sampling)
	if (annular)
		for (int k = 0; k <= 200; ++k)
			shapeMax = std::max(shapeMax, annularShape(innerRadius + (outerRadius - innerRadius) * k / 200.0));
	requireThat(bool(material), "CrystalInjector.material is not set");
	requireThat(bool(ledger), "CrystalInjector.ledger is not set");
	requireThat(material->density > 0, "CrystalInjector.material.density must be > 0");
	if (!seeded) {
		rng.seed((unsigned long)seed);
		seeded = true;
	}
	massDebt += massRate * scene->dt;
	const Vector3r n  = normal.normalized();
	requireThat(arcAngle > 0 && arcAngle <= 2 * M_PI, "CrystalInjector.arcAngle must be in (0, 2 pi]");
	Vector3r e1 = arcStart - arcStart.dot(n) * n;
	requireThat(arcStart.norm() == 0 || e1.norm() > 0, "CrystalInjector.arcStart must not be parallel to the normal");
	e1             = e1.norm() > 0 ? Vector3r(e1.normalized()) : Vector3r(n.unitOrthogonal());
	const Vector3r e2 = n.cross(e1);
	std::uniform_real_distribution<Real> U(0, 1);
	auto& bodies = *scene->bodies;
	// forget old insertions that have left the injection slab
	const Real slab = (depth > 0 ? depth : diameter) + 3 * diameter;
	recent.erase(std::remove_if(recent.begin(), recent.end(), [&](Body::id_t id) {
		             return id >= (Body::id_t)bodies.size() || !bodies[id] || (bodies[id]->state->pos - centre).dot(n) > slab;
	             }),
	             recent.end());
	FoamCoupling* fc = couplingOf(coupling);
	while (true) {
		const Real d = drawDiameter(), r = d / 2;
		const Real m = material->density * M_PI / 6 * d * d * d;
		if (massDebt < m) break; // the next sphere is not due yet (its mass stays owed)
		bool     placed = false;
		Vector3r x;
		for (int k = 0; k < maxAttempts && !placed; ++k) {
			Real rr = fluxRadius > 0 && !annular
			        ? fluxWeightedRadius(U(rng))
			        : std::sqrt(U(rng) * (outerRadius * outerRadius - innerRadius * innerRadius) + innerRadius * innerRadius);
			// the annulus' flux: area-uniform radii kept in proportion to the local velocity
			while (annular && U(rng) * shapeMax * 1.001 > annularShape(rr))
				rr = std::sqrt(U(rng) * (outerRadius * outerRadius - innerRadius * innerRadius) + innerRadius * innerRadius);
			const Real th = arcAngle * U(rng);
			const Real ax = r + U(rng) * (depth > 0 ? depth : d);
			x             = centre + n * ax + rr * (std::cos(th) * e1 + std::sin(th) * e2);
			placed        = true;
			for (Body::id_t j : recent) {
				const auto* s = static_cast<const Sphere*>(bodies[j]->shape.get());
				if ((bodies[j]->state->pos - x).norm() < r + s->radius) {
					placed = false;
					break;
				}
			}
		}
		if (!placed) {
			deferred += 1;
			break;
		}
		shared_ptr<Body> b(new Body);
		b->shape            = shared_ptr<Sphere>(new Sphere(r));
		b->material         = material;
		b->state->pos       = x;
		b->state->vel       = velocity;
		if (fluxRadius > 0) {
			const Real rr = (x - centre - n * n.dot(x - centre)).norm();
			const Real f  = annular ? annularShape(rr) / annularMean() : 2 * (1 - rr * rr / (fluxRadius * fluxRadius));
			b->state->vel = f * velocity;
		}
		b->state->mass      = m;
		b->state->inertia   = Vector3r::Constant(0.4 * m * r * r);
		b->bound            = shared_ptr<Aabb>(new Aabb);
		b->groupMask        = mask;
		const Body::id_t id = bodies.insert(b);
		recent.push_back(id);
		if ((Body::id_t)ledger->tracked.size() <= id) ledger->tracked.resize(id + 1, 0);
		ledger->tracked[id] = 1;
		ledger->injectedCount += 1;
		ledger->injectedMass += m;
		massDebt -= m;
		if (fc) fc->insertBodyId(id);
	}
}

void OutletRemover::action()
{
	if (!ledger) throw std::invalid_argument("OutletRemover.ledger is not set");
	const Vector3r n      = normal.normalized();
	auto&          bodies = *scene->bodies;
	FoamCoupling*  fc     = couplingOf(coupling);
	const size_t   N      = std::min(bodies.size(), ledger->tracked.size());
	if (rescanInterval < 1) throw std::invalid_argument("OutletRemover.rescanInterval must be >= 1");
	if (lastScan < 0 || scene->iter - lastScan >= rescanInterval || scene->iter < lastScan) {
		movable.clear();
		for (size_t i = 0; i < N; ++i)
			if (ledger->tracked[i] && bodies[i] && (bodies[i]->isDynamic() || bodies[i]->state->vel != Vector3r::Zero()))
				movable.push_back(Body::id_t(i));
		lastScan = scene->iter;
	}
	for (const Body::id_t id : movable) {
		const size_t i = size_t(id);
		if (i >= N || !ledger->tracked[i] || !bodies[i]) continue;   // removed, or archived, since the rebuild
		const Vector3r& x = bodies[i]->state->pos;
		const Real      m = bodies[i]->state->mass;
		std::string     why;
		if (!x.allFinite()) why = "nan";
		else if ((x - point).dot(n) > 0 && ((x - point) - (x - point).dot(n) * n).norm() <= outletRadius)
			why = "outlet";
		else if ((x.array() < domainMin.array()).any() || (x.array() > domainMax.array()).any())
			why = "escaped";
		if (why.empty()) continue;
		if (why == "outlet") {
			ledger->removedCount += 1;
			ledger->removedMass += m;
		} else
			ledger->recordLost(why, m);
		ledger->tracked[i] = 0;
		if (fc) fc->eraseId(Body::id_t(i));
		// a body made in Python (a resumed run's crystals: utils.sphere) is freed through Python,
		// which needs the GIL; this runs in the DEM thread without it (SIGABRT, "the GIL is released")
		gilLock lock;
		bodies.erase(Body::id_t(i), false);
	}
}

} // namespace yade
