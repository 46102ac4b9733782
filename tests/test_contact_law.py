"""Issue 3: the constant-adhesion contact law against analytical results.

References: linear-hysteresis (Walton & Braun 1986) restitution e = sqrt(K1/K2) and contact
duration pi/2 (sqrt(m/K1) + sqrt(m/K2)); the constant adhesive force F_adh = f_adh g m acting
up to the range delta_adh (Marshall & Li 2014); Coulomb's law for a block on an incline
(sliding iff tan(angle) > mu_s, then a = g cos(angle) (tan(angle) - mu_d)).
"""
import json
import math
import os
import sys

import numpy as np
import pytest

from conftest import REPO, run_yade

# every test here starts YADE or the fluid solver (make test-fast leaves them out)
pytestmark = pytest.mark.coupled

CASES = os.path.join(REPO, "tests", "dem_cases.py")


def case(name, tmp_path, timeout=300, **kw):
    out = tmp_path / f"{name}.json"
    args = [name, f"out={out}"] + [f"{k}={v}" for k, v in kw.items()]
    rc, log, _ = run_yade(CASES, args, timeout=timeout)
    assert rc == 0, log[-3000:]
    return json.loads(out.read_text())


@pytest.mark.parametrize("e", [0.3, 0.6, 0.9])
@pytest.mark.parametrize("kind", ["impact_pp", "impact_pw"])
def test_head_on_impact_restitution_and_duration(kind, e, tmp_path):
    r = case(kind, tmp_path, e=e, dt_frac=2e-3)
    assert abs(r["e_measured"] - e) < 0.01 * e, r
    assert abs(r["tc_measured"] - r["tc_analytic"]) < 0.02 * r["tc_analytic"], r


@pytest.mark.parametrize("e_pp,e_pw", [(0.9, 0.3), (0.3, 0.9)])
def test_wall_material_has_its_own_restitution(e_pp, e_pw, tmp_path):
    """A facet of restitution e_pw hit by a sphere of restitution e_pp rebounds with e_pw
    (the wall's material sets the particle-wall pair), within 1%, either way round: a pair
    restitution of min(e_pp, e_pw) fails the second case, the sphere's e the first."""
    r = case("impact_pw", tmp_path, e=e_pp, e_wall=e_pw, dt_frac=2e-3)
    assert abs(r["e_measured"] - e_pw) < 0.01 * e_pw, r
    assert abs(r["tc_measured"] - r["tc_analytic"]) < 0.02 * r["tc_analytic"], r


@pytest.mark.parametrize("e_wall", [0.0, 0.9, 0.2])
def test_critical_step_counts_the_wall_material(e_wall, tmp_path):
    """dtCrit = 2/omega_max, omega_max^2 = 4 E r/(e_min^2 m), e_min over the spheres' and the
    walls' materials (e = 0.5 here): a softer-rebounding wall (0.2) lowers it, a stiffer one
    (0.9) does not; exact formula, so to round-off."""
    r = case("critical_step", tmp_path, e=0.5, e_wall=e_wall)
    assert abs(r["crit"] - r["analytic"]) < 1e-12 * r["analytic"], r


@pytest.mark.parametrize("pull,leaves", [(0.99, False), (1.01, True)])
def test_pull_off_at_the_adhesive_force(pull, leaves, tmp_path):
    r = case("pull_off", tmp_path, f_adh=1e4, pull=pull, e=0.3)
    if leaves:
        assert r["gap"] > r["range_pw"], r
    else:
        assert r["gap"] < 0.01 * r["range_pw"], r


@pytest.mark.parametrize("pull,leaves", [(0.99, False), (1.01, True)])
def test_particle_pair_pull_off_at_the_lighter_particles_adhesion(pull, leaves, tmp_path):
    """Particle-particle adhesion through the plugin's law, F_adh = f_adh g min(m_i, m_j): a light
    crystal on a fixed one of 8 times its mass holds under 0.99 F_adh and leaves under 1.01
    (with max() or the heavier mass it would hold under both)."""
    r = case("pull_off_pp", tmp_path, f_adh=1e4, pull=pull, e=0.3, range_pp=5e-6)
    assert r["mass_ratio"] > 7.9, r
    if leaves:
        assert r["gap"] > r["range_pp"], r
    else:
        assert r["gap"] < 0.01 * r["range_pp"], r


@pytest.mark.parametrize("ratio,captured", [(0.9, True), (1.1, False)])
def test_particle_passing_a_particle_captured_only_within_range(ratio, captured, tmp_path):
    """A crystal passing a fixed one at a closest surface gap of 0.9 delta_pp is captured and
    stays within the range; at 1.1 delta_pp it is not deflected at all."""
    rng = 5e-6
    r = case("passing_pp", tmp_path, f_adh=1e3, gap=ratio * rng, range_pp=rng, v=0.05)
    if captured:
        assert r["gap"] < rng, r
    else:
        assert r["vz"] == 0.0 and abs(r["z"]) < 1e-15, r


