"""Issue 5: post-processing and scene files."""
import os
import sys

import numpy as np
import pytest

from conftest import REPO

sys.path.insert(0, REPO)
from scaledem.analysis.fit import fit_power_time, power_time  # noqa: E402
from scaledem.study import scene_file  # noqa: E402


@pytest.mark.parametrize("A,B,T", [(9843.0, 1.05e-3, 27.0), (15339.0, 5.93e-4, 21.0)])
def test_fit_recovers_seed_parameters_from_a_noisy_curve(A, B, T):
    """Round trip of the fit code (not a check against the seed): f(t) = A t^(B t) at the seed's
    two parameter sets, sampled every 0.2 ms with 1% Gaussian noise; the fit returns A and B
    within 1%."""
    rng = np.random.default_rng(7)
    t = np.arange(1, int(T * 5000) + 1) * 2e-4
    y = power_time(t, A, B) * (1 + 0.01 * rng.standard_normal(len(t)))
    f = fit_power_time(t, y)
    assert abs(f["A"] - A) < 0.01 * A, f
    assert abs(f["B"] - B) < 0.01 * B, f
    assert 0 < f["R2"] <= 1


def test_fit_refuses_too_few_points():
    with pytest.raises(ValueError, match="at least 3 points"):
        fit_power_time([0.0, 1.0], [1.0, 2.0])


def _write(tmp_path, text):
    p = tmp_path / "s.toml"
    p.write_text(text)
    return str(p)


def test_scene_files_load():
    for name in ("dtb_case_I", "dtb_case_II", "pipe"):
        S = scene_file.load(os.path.join(REPO, "yade_scripts", "scenes", f"{name}.toml"))
        # SPEC.md §3: 18.7 kg/m3 x 10 mL/min = 3.1e-6 kg/s (case I)
        rate = scene_file.solid_mass_rate(S, volume=1.0)
        assert abs(rate - S["crystals"]["solid_rate"] * 10e-6 / 60) < 1e-15
    # SPEC.md §3: F_adh = 2.24e-5 N (case I), 3.61e-5 N (case II)
    for name, F in (("dtb_case_I", 2.24e-5), ("dtb_case_II", 3.61e-5)):
        S = scene_file.load(os.path.join(REPO, "yade_scripts", "scenes", f"{name}.toml"))
        assert abs(scene_file.adhesion_force(S) - F) < 0.005 * F


def test_flow_rate_units():
    """The valve's 14.4 m3/day is 1.667e-4 m3/s (SPEC.md §3b); the DTB's 10 mL/min 1.667e-7."""
    assert abs(scene_file.FLOW_UNITS["m3/day"](14.4) - 1.6667e-4) < 1e-8
    assert abs(scene_file.FLOW_UNITS["mL/min"](10.0) - 1.6667e-7) < 1e-11
    assert abs(scene_file.FLOW_UNITS["m3/h"](3.6) - 1e-3) < 1e-15


