// The pure formulas of the capture model (CaptureEngine, Capture.hpp): free functions of numbers and
// vectors only (no Body, no Scene). Each is the very expression the engine evaluated inline before
// (the same operations in the same order), so the engine's results are unchanged; CaptureEngine
// exposes each to Python as a static method of the same name.
#pragma once

#include <lib/base/Math.hpp>
#include <cmath>

namespace yade {
namespace capture_physics {

	// landing (CaptureEngine::pullIn)

	// t = (sqrt(v_n^2 + 2 a gap) - v_n) / a, a = F_adh / M: the full law's pull-in time from the range's edge under the constant adhesive force (no adhesion: gap / v_n, 0 if not approaching)
	inline Real pullInTime(Real vn, Real gap, Real adhForce, Real M)
	{
		Real t = 0;
		if (adhForce > 0 && gap > 0) {
			const Real a = adhForce / M;
			t            = (std::sqrt(math::max(vn * vn + 2 * a * gap, Real(0))) - vn) / a;
		} else if (vn > 0)
			t = gap / vn;
		return t;
	}

	// pairs (CaptureEngine::escapes, join, settleCrystal, captureOnHeld, action)

	// m* = m_a m_b / (m_a + m_b): the reduced mass of two bodies
	inline Real reducedMass(Real ma, Real mb) { return ma * mb / (ma + mb); }

	// R* = r_i r_j / (r_i + r_j): the effective radius of two spheres in contact (the rolling limit's lever; ConstantAdhesion's AdhesivePhys::rollRadius)
	inline Real effectiveRadius(Real ri, Real rj) { return ri * rj / (ri + rj); }

	// e = sqrt(k_n / k_unload): the restitution of a bilinear (loading k_n, unloading k_unload) normal spring (Walton & Braun 1986); 1 without an unloading stiffness
	inline Real bilinearRestitution(Real kn, Real kUnload) { return kUnload > 0 ? std::sqrt(kn / kUnload) : Real(1); }

	// bouncing (CaptureEngine::escapes)

	// escapes moving apart (v_n <= 0) iff v_n^2 > 2 F_adh / M max(delta - gap, 0): adhesion cannot stop it over the rest of the range; always without adhesion or range
	inline bool escapesReceding(Real vn, Real adhForce, Real M, Real range, Real gap)
	{
		return !(adhForce > 0 && range > 0) || vn * vn > 2 * adhForce / M * math::max(range - gap, Real(0));
	}

	// k = 2 F_adh delta / M: the squared speed adhesion adds over the range delta (v_1^2 = v_n^2 + k) and takes back on the way out
	inline Real adhesiveSpeedSquared(Real adhForce, Real range, Real M) { return 2 * adhForce * range / M; }

	// sticks iff e^2 (v_n^2 + k) <= k, i.e. v_n <= v* = sqrt(k) sqrt(1 - e^2) / e, the sticking edge (pulled in over delta, rebound at e, slowed over delta; bench/capture_vs_full.json part sticking)
	inline bool sticksOnImpact(Real vn, Real e, Real k) { return e * e * (vn * vn + k) <= k; }

	// v_out = sqrt(e^2 (v_n^2 + k) - k): the full law's exit speed of a bounce (defined where sticksOnImpact is false)
	inline Real bounceExitSpeed(Real vn, Real e, Real k) { return std::sqrt(e * e * (vn * vn + k) - k); }

	// rolling (CaptureEngine::rollsOff, settleCrystal, criticalShear, momentRatio, moveRollers)

	// M_r = mu_r R* F: the rolling limit, the largest moment a contact of lever R* under the load F resists (Ai et al. 2011, type C, as in ConstantAdhesion)
	inline Real rollingLimit(Real muR, Real rollR, Real load) { return muR * rollR * load; }

	// 6 pi mu a^2 |v_t|: the Stokes drag 6 pi mu a |v_t| of the flow a sphere follows, about its contact point (lever a)
	inline Real dragMomentAboutContact(Real viscosity, Real a, Real vt) { return 6 * M_PI * viscosity * a * a * vt; }

	// G_c = mu_r F_adh / (momentFactor pi mu a^2): the wall shear rate whose moment about the contact point, momentFactor pi mu a^3 G, equals the rolling limit mu_r a F_adh (momentFactor 10: free-space Stokes and rotational drag; 13.98 = 6 x 1.7005 + 4 x 0.944: Goldman, Cox & Brenner 1967)
	inline Real criticalWallShear(Real muR, Real adhForce, Real momentFactor, Real viscosity, Real a)
	{
		return muR * adhForce / (momentFactor * M_PI * viscosity * a * a);
	}

	// 6 a_i h_i^2 + 4 a_i^3: the flow's moment (over pi mu G) about a wall contact on a member at rest at height h_i: Stokes drag 6 pi mu a_i G h_i times the lever h_i, and the rotational drag 8 pi mu a_i^3 G/2
	inline Real memberMoment(Real ai, Real h) { return 6 * ai * h * h + 4 * ai * ai * ai; }

	// 10 a^3: a lone crystal's moment (over pi mu G) about its wall contact (memberMoment at h = a)
	inline Real loneMoment(Real a) { return 10 * a * a * a; }

	// v = (10/14) a (G - G_c) / G G_vec: the steady rolling, without slip, of a sphere on a wall in the shear G_vec (G = |G_vec|; free-space Stokes and rotational drag: tests/test_contact_law.py)
	inline Vector3r rollingVelocity(Real a, Real g, Real Gc, const Vector3r& G) { return (Real(10) / 14) * a * (g - Gc) / g * G; }

} // namespace capture_physics
} // namespace yade