@pytest.mark.parametrize("ratio,captured", [(0.9, True), (1.1, False)])
def test_passing_sphere_captured_only_within_range(ratio, captured, tmp_path):
    rng = 20e-6
    r = case("passing", tmp_path, f_adh=1e3, gap=ratio * rng, range_pw=rng, v=0.05)
    if captured:
        assert r["z"] < 0.01 * rng, r
    else:
        assert abs(r["vz"]) == 0.0 and abs(r["z"] - ratio * rng) < 1e-12, r


@pytest.mark.parametrize("ratio,slides", [(0.97, False), (1.05, True)])
def test_incline_slides_only_above_static_friction(ratio, slides, tmp_path):
    r = case("incline", tmp_path, mu_s=0.7, mu_d=0.5, tan_ratio=ratio, f_adh=0.0, e=0.5, E=1e7)
    if slides:
        # sliding under the dynamic coefficient: a = g cos(theta) (tan(theta) - mu_d), within 3%
        # (with mu_s instead, a would be 7 times smaller)
        a = (r["vx"] - r["vx0"]) / r["hold"]
        assert abs(a - r["a_expected"]) < 0.03 * r["a_expected"], r
    else:
        assert abs(r["slide"]) < 1e-3 * r["r"], r


@pytest.mark.parametrize("ratio,rolls", [(0.5, False), (2.0, True)])
def test_incline_rolls_only_above_the_rolling_limit(ratio, rolls, tmp_path):
    """A free sphere (no adhesion, mu_s = 0.7: no slip) on an incline with rolling friction
    mu_r = 0.1 (Ai et al. 2011, type C): at rest below tan(theta) = mu_r; above it, it rolls with
    a = 5/7 g (sin(theta) - mu_r cos(theta)) within 3% (5/7 g sin(theta), twice as much, without
    the resistance)."""
    r = case("rolling", tmp_path, mu_s=0.7, mu_d=0.7, mu_r=0.1, tan_ratio=ratio, f_adh=0.0, e=0.5, E=1e7)
    if rolls:
        a = (r["vx"] - r["vx0"]) / r["hold"]
        assert abs(a - r["a_expected"]) < 0.03 * r["a_expected"], r
        assert abs(r["spin"] * r["r"] - r["vx"]) < 0.01 * r["vx"], "slips instead of rolling"
    else:
        assert abs(r["travel"]) < 1e-3 * r["r"], r


@pytest.mark.parametrize("ratio, rolls", [(0.5, False), (2.0, True)])
def test_adhered_sphere_in_wall_shear_flow_rolls_only_above_the_rolling_limit(ratio, rolls, tmp_path):
    """A crystal held on a wall by adhesion (f_adh 1e3, no gravity) in the shear flow u = G z,
    Stokes drag and rotational drag of the undisturbed flow (dem_cases.shear_roll). Rolling
    friction mu_r = 0.1 holds it while the flow's moment about the contact, 10 pi mu r^3 G, is
    below mu_r r F_adh; at twice that shear it rolls without slip at the steady rate
    omega = (10 G - mu_r F_adh/(pi mu r^2))/14 within 3% (without the resistance: twice as fast)."""
    r = case("shear_roll", tmp_path, r=12.5e-6, E=1e7, e=0.3, f_adh=1e3, range_pw=5e-6, mu_r=0.1,
             mu_s=0.7, mu_d=0.7, shear_ratio=ratio)
    if rolls:
        assert abs(r["spin"] - r["omega_expected"]) < 0.03 * r["omega_expected"], r
        assert abs(r["vx"] - r["spin"] * r["r"]) < 0.01 * r["vx"], "slips instead of rolling"
    else:
        assert abs(r["travel"]) < 1e-3 * r["r"], r


ROLL = dict(r=12.5e-6, E=1e7, e=0.3, f_adh=1e3, range_pw=5e-6, mu_r=0.1, mu_s=0.7, mu_d=0.7)


@pytest.mark.parametrize("ratio", [0.5, 2.0])
def test_capture_model_rolls_on_a_wall_where_the_full_law_rolls(ratio, tmp_path):
    """The capture model's rolling state (CaptureEngine.fluidViscosity, setWallShear) against the
    full law in the same shear flow (dem_cases.shear_roll): its critical shear is the full law's
    rolling limit mu_r F_adh / (10 pi mu r^2) (F_adh = f_adh g m, computed here); below it the
    crystal is captured where it lands; at twice it rolls at the full law's measured steady speed
    within 3% (the full law's own agreement with the steady rate, its test above), and is captured
    where the wall's shear falls below the limit (downstream part at half of it), within two steps'
    travel of that part's edge."""
    r = case("capture_shear", tmp_path, vz=0.01, shear_ratio=ratio, shear_down=0.5, **ROLL)
    m = 2795.0 * 4 / 3 * math.pi * ROLL["r"] ** 3
    G_c = ROLL["mu_r"] * ROLL["f_adh"] * 9.81 * m / (10 * math.pi * 1e-2 * ROLL["r"] ** 2)   # the seed's g (eq. 11)
    assert abs(r["G_c"] - G_c) < 1e-6 * G_c, r
    assert not r["dynamic"] and r["captured"] == 1 and abs(r["z"]) < 1e-9 * ROLL["r"], r
    if ratio < 1:
        assert r["starts"] == 0 and abs(r["x"] - r["x0"]) < 1e-9 * ROLL["r"], r
        return
    full = case("shear_roll", tmp_path, shear_ratio=ratio, **ROLL)
    assert abs(r["roll_speed"] - full["vx"]) < 0.03 * full["vx"], (r, full)
    assert r["starts"] == 1 and r["stops"] == 1 and r["rolling"] == 0, r
    assert 0 <= r["x"] <= 2 * r["roll_speed"] * r["dt"], r