@pytest.mark.parametrize("edit,message", [
    (("d = 25e-6", "d = -25e-6"), r"\[crystals\] d must be > 0, got -2.5e-05"),
    (("mu = 2.13e-4                # Pa s\n", ""), r"\[fluid\] mu is missing"),
    (("e_pp = 0.3", "e_pp = 1.5"), r"\[contact\] e_pp must be in \(0, 1\]"),
    (('solid_rate_reading = "per_m3_solution"', 'solid_rate_reading = "per_day"'), r"solid_rate_reading must be one of"),
    (("E = 1e8", 'E = "stiff"'), r"\[contact\] E must be a number"),
    (("pitch = 2e-3", "pitch = 2e-3\npitchh = 1"), r"\[geometry.coil\] unknown key 'pitchh'"),
    (("[geometry.coil]", "[geometry.helix]"), r"exactly one \[geometry.<kind>\] section"),
    (('model = "laminar"', 'model = "kOmega"'), r"\[flow\] model must be one of laminar, realizableKE"),
    (('model = "laminar"', 'model = "realizableKE"'), r"\[flow\] turbulence_intensity is missing \(needed by model realizableKE\)"),
    (('flow_rate_unit = "mL/min"', 'flow_rate_unit = "L/s"'), r"\[fluid\] flow_rate_unit must be one of"),
    (("gravity = [0.0, 0.0, -9.81]", "gravity = [0.0, -9.81]"), r"'gravity' must be three numbers"),
    (("alpha_min = 0.3", "alpha_min = 1.3"), r"\[numerics\] alpha_min must be in \(0, 1\)"),
    (("[numerics]", "[numerix]"), r"unknown section or key \['numerix'\]"),
    (("soften = 10.0", "soften = 0.5"), r"\[scales.default\] soften must be >= 1"),
    (("voidage = \"Gidaspow\"", "voidage = \"Ergun\""), r"\[forces\] voidage must be one of"),
])
def test_bad_scene_file_values_are_named(tmp_path, edit, message):
    text = open(os.path.join(REPO, "yade_scripts", "scenes", "dtb_case_I.toml")).read()
    assert edit[0] in text
    path = _write(tmp_path, text.replace(edit[0], edit[1], 1))
    with pytest.raises(scene_file.SceneFileError, match=message):
        scene_file.load(path)


def test_scene_entries_overridden_from_the_command_line_are_validated():
    """section.key=value arguments replace scene entries before the validation: a value is read
    as TOML, a bad one is named as in the file, an unknown key is refused."""
    path = os.path.join(REPO, "yade_scripts", "scenes", "dtb_case_I.toml")
    S = scene_file.load(path, {"contact.mu_r": "0.25", "numerics.injection_profile": "flux",
                               "geometry.coil.segments": "4"})
    assert S["contact"]["mu_r"] == 0.25 and S["numerics"]["injection_profile"] == "flux"
    assert S["geometry"]["coil"]["segments"] == 4
    with pytest.raises(scene_file.SceneFileError, match=r"\[contact\] mu_r must be >= 0"):
        scene_file.load(path, {"contact.mu_r": "-1"})
    with pytest.raises(scene_file.SceneFileError, match="no key 'mu_x'"):
        scene_file.load(path, {"contact.mu_x": "1"})
    with pytest.raises(scene_file.SceneFileError, match=r"injection_profile must be one of"):
        scene_file.load(path, {"numerics.injection_profile": "poisson"})
    # issue 13's options: named values, and a combination the relaxed drag cannot carry
    with pytest.raises(scene_file.SceneFileError, match=r"drag_coupling must be one of"):
        scene_file.load(path, {"forces.drag_coupling": "implicit"})
    with pytest.raises(scene_file.SceneFileError, match=r"flow_hold must be >= 0"):
        scene_file.load(path, {"numerics.flow_hold": "-0.01"})
    with pytest.raises(scene_file.SceneFileError, match=r"drag_coupling = \"relaxed\" needs wall_correction = \"none\""):
        scene_file.load(path, {"forces.drag_coupling": "relaxed", "forces.wall_correction": "FaxenBrenner"})
    # the held deposit surface: a named value, and only for the wall layer (as particles the deposit is coupled bodies)
    with pytest.raises(scene_file.SceneFileError, match=r"\[deposit\] surface must be one of"):
        scene_file.load(path, {"deposit.surface": "ghost"})
    with pytest.raises(scene_file.SceneFileError, match=r"surface = \"held\" needs \[deposit\] model = \"wallLayer\""):
        scene_file.load(path, {"deposit.surface": "\"held\""})
    S = scene_file.load(path, {"deposit.surface": "\"held\"", "deposit.model": "\"wallLayer\"", "contact.model": "\"capture\""})
    assert S["deposit"]["surface"] == "held"
    # when a capture sticks: a named value, the capture model's only (the full law has its own edges)
    with pytest.raises(scene_file.SceneFileError, match=r"\[contact\] sticking must be one of"):
        scene_file.load(path, {"contact.sticking": "moment", "contact.model": "\"capture\""})
    with pytest.raises(scene_file.SceneFileError, match=r"sticking = \"edges\" needs \[contact\] model = \"capture\""):
        scene_file.load(path, {"contact.sticking": "edges", "contact.model": "\"full\""})
    assert scene_file.sticking(scene_file.load(path, {"contact.sticking": "edges", "contact.model": "\"capture\""})) == "edges"