def test_capture_model_roll_stops_at_a_deposit_crystal(tmp_path):
    """A crystal rolling on a wall (twice the critical shear everywhere) meets a deposit crystal
    sitting 6 radii downstream of its landing: captured touching it (gap below 1e-9 r), 2 radii
    short of its centre, as the full law's rolling crystal stops against a sphere of its size
    (the flow's push then points at the obstacle's centre)."""
    r = case("capture_shear", tmp_path, vz=0.01, shear_ratio=2.0, shear_down=2.0, block=6.0, **ROLL)
    assert not r["dynamic"] and r["stops"] == 1 and abs(r["blocker_gap"]) < 1e-9 * ROLL["r"], r
    assert abs(r["x"] - (r["x0"] + 4 * ROLL["r"])) < 1e-6 * ROLL["r"], r


@pytest.mark.parametrize("pair, ratio", [("stand", 0.5), ("lie", 2.0)])
def test_capture_model_rolls_a_standing_doublet_on_its_one_contact(pair, ratio, tmp_path):
    """An agglomerate rolls on the one wall contact it lands on under the flow's moment about it:
    each member's Stokes drag at its centre (fluid velocity G h, h its height) times its lever h, and
    its rotational drag (the coupled solver's forces; 10 pi mu a^3 G for a lone crystal, the test
    above). A doublet standing on the wall (heights a and 3a): 68 pi mu a^3 G, so its critical
    shear is 10/68 of a lone crystal's. At half a crystal's critical shear (where a crystal is
    captured) it rolls, at (10/14) G a_e (1 - G_c/G) with a_e = 2^(1/3) a, and is captured where the
    wall's shear falls to 0.1 of a crystal's (below its 0.147). Lying on the wall (two contacts) it
    is captured where it lands, even at twice a crystal's critical shear, where a crystal rolls.
    Break-check: a doublet rolled as its volume-equivalent sphere (G_c/2) stays at 0.5."""
    r = case("capture_shear", tmp_path, vz=0.01, shear_ratio=ratio, shear_down=0.1, pair=pair, **ROLL)
    assert not r["dynamic"] and not r["mate"]["dynamic"] and r["captured"] == 2, r
    if pair == "lie":
        assert r["starts"] == 0 and abs(r["x"] - r["x0"]) < 1e-9 * ROLL["r"], r
        return
    G, G_c = ratio * r["G_c"], 10 / 68 * r["G_c"]
    v = 10 / 14 * G * 2 ** (1 / 3) * ROLL["r"] * (1 - G_c / G)
    assert r["starts"] == 1 and r["stops"] == 1 and abs(r["roll_speed"] - v) < 1e-6 * v, (r, v)
    assert 0 <= r["x"] <= 2 * r["roll_speed"] * r["dt"], r


@pytest.mark.parametrize("mu", [0.0, 0.3])
def test_energy_not_gained_in_closed_box(mu, tmp_path):
    """1000 spheres, e = 1, 1e5 steps: conserved without friction, only lost with it."""
    r = case("energy_box", tmp_path, timeout=900, n=1000, steps=100000, e=1.0, v=0.05, mu_s=mu, mu_d=mu)
    assert r["inside"] and r["steps"] >= 100000
    assert r["E1"] <= r["E0"] * 1.001, r
    if mu == 0:
        assert r["E1"] >= r["E0"] * 0.999, r


@pytest.mark.parametrize("E", [1e6, 1e8, 1e11])
@pytest.mark.parametrize("f_adh", [0.0, 1e3, 1e6])
def test_stable_at_the_extremes_with_automatic_step(E, f_adh, tmp_path):
    r = case("robustness", tmp_path, E=E, f_adh=f_adh, n=60, steps=3000, range_pp=5e-6, range_pw=20e-6)
    assert r["finite"] and r["inside"], r
    assert r["dt"] <= r["dtCrit"], r


def test_time_step_above_critical_is_refused(tmp_path):
    r = case("dt_check", tmp_path)
    assert r["raised"], r
    assert "dtCrit" in r["message"] and "O.dt" in r["message"], r


def test_crystals_made_in_python_leave_through_the_outlet(tmp_path):
    """A resumed run's crystals are made in Python (utils.sphere): OutletRemover erases them in the
    DEM thread, where freeing a Python-made body needs the GIL. Five fly out: all removed, the
    ledger says so, and the process lives (without the GIL it aborted: 'the GIL is released',
    found on resuming the valve's m3/h run, whose crystals reach the outlet within 2 s)."""
    r = case("python_bodies_exit", tmp_path, r=1e-3)
    assert r["removed"][0] == 5 and r["present"][0] == 0, r


def test_mass_ledger_balances_exactly(tmp_path):
    """Injection, wall adhesion, outflow and escape through an open side: every injected
    sphere is present (suspended or adhered), removed at the outlet, or lost with a reason."""
    r = case("ledger", tmp_path, steps=100000, v=2e-6, f_adh=2, r=10e-6, E=1e7)
    n_in, m_in = r["injected"]
    n_lost = sum(c for c, _ in r["lost"].values())
    m_lost = sum(m for _, m in r["lost"].values())
    assert r["removed"][0] > 0 and n_lost > 0 and r["adhered"][0] > 0, r  # every path exercised
    assert n_in == r["present"][0] + r["removed"][0] + n_lost, r
    assert abs(m_in - (r["present"][1] + r["removed"][1] + m_lost)) <= 1e-12 * m_in, r
    assert r["adhered"][0] <= r["present"][0]
    assert abs(sum(r["regions"].values()) - r["adhered"][1]) <= 1e-12 * m_in


@pytest.mark.parametrize("inner", [0.0, 0.5])
def test_injector_brings_crystals_as_the_poiseuille_flux_does(inner, tmp_path):
    """With fluxRadius = R, injected centres follow the Poiseuille flux through the disc (or
    annulus) r_in..0.95 R: in s = r^2/R^2 the density is proportional to 1 - s (Hagen-Poiseuille
    u = 2 U (1 - s)), and each crystal gets its local velocity 2 U (1 - s) exactly. Kolmogorov-
    Smirnov test of 2000 crystals at the 1% level, against the CDF
    ((1 - s_in)^2 - (1 - s)^2) / ((1 - s_in)^2 - (1 - s_out)^2); the area-uniform placement (the
    other option) is rejected by the same test."""
    from scipy import stats
    r = case("inject_profile", tmp_path, v=20, steps=100, r=10e-6, vx=0.8, gap=inner)
    R, U = r["R"], r["U"]
    s = (np.array(r["radial"]) / R) ** 2
    a, b = (1 - (r["r_in"] / R) ** 2) ** 2, (1 - (r["r_out"] / R) ** 2) ** 2
    assert len(s) >= 1900, len(s)
    assert np.allclose(r["ux"], 2 * U * (1 - s), rtol=1e-9, atol=0), "velocity is not the local Poiseuille velocity"
    flux_cdf = lambda x: (a - (1 - x) ** 2) / (a - b)  # noqa: E731
    assert stats.kstest(s, flux_cdf).pvalue > 0.01
    s_in, s_out = (r["r_in"] / R) ** 2, (r["r_out"] / R) ** 2
    assert stats.kstest(s, lambda x: (x - s_in) / (s_out - s_in)).pvalue < 0.01, "cannot tell the flux from uniform"


def test_injector_brings_crystals_as_the_annulus_flux_does_over_an_arc(tmp_path):
    """With fluxInnerRadius = k R (k = 0.8, the valve's housing over casing), centres follow the flux
    of the developed laminar annular flow (Bird, Stewart & Lightfoot 2.4: u ~ 1 - x^2 + (1 - k^2)
    ln x / ln(1/k), x = r/R) over 5-95% of the gap, each at its local velocity (U the annulus' mean),
    and stay within the 45 deg arc from arcStart. Kolmogorov-Smirnov on 2000 crystals at 1% against
    the CDF of u r dr; the area-uniform placement and the tube's Poiseuille weighting (fluxInnerRadius
    = 0) are rejected by the same test."""
    from scipy import stats
    from scipy.integrate import quad
    sys.path.insert(0, REPO)
    from scaledem.geometry.valve import annular_profile
    r = case("inject_profile", tmp_path, v=20, steps=100, r=10e-6, vx=0.8, flux_inner=0.8, arc=45.0)
    R, k, U = r["R"], r["R_inner"] / r["R"], r["U"]
    x = np.array(r["radial"]) / R
    assert len(x) >= 1900, len(x)
    assert np.allclose(r["ux"], annular_profile(x * R, k * R, R, U), rtol=1e-9, atol=0), "not the local annular velocity"
    assert min(r["angle"]) >= 0 and max(r["angle"]) <= 45.0 and max(r["angle"]) > 44.0, (min(r["angle"]), max(r["angle"]))
    xi, xo = r["r_in"] / R, r["r_out"] / R
    u = lambda y: 1 - y * y + (1 - k * k) * np.log(y) / np.log(1 / k)  # noqa: E731
    total = quad(lambda y: u(y) * y, xi, xo)[0]
    flux_cdf = np.vectorize(lambda y: quad(lambda q: u(q) * q, xi, min(max(y, xi), xo))[0] / total)
    assert stats.kstest(x, flux_cdf).pvalue > 0.01
    assert stats.kstest(x ** 2, lambda s: (s - xi ** 2) / (xo ** 2 - xi ** 2)).pvalue < 0.01, "cannot tell the flux from uniform"
    tube = np.vectorize(lambda y: quad(lambda q: (1 - q * q) * q, xi, min(max(y, xi), xo))[0]
                        / quad(lambda q: (1 - q * q) * q, xi, xo)[0])
    assert stats.kstest(x, tube).pvalue < 0.01, "cannot tell the annulus' flux from the tube's"