def test_missing_scene_file_is_named(tmp_path):
    with pytest.raises(scene_file.SceneFileError, match="does not exist"):
        scene_file.load(str(tmp_path / "nope.toml"))


@pytest.mark.coupled
def test_clean_coil_pressure_drop_matches_curved_pipe_correlation(tmp_path):
    """The case-I coil (study mesh: 3 x 3 core + 2 rings, 0.1 mm cells), laminar, developed
    inflow: the developed pressure gradient over Poiseuille's equals White's (1929) curved-pipe
    factor at the case's Dean number (about 130) within 5%."""
    import subprocess
    from scaledem.coupling import yadefoam
    from scaledem.foamio import case as foam_case
    from scaledem.geometry import coil
    from scaledem.foamio import foam_fields
    S = scene_file.load(os.path.join(REPO, "yade_scripts", "scenes", "dtb_case_I.toml"))
    L = 20e-3
    g = S["geometry"]["coil"]
    tube = coil.coil(g, scene_file.flow_rate(S), length=L)
    rho, mu, U, D = S["fluid"]["rho"], S["fluid"]["mu"], tube.mean_velocity, g["inner_diameter"]
    dt, T = 2e-5, 10e-3      # 10 ms: the secondary flow is developed from the Poiseuille start
    case = yadefoam.prepare_case("conduit", str(tmp_path / "coil"), tube, yadefoam.case_values(
        rho=rho, mu=mu, initial_U=tube.initial_velocity(tube.cell_centres()), inlet_U=lambda t: t.inlet_velocity(),
        end_time=T, fluid_dt=dt, write_interval=int(round(T / dt))))
    p = subprocess.run([os.path.join(REPO, "bin", "scalePimpleFoam"), "-case", case], stdout=subprocess.PIPE,
                       stderr=subprocess.STDOUT, text=True, timeout=600)
    assert p.returncode == 0, p.stdout[-3000:]
    pk = rho * foam_fields.read_internal_field(os.path.join(case, foam_case.latest_time(case), "p"))
    s = np.repeat(0.5 * (tube.s_layers[1:] + tube.s_layers[:-1]), tube.n_cells // tube.n_axial)
    m = (s > 0.5 * L) & (s < 0.95 * L)
    grad = -np.polyfit(s[m], pk[m], 1)[0]
    De = coil.dean_number(rho, mu, U, D, g["coil_diameter"])
    assert 120 < De < 140
    ratio = grad / (32 * mu * U / D ** 2)
    white = coil.white_factor(De)
    assert abs(ratio - white) < 0.05 * white, f"f_curved/f_straight = {ratio:.3f}, White {white:.3f} at De {De:.0f}"


def test_grid_convergence_index_recovers_a_second_order_sequence():
    """f(h) = 1 + 0.3 h^2 on h = 1, 2, 4: observed order 2, extrapolation 1 to round-off,
    GCI_fine = 1.25 |f2 - f1| / f1 / (2^2 - 1) (Roache 1994); a sequence that changes direction
    is reported as not monotone and gets the cautious p = 1."""
    from scaledem.analysis.convergence import gci
    f = [1 + 0.3 * h * h for h in (1, 2, 4)]
    g = gci(*f, 2.0)
    assert abs(g["order"] - 2) < 1e-12 and abs(g["extrapolated"] - 1) < 1e-12
    assert abs(g["gci_fine"] - 1.25 * 0.9 / 1.3 / 3) < 1e-12
    g = gci(1.0, 1.1, 1.05, 2.0)
    assert g["order"] is None and not g["monotone"] and abs(g["gci_fine"] - 1.25 * 0.1) < 1e-12


def test_brinkman_lined_tube_reaches_its_limits():
    """The lined-tube reference (tests/references.py): an impermeable layer is a narrower tube,
    (R/(R-h))^4; a layer far more permeable than the tube is no layer (ratio 1); in between
    it is monotone in the permeability."""
    from references import brinkman_lined_tube_dp_ratio as br
    R, h = 250e-6, 100e-6
    assert abs(br(R, h, 1e-24) / (R / (R - h)) ** 4 - 1) < 1e-6
    assert abs(br(R, h, 1e-3) - 1) < 1e-4
    vals = [br(R, h, K) for K in (1e-14, 1e-12, 1e-10, 1e-8)]
    assert all(a > b for a, b in zip(vals, vals[1:]))


def test_landing_bins_widen_downstream_and_cover_the_length():
    from scaledem.analysis.landing import edges_along
    e = edges_along(5e-3, 0.1e-3)
    assert list(e) == pytest.approx([0, 1e-4, 2e-4, 5e-4, 1e-3, 2e-3, 5e-3])


def test_report_names_the_rungs_a_run_used_with_the_ladders_error(tmp_path):
    """scaledem/analysis/acceleration_error.rungs_used reads a run's settings as ladder rungs, and
    ladder_errors takes the long window's bound over the short window's error (a rung measured on
    both is reported with the window where the deposit developed). Catches a rung left out of a
    report (e.g. the morphological factor), or the error of the wrong window."""
    import json
    from scaledem.analysis import acceleration_error as ae
    scene = os.path.join(REPO, "yade_scripts", "scenes", "dtb_case_I.toml")

    def run(overrides, model, **scale):
        S = scene_file.load(scene, overrides)
        R = dict(scene_file.scale(S, "default"), **scale)
        return dict(scene_data=S, scale=R, contact_model=model, numerics=S["numerics"], fluid_dt=R["fluid_dt"])
    assert [r for r, _ in ae.rungs_used(run({}, "full", soften=1, injection=1))] == []
    assert [r for r, _ in ae.rungs_used(run({}, "full"))] == ["soften 10 + injection 5"]   # the shipped default
    used = ae.rungs_used(run({"contact.model": "capture", "contact.mu_r": "0.2", "deposit.model": "wallLayer",
                              "numerics.flow_hold": "0.01", "forces.drag_coupling": "relaxed"}, "capture",
                             injection=1, morph=3.0, morph_spinup=1e-3))
    assert [r for r, _ in used] == ["capture", "deposits out", "held flow", "relaxed drag", "M 3"]
    ladder = tmp_path / "ladder.json"
    ladder.write_text(json.dumps(dict(summary=dict(
        short=dict(t_dep=4e-3, rungs={"capture": dict(error=0.05), "M 3": dict(error=0.5)}),
        long=dict(t_dep=3e-2, rungs={"M 3": dict(error=0.3, error_bound_vs_direct=0.35),
                                     "combined M 3": dict(parts=["capture", "deposits out", "held flow", "relaxed drag",
                                                                 "M 3"], error=0.6, error_bound_vs_direct=0.65)})))))
    err = ae.ladder_errors(used, str(ladder))
    assert err["capture"][0] == 0.05 and "4 ms" in err["capture"][1]
    assert err["M 3"][0] == 0.35 and "30 ms" in err["M 3"][1]
    assert err["relaxed drag"][0] is None and "not measured" in err["relaxed drag"][1]
    assert all(e is None for e, _ in ae.ladder_errors(used, str(tmp_path / "missing.json")).values())
    # the combination as a whole (rungs measured one at a time do not bound it)
    assert ae.combination_error(used, str(ladder))[0] == 0.65
    assert ae.combination_error(used[:2], str(ladder)) is None


def test_fit_with_the_clean_dp_fixed_recovers_B():
    """postproc.fit.fit_B_fixed_A (issue 15: A is the run's own clean dp): the seed's case-I curve
    with 1% noise on 0-27 s gives B within 3% (2.3 standard errors of B at this noise; the fit
    with A free is 3.5% off here, and one against t instead of t ln t is off by a factor ln t)."""
    from scaledem.analysis.fit import fit_B_fixed_A
    rng = np.random.default_rng(3)
    t = np.linspace(0.1, 27.0, 200)
    y = power_time(t, 9843.0, 1.05e-3) * (1 + 0.01 * rng.standard_normal(t.size))
    f = fit_B_fixed_A(t, y, 9843.0)
    assert abs(f["B"] / 1.05e-3 - 1) < 0.03 and f["R2"] > 0.8, f   # a 10% rise in 1% noise: R2 about 0.9


def test_calibration_finds_where_a_profile_meets_its_target():
    """postproc.calibrate.solve on a synthetic profile B(p) = 1e-3 (p / 50)^0.5 measured with 3
    noisy seeds at 4 values: the value for a target made with p = 20 is recovered within its own
    95% interval, the interval holds p = 20, and a target outside the profile is refused."""
    from scaledem.analysis.calibrate import interval95, solve
    rng = np.random.default_rng(7)
    ps = [5.0, 10.0, 40.0, 80.0]
    truth = 20.0
    profile = {p: list(1e-3 * (p / 50) ** 0.5 * (1 + 0.03 * rng.standard_normal(3))) for p in ps}
    target = 1e-3 * (truth / 50) ** 0.5
    p, (lo, hi), monotone = solve(profile, target)
    assert monotone and lo < truth < hi and lo < p < hi, (p, lo, hi)
    assert abs(p / truth - 1) < 0.15, p
    m, h = interval95([1.0, 2.0, 3.0])   # Student t, 2 degrees of freedom: 4.303 / sqrt(3)
    assert m == 2.0 and abs(h - 4.303 / 3 ** 0.5) < 1e-3
    with pytest.raises(ValueError, match="does not reach the target"):
        solve(profile, 10 * target)


def test_acceleration_error_finds_a_bias_and_not_the_seeds_scatter():
    """scaledem/analysis/acceleration_error.error (issue 14's one definition): synthetic runs whose masses
    grow as m0 t with 5% seed scatter. An accelerated set 30% high on one region is reported 30%
    there (within its resolution) and resolved; a set drawn from the reference's own distribution
    stays within its resolution; a region whose signal is below 5 seed spreads is not counted, and
    "dp rise" can be left out."""
    from scaledem.analysis.acceleration_error import error
    rng = np.random.default_rng(11)
    t = np.linspace(0, 0.01, 21)

    def runs(n, bias=1.0, noisy_region=False):
        out = []
        for _ in range(n):
            f = 1 + 0.05 * rng.standard_normal(3)
            s = dict(t=t, t_dep=t, adhered_mass_kg=1e-9 * t * f[0], dp_Pa=100 + 1e3 * t * f[1])
            g = dict(t=t, t_dep=t, s00_inner=1e-9 * t * f[2] * bias,
                     s01_inner=1e-12 * rng.standard_normal(t.size) if noisy_region else 1e-9 * t * f[2])
            out.append((s, g))
        return out
    ref = runs(3, noisy_region=True)
    biased = error(ref, runs(3, bias=1.3, noisy_region=True))
    assert biased["where"]["quantity"] == "mass s00_inner", biased
    assert abs(biased["error"] - 0.3) < biased["resolution"] and biased["error"] > biased["resolution"], biased
    same = error(ref, runs(3, noisy_region=True))
    assert same["error"] < 2 * same["resolution"], same
    assert "mass s01_inner" in same["not_counted"] and "dp rise" in same["counted"]
    assert "dp rise" not in error(ref, runs(3), skip=("dp rise",))["counted"]


def test_growth_B_reads_the_seeds_curve_and_tells_a_step_by_its_shape():
    """scaledem/analysis/calibrate.growth_B on the seed's case-I curve, 9843 t^(1.05e-3 t) to 27 s with 0.3%
    noise: the "fit" reading gives B within 2% and R2 > 0.9; a run too short for 27 s rising linearly
    at the seed's rate (3.15e-3 /s, 30 ms) gives the same B as a "late rate" (within 2%); a dp that
    steps up by 6% within 0.1 s and stays also gives about the seed's B (within 25%), but with R2 < 0:
    B alone cannot tell growth from an offset, its R2 can."""
    from scaledem.analysis.calibrate import growth_B, rate_as_B
    A, B, T = 9843.0, 1.05e-3, 27.0
    rng = np.random.default_rng(5)
    t = np.linspace(0.01, T, 2700)
    g = growth_B(t, power_time(t, A, B) * (1 + 3e-3 * rng.standard_normal(t.size)), A, T)
    assert g["reading"] == "fit" and abs(g["B"] / B - 1) < 0.02 and g["R2"] > 0.9, g
    c = B / rate_as_B(1.0, T)
    ts = np.linspace(2e-5, 0.03, 1500)
    g = growth_B(ts, A * (1 + c * ts), A, T)
    assert g["reading"] == "late rate" and abs(g["B"] / B - 1) < 0.02 and g["R2"] is None, g
    g = growth_B(t, A * np.where(t < 0.1, 1 + 0.06 * t / 0.1, 1.06), A, T)
    assert abs(g["B"] / B - 1) < 0.25 and g["R2"] < 0, g


def test_events_for_an_interval_are_what_poisson_counts_need():
    """scaledem/analysis/calibrate.events_for_interval against sampling: 3 seeds of Poisson(N) counts at the
    N it gives for 10% give interval95 half-widths (relative to the mean) whose rms is 10% (E[s^2] =
    sigma^2; to the sampling error of 1e4 draws, 0.5%), at the Student t of 2 degrees of freedom; with
    the normal quantile (1.96) instead, N would be 4.8x too small and the rms 22%."""
    from scaledem.analysis.calibrate import events_for_interval, interval95
    N = events_for_interval(0.10, 3)
    assert 600 < N < 640, N     # (4.303 / 0.1)^2 / 3
    rng = np.random.default_rng(3)
    k = rng.poisson(N, size=(10000, 3))
    hw = np.array([interval95(x)[1] for x in k]) / k.mean(axis=1)
    assert abs(np.sqrt(np.mean(hw ** 2)) - 0.10) < 0.003, np.sqrt(np.mean(hw ** 2))
    with pytest.raises(ValueError, match="seeds >= 2"):
        events_for_interval(0.1, 1)


def test_a_resumed_runs_wall_time_is_the_sum_of_its_segments():
    """series.csv's wall_s restarts at each resume (scaledem/study/study.py): the reports' wall time
    is the sum of each segment's last value (the last value alone, 2.5 here, understates it)."""
    from scaledem.analysis.study_run import wall_seconds
    assert wall_seconds({"wall_s": np.array([1.0, 2.0, 3.0, 0.5, 1.5, 2.5])}) == 5.5
    assert wall_seconds({"wall_s": np.array([1.0, 2.0])}) == 2.0


def test_a_bench_record_names_every_call_that_saved_runs(tmp_path):
    """bench/harness.Record: a bench extended with other arguments keeps the earlier call in
    `commands` (it used to be overwritten by the last call's, losing how the earlier runs were
    made); a call that saves nothing is not named; `command` is the latest."""
    from bench.harness import Record
    path = str(tmp_path / "b.json")
    r = Record(path, "bench/x.py", dict(variants="a"))
    r.runs["a"] = 1
    r.save()
    Record(path, "bench/x.py", dict(variants="c"))        # loads, saves nothing
    r = Record(path, "bench/x.py", dict(variants="b"))
    r.runs["b"] = 2
    r.save()
    import json
    d = json.load(open(path))
    assert d["commands"] == ["/usr/bin/python3 bench/x.py variants=a", "/usr/bin/python3 bench/x.py variants=b"], d
    # the one record format: provenance of the latest call (bench/harness.PROVENANCE)
    assert d["command"] == "/usr/bin/python3 bench/x.py variants=b" and d["runs"] == {"a": 1, "b": 2}
    assert len(d["commit"]) >= 7 and d["date"].endswith("Z") and "cores" in d["machine"], d
    assert d["command"].endswith("variants=b") and d["runs"] == {"a": 1, "b": 2}