# --- the capture model (contact model "capture", yade_plugin/Capture.hpp) ----------------------

@pytest.mark.parametrize("vz", [0.02, 0.2])
def test_capture_where_the_path_enters_the_wall_range(vz, tmp_path):
    """A crystal flying towards a wall (no gravity, no fluid) is captured where its straight
    path enters the wall range and lands where the full law's adhesion would bring it: pulled
    across the range at a = f_adh g from the normal speed vz, t = (sqrt(vz^2 + 2 a delta) -
    vz)/a, it moves vx t along the wall (within one step's path); it is moved onto the wall (gap
    0 to round-off) and left there at rest, one capture event of one crystal. Without the
    capture it would fly on; landing straight below (no pull-in travel) is 6.2 and 4.7 um short."""
    import math
    rng, f_adh, vx = 20e-6, 1e3, 0.1
    r = case("capture_wall", tmp_path, f_adh=f_adh, range_pw=rng, vx=vx, vz=vz, dt_frac=0.05)
    a = f_adh * 9.81
    t = (math.sqrt(vz * vz + 2 * a * rng) - vz) / a
    assert abs(r["x"] - (r["x_enter"] + vx * t)) <= r["step_path"], (r, vx * t)
    assert abs(r["z"]) < 1e-15, r
    assert r["dynamic"] is False and r["v"] == 0.0, r
    assert r["n_captured"] == 1 and r["sizes"] == {"1": 1}, r
    # the energy margin's speed is the approach along the normal (vz), not the speed (the full law's
    # sticking edge is a normal speed)
    assert abs(r["approach"] - vz * math.sqrt(r["mass"])) < 1e-9 * vz * math.sqrt(r["mass"]), r


def test_capture_entrance_is_a_slab_downstream_of_the_injection_plane(tmp_path):
    """CaptureEngine.entranceLength excludes the slab [0, length) downstream of the entrance plane
    (the DTB's entrance tests cover a crystal inside it); a crystal upstream of the plane is
    captured as anywhere (the valve injects mid-domain, above its ports: the half-space test this
    replaces left every crystal below the injection plane uncapturable while the wall's adhesion
    still pulled it, to 2.2 m/s at the ports, where the swept check stopped the run; the earlier
    build fails this test)."""
    rng, L = 20e-6, 400 * 10e-6
    r = case("capture_wall", tmp_path, f_adh=1e3, range_pw=rng, vx=0.1, vz=0.2, dt_frac=0.05, entrance_x=L, entrance_len=2 * L)
    assert r["n_captured"] == 1 and r["dynamic"] is False, r


@pytest.mark.parametrize("ratio,captured", [(0.9, True), (1.1, False)])
def test_capture_only_within_the_wall_range(ratio, captured, tmp_path):
    """Flying parallel to the wall at a gap of 0.9 / 1.1 wall ranges: captured / never."""
    rng = 20e-6
    r = case("capture_wall", tmp_path, f_adh=1e3, range_pw=rng, vx=0.1, vz=0.0, gap=ratio * rng, dt_frac=0.05)
    assert (r["n_captured"] == 1) == captured and r["dynamic"] is not captured, r
    if captured:
        assert abs(r["z"]) < 1e-15, r
    else:
        assert abs(r["z"] - ratio * rng) < 1e-15, r


def test_capture_pair_joins_moves_as_one_and_is_captured_together(tmp_path):
    """Two crystals in flight (r and 1.5 r) join when their gap falls to the particle range:
    the gap is closed (to round-off), the pair's momentum kept (to 1e-12); under forces F and
    -F/2 on the members (and a torque) both accelerate as one at (F/2)/(m_a + m_b) (1e-9), keep
    their relative position (1e-15 m) and do not spin; a wall across their path captures both
    in one event of two. An erased member (a crystal leaving at the outlet) leaves the
    agglomerate, which dissolves. Breaking the force sharing fails the acceleration check."""
    rpp, rpw = 5e-6, 20e-6
    r = case("capture_pair", tmp_path, f_adh=1e3, range_pp=rpp, range_pw=rpw, v=0.05, dt_frac=0.05, pull=1e-9)
    assert len(r["groups"]) == 1 and len(r["groups"][0]) == 2, r
    assert abs(r["gap_joined"]) < 1e-15, r
    assert abs(r["approach"] - r["approach_ref"]) < 1e-9 * r["approach_ref"], r   # relative normal speed, reduced mass
    scale = max(abs(x) for x in r["p0"])
    assert all(abs(a - b) < 1e-12 * scale for a, b in zip(r["p_joined"], r["p0"])), r
    assert r["v_a"] == r["v_b"], r
    for dv in (r["dv_a"], r["dv_b"]):
        assert abs(dv[0] - r["dv_ref"]) < 1e-9 * abs(r["dv_ref"]) and abs(dv[1]) < 1e-20 and abs(dv[2]) < 1e-20, r
    assert r["rel_drift"] < 1e-15 and r["spin"] == [0.0, 0.0], r
    assert r["dynamic"] == [False, False] and r["n_captured"] == 2 and r["sizes"] == {"2": 1}, r
    assert abs(r["wall_gap"]) < 1e-15, r
    assert len(r["groups_before_erase"]) == 1 and r["groups_after_erase"] == [], r


def test_capture_rolls_after_landing_by_v_t_times_roll_time(tmp_path):
    """With CaptureEngine.rollTime the crystal that lands on the wall rolls on along it by
    vx rollTime (the full law's roll, scaledem/study/capture_roll.py) beyond the pull-in landing
    x_enter + vx t (within one step's path); without the roll it would stop 2 radii short."""
    import math
    rng, f_adh, vx, vz, roll = 20e-6, 1e3, 0.1, 0.2, 2e-4
    r = case("capture_wall", tmp_path, f_adh=f_adh, range_pw=rng, vx=vx, vz=vz, dt_frac=0.05, roll_time=roll)
    a = f_adh * 9.81
    t = (math.sqrt(vz * vz + 2 * a * rng) - vz) / a
    assert abs(r["x"] - (r["x_enter"] + vx * (t + roll))) <= r["step_path"], (r, vx * roll)
    assert abs(r["z"]) < 1e-15 and r["dynamic"] is False, r


def test_capture_roll_stops_at_the_deposit_crystal_in_its_way(tmp_path):
    """A deposit crystal on the wall 3 radii beyond the pull-in landing, in the way of a 2-radius
    roll: the crystal stops touching it (gap 0 to 1e-9 r) and stays on the wall, never
    passing through it (the landing is swept against the deposit)."""
    rad = 10e-6
    r = case("capture_wall", tmp_path, f_adh=1e3, range_pw=20e-6, vx=0.1, vz=0.2, dt_frac=0.05, roll_time=2e-4,
             block=3.0, r=rad)
    assert abs(r["blocker_gap"]) < 1e-9 * rad and abs(r["z"]) < 1e-12 * rad, r


@pytest.mark.parametrize("config", [dict(n=1, ox=0.5), dict(n=1, ox=1.0), dict(n=2, ring=1.2, ox=0.3)],
                         ids=["beside-one", "beside-one-wide", "groove-of-two"])
def test_capture_lands_where_the_full_law_brings_a_crystal_to_rest(config, tmp_path):
    """A DTB case I crystal coming down on fixed deposit crystals from the wall range's edge: off
    one crystal it rolls down beside it onto the wall; between two 0.4 r apart it stays in the
    groove on top. The capture model (swept landing, then settling under the adhesive pulls)
    puts it where the full law (softening 1) brings it to rest, within the full law's own
    departure from touching spheres: the overlap of the impact at the speed the wall's pull gives
    over its range, v = sqrt(2 a delta), delta_max = v sqrt(m/K1) (0.14 r). Landing where it
    touched (no settling) is 0.36-2.4 r off, pulled straight through the deposit (no swept
    landing) 1.0-1.6 r."""
    import math
    p = dict(r=12.5e-6, E=1e8, e=0.3, f_adh=1e5, range_pp=17.3e-6, range_pw=86.8e-6, mu_r=0.1, v=0.1, dt_frac=0.02,
             steps=100000, **config)
    res = {m: case("settle", tmp_path, model=m, **p) for m in ("full", "capture")}
    m = 2795.0 * 4 / 3 * math.pi * p["r"] ** 3
    tol = math.sqrt(2 * p["f_adh"] * 9.81 * p["range_pw"]) * math.sqrt(m / (p["E"] * p["r"])) / p["r"]
    off = math.dist(res["full"]["pos"], res["capture"]["pos"])
    assert off < tol, (off, tol, res)
    assert res["capture"]["settled"] == 1 and min(res["capture"]["support_gaps"]) > -1e-9, res


def test_capture_step_that_could_cross_a_capture_surface_is_refused(tmp_path):
    """A step in which a crystal in flight could cross its capture surface (2 v dt above half
    the smallest range) stops the run with a message naming O.dt and its limit."""
    r = case("capture_dt", tmp_path, f_adh=1e3, range_pp=5e-6, range_pw=20e-6, v=1.0, dt_frac=0.5)
    assert "O.dt" in r["error"] and "must be below" in r["error"], r


@pytest.mark.parametrize("ratio,sticks", [(0.8, True), (1.6, False)])
def test_full_law_sticks_below_the_energy_edge_and_bounces_out_above(ratio, sticks, tmp_path):
    """The edge of the capture model's energy criterion, against the full law: a crystal reaching
    the wall range's edge at v0 along the normal is pulled in over delta (v^2 = v0^2 + v_esc^2,
    v_esc^2 = 2 F_adh delta/m), rebounds with e v and escapes iff (e v)^2 > v_esc^2, i.e. above
    v0 = v_esc sqrt(1 - e^2)/e. The full law (DTB case I crystal, E 1e8, e 0.3) sticks at 0.8 of
    it and bounces out at 1.6 (the edge is measured between 1.0 and 1.4, bench/capture_vs_full.json;
    adhesion acting during the contact moves it a little)."""
    import math
    import sys
    sys.path.insert(0, REPO)
    from scaledem.physics import sticking_edge
    r, rho, E, e, f_adh, rpw = 12.5e-6, 2795.0, 1e8, 0.3, 1e5, 86.8e-6
    m = rho * 4 / 3 * math.pi * r ** 3
    F = f_adh * 9.81 * m
    edge = math.sqrt(2 * F * rpw / m) * math.sqrt(1 - e * e) / e
    assert abs(sticking_edge(F, rpw, m, e) / edge - 1) < 1e-12
    res = case("approach", tmp_path, n=1, v=ratio * edge, r=r, rho=rho, E=E, e=e, f_adh=f_adh, range_pp=17.3e-6,
               range_pw=rpw, dt_frac=0.02)
    assert (res["adhered"] == 1) == sticks, res


@pytest.mark.parametrize("ratio,sticks", [(0.8, True), (1.6, False)])
def test_capture_model_bounces_where_the_full_law_bounces(ratio, sticks, tmp_path):
    """CaptureEngine.bounce against the full law's runs of the test above (same crystal, wall and
    speeds): it sticks at 0.8 of the energy edge and bounces out at 1.6, where it leaves along the
    normal at the full law's exit speed sqrt(e^2 (v0^2 + v_esc^2) - v_esc^2), less the one step of
    wall adhesion (NearestWallAdhesion) it feels at the range's edge on its way out (to 1e-6); the
    full law's own exit speed is within 10% of it (adhesion acting during its contact, which the
    edge's derivation leaves out, moves its edge by up to 1.4x, bench/capture_vs_full.json).
    Without bounce the capture model sticks at both."""
    r, rho, E, e, f_adh, rpw = 12.5e-6, 2795.0, 1e8, 0.3, 1e5, 86.8e-6
    v_esc2 = 2 * f_adh * 9.81 * rpw
    v0 = ratio * math.sqrt(v_esc2) * math.sqrt(1 - e * e) / e
    kw = dict(n=1, v=v0, r=r, rho=rho, E=E, e=e, f_adh=f_adh, range_pp=17.3e-6, range_pw=rpw)
    cap = case("approach", tmp_path, model="capture", bounce=1, **kw)
    assert (cap["adhered"] == 1) == sticks, cap
    assert case("approach", tmp_path, model="capture", bounce=0, **kw)["adhered"] == 1
    if not sticks:
        out = math.sqrt(e * e * (v0 * v0 + v_esc2) - v_esc2)
        one_step = f_adh * 9.81 * 0.1 * 17.3e-6 / v0   # a dt (dem_cases.approach: 0.1 range_pp / v)
        assert abs(cap["vz"][0] - (out - one_step)) < 1e-6 * out, (cap, out)
        full = case("approach", tmp_path, model="full", dt_frac=0.02, **kw)
        assert full["adhered"] == 0 and abs(full["vz"][0] - out) < 0.1 * out, (full, out)


@pytest.mark.parametrize("ratio,captured", [(0.8, True), (1.25, False)])
def test_capture_model_crystal_leaving_a_deposit_crystal_escapes_only_faster_than_adhesion_can_stop(ratio, captured, tmp_path):
    """With bounce, a crystal halfway into a deposit crystal's range moving away from it at w:
    adhesion (F_adh over the remaining half range; the capture model applies no particle-pair
    force, so the engine decides) stops it unless w^2 > 2 (F_adh/m) delta/2; at 0.8 of that speed it
    is captured, at 1.25 it escapes (a bounced crystal leaves from the range's edge). A rule letting
    every receding crystal go fails the first (checked with the earlier build)."""
    rng, f_adh = 20e-6, 1e3
    w = ratio * math.sqrt(2 * f_adh * 9.81 * rng / 2)
    r = case("capture_leave", tmp_path, f_adh=f_adh, range_pp=rng, gap=rng / 2, v=w)
    assert (r["captured"] == 1) == captured and r["dynamic"] is not captured, r


@pytest.mark.parametrize("ratio,stays", [(0.5, True), (2.0, False)])
def test_capture_model_crystal_passing_a_deposit_crystal_stays_below_the_rolling_limit(ratio, stays, tmp_path):
    """A crystal following the flow past a deposit crystal (DTB case I fluid, f_adh 1e3, mu_r 0.2),
    entering the particle range at sin(theta) = 1/2 off its centre line: the drag of its tangential
    velocity about the contact point, 6 pi mu r^2 v sin(theta), against the pair's rolling limit
    mu_r (r/2) F_adh. At half the critical speed it is captured touching the deposit crystal; at
    twice it goes on past (still in flight, beyond the range; its normal approach there, v cos(theta),
    is below the sticking edge at e = 0.3: no bounce). Without the criterion (mu = 0) it is captured
    at both (checked)."""
    r, f_adh, mu_r, mu, rpp = 12.5e-6, 1e3, 0.2, 2.13e-4, 17.3e-6
    m = 2795.0 * 4 / 3 * math.pi * r ** 3
    v_c = mu_r * (r / 2) * f_adh * 9.81 * m / (6 * math.pi * mu * r * r * 0.5)
    res = case("capture_glance", tmp_path, r=r, f_adh=f_adh, mu_r=mu_r, mu_f=mu, range_pp=rpp, range_pw=5e-6, gap=0.5, e=0.3,
               v=ratio * v_c)
    assert res["bounces"] == 0, res
    if stays:
        assert res["captured"] == 1 and not res["dynamic"] and abs(res["gap"]) < 1e-9 * r and res["roll_offs"] == 0, res
    else:
        assert res["captured"] == 0 and res["dynamic"] and res["roll_offs"] == 1 and res["gap"] > rpp, res


def test_buried_deposit_crystals_are_those_a_new_crystal_cannot_reach(tmp_path):
    """A 4 x 4 x 4 face-centred cubic block of deposit crystals on a wall, with the wall layer:
    CapturedDeposit takes out of YADE exactly the crystals whose 12 lattice neighbours are all
    there or below the wall (12 of 64: the 2 x 2 core of each of the three lower layers; the
    count comes from the lattice, not from the probes), keeps the deposit's mass and count, and
    writes all 64 to constant/depositCrystals. Treating the wall as absent would expose the
    bottom layer's core; probing only at the contact distance finds the same here (FCC leaves no
    room beyond it)."""
    import math
    import numpy as np
    r = case("bury", tmp_path, n=4, r=10e-6, range_pp=5e-6, range_pw=20e-6, f_adh=1e3)
    sites = {int(k): np.array(v) for k, v in r["sites"].items()}
    d = 2.0   # in radii
    e1, e2 = np.array([d, 0, 0]), np.array([d / 2, d * math.sqrt(3) / 2, 0])
    lift = np.array([d / 2, d * math.sqrt(3) / 6, d * math.sqrt(2 / 3)])
    shell = [e1, -e1, e2, -e2, e2 - e1, e1 - e2, lift, lift - e1, lift - e2, -lift, -lift + e1, -lift + e2]
    pts = np.array(list(sites.values()))
    expected = sorted(i for i, x in sites.items()
                      if all((x + v)[2] < 1 - 1e-9 or np.linalg.norm(pts - (x + v), axis=1).min() < 1e-6 for v in shell))
    assert len(expected) == 12 and sorted(r["buried"]) == expected, (sorted(r["buried"]), expected)
    assert abs(r["mass_after"] - r["mass"]) < 1e-12 * r["mass"] and r["count"] == r["n"] == r["n_file"] == 64, r
    assert abs(r["archived_mass"] - 12 / 64 * r["mass"]) < 1e-12 * r["mass"], r


@pytest.mark.parametrize("morph", [1.0, 3.0, 2.5])
def test_morphological_factor_lands_m_minus_1_copies_beside_each_capture(morph, tmp_path):
    """CaptureEngine.morphFactor M: 30 crystals rain one by one onto a wall; each capture owes M - 1
    copies, placed beside it or, without room there, at a later capture: copies placed + still owed
    = (M - 1) x captured exactly, and fewer than M are owed at the end (a placement that kept
    failing would pile up the debt). Every sphere then touches the wall or another (gap <= 1e-6 r:
    a copy left where it started floats) and none overlaps another (a copy dropped onto the crystal
    it copies would), and the ledger counts the copies' mass (present = injected + added)."""
    n = 30
    r = case("morph_rain", tmp_path, n=n, morph=morph, r=10e-6, range_pp=5e-6, range_pw=20e-6, v=0.1, f_adh=1e5)
    assert r["captured"] == n and r["in_flight"] == 0, r
    assert r["copies"] + r["owed"] == pytest.approx((morph - 1) * n, abs=1e-9) and r["owed"] < morph, r
    assert r["spheres"] == n + r["copies"] and r["added_count"] == r["copies"], r
    assert r["added_mass"] == pytest.approx(r["copies"] * r["crystal_mass"], rel=1e-12), r
    assert r["largest_gap"] <= 1e-6 and r["overlap"] <= 1e-6 and r["lowest"] >= -1e-9, r
