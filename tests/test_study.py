"""Issue 9: the shared study machinery, exercised through the smallest scene (yade_scripts/pipe.py)."""
import json
import os
import re
import sys

import numpy as np
import pytest

from conftest import REPO, run_yade

sys.path.insert(0, REPO)
from scaledem.foamio.foam_fields import read_csv, region_names  # noqa: E402

PIPE = os.path.join(REPO, "yade_scripts", "pipe.py")
SCENE = os.path.join(REPO, "yade_scripts", "scenes", "pipe.toml")


def _run(out, *args, ok=True, timeout=600):
    rc, log, _ = run_yade(PIPE, [f"scene={SCENE}", f"out={out}", *args], timeout)
    if ok:
        assert rc == 0, log[-4000:]
    return rc, log


def test_pipe_runner_is_a_configuration_of_the_machinery():
    """Issue 9: a scene runner is a configuration (at most 40 lines), not a copy of the run loop."""
    lines = open(PIPE).read().splitlines()
    assert len(lines) <= 40, len(lines)
    assert not any(re.search(r"O\.run|save_checkpoint|prepare_case|\.row\(", ln) for ln in lines)


@pytest.mark.coupled
def test_one_and_two_fluid_ranks_give_the_same_study(tmp_path):
    """The same short run with the fluid on 1 and on 2 ranks (OpenFOAM's decomposition cuts the
    pipe at mid-length, and crystals cross the cut): the pressure drop at every fluid step agrees
    to 1e-6 relative (the scene's linear solvers converge to 1e-12 absolute, 1e-11 of the
    kinematic drop; a dilute scene, so no collision amplifies round-off), and the mass ledger is
    the same exactly. Caught: a crystal crossing to another rank lost its previous velocity
    there, and the virtual-mass force kicked it (dp off by 6e-5 at the crossing)."""
    a, b = str(tmp_path / "np1"), str(tmp_path / "np2")
    _run(a, "n_procs=1")
    _run(b, "n_procs=2")
    assert os.path.isdir(os.path.join(b, "case", "processor1")), "the 2-rank run was not decomposed"
    ck = np.load(os.path.join(a, "checkpoint.npz"))
    assert ck["pos"][:, 0].max() > 1e-3, "no crystal crossed the processor cut at x = 1 mm"
    pa = read_csv(os.path.join(a, "case", "postProcessing", "pressureDrop.csv"))
    pb = read_csv(os.path.join(b, "case", "postProcessing", "pressureDrop.csv"))
    assert np.array_equal(pa["time"], pb["time"]) and len(pa["time"]) == 50
    rel = np.abs(pa["dp_Pa"] - pb["dp_Pa"]) / np.abs(pa["dp_Pa"])
    assert rel.max() < 1e-6, rel
    sa, sb = read_csv(os.path.join(a, "series.csv")), read_csv(os.path.join(b, "series.csv"))
    assert sa["injected_mass_kg"][-1] > 0
    first = int(np.argmax(sa["adhered_count"] > 0)) if (sa["adhered_count"] > 0).any() else len(sa["t"])
    for col in ("injected_mass_kg", "present_mass_kg", "removed_mass_kg", "lost_mass_kg", "n_particles"):
        assert np.array_equal(sa[col][:first + 1], sb[col][:first + 1]), col


@pytest.mark.coupled
def test_resumed_run_continues_the_uninterrupted_one(tmp_path):
    """A DTB run (fluid on 2 ranks) stopped at a checkpoint at 0.3 ms and resumed to 0.4 ms, against
    the same run without interruption (same seed). The resumed run comes back with every crystal
    (at its id), frozen deposit and contact (shear force, loading history) of the checkpoint, and
    continues the run: the first fluid step after the restart gives the same pressure drop to 1e-9
    (the fluid's fields are written with 12 digits; the virtual-mass history, the injector's random
    state and mass due, the rest windows are part of the checkpoint: without the virtual-mass
    history it was 1.4% off), the same crystals are injected (mass to round-off), and the deposits
    agree within one crystal mass per wall region (later steps diverge as collisions amplify the
    12-digit restart, so one capture may go the other way). Deposits freeze after one fluid step
    at rest here, so that the checkpoint holds frozen ones; no entrance, so that crystals stick from
    the inlet on and 0.3 ms hold deposits."""
    text = open(os.path.join(REPO, "yade_scripts", "scenes", "dtb_case_I.toml")).read()
    scene = tmp_path / "dtb.toml"
    scene.write_text(text.replace("rest_window = 5 ", "rest_window = 1 ").replace("freeze_check = 2 ", "freeze_check = 1 ")
                     .replace("entrance_length = 8.0 ", "entrance_length = 0.0 "))
    dtb = os.path.join(REPO, "yade_scripts", "dtb.py")

    def run(out, *args):
        rc, log, _ = run_yade(dtb, [f"scene={scene}", "scale=default", f"out={out}", "n_procs=2", *args], 600)
        assert rc == 0, log[-3000:]
        return log

    full, cut = str(tmp_path / "full"), str(tmp_path / "cut")
    run(full, "t_end=4e-4")
    run(cut, "t_end=3e-4")
    ck = np.load(os.path.join(cut, "checkpoint.npz"))
    assert len(ck["frozen"]) > 0 and len(ck["contact_pairs"]) > 0, "nothing to restore: the test needs both"
    log = run(cut, "t_end=4e-4", "resume=1")
    m = re.search(r"restored (\d+) crystals, (\d+) frozen, (\d+) contacts", log)
    assert m, log[-3000:]
    assert [int(x) for x in m.groups()] == [len(ck["radius"]), len(ck["frozen"]), len(ck["contact_pairs"])]
    sf, sc = read_csv(os.path.join(full, "series.csv")), read_csv(os.path.join(cut, "series.csv"))
    assert np.allclose(sc["t"], [2e-4, 3e-4, 4e-4]), sc["t"]
    pf, pc = [read_csv(os.path.join(o, "case", "postProcessing", "pressureDrop.csv")) for o in (full, cut)]
    k = int(np.argmin(np.abs(pf["time"] - 3.2e-4)))
    assert abs(pc["time"][k] - 3.2e-4) < 1e-9 and abs(pc["dp_Pa"][k] / pf["dp_Pa"][k] - 1) < 1e-9, \
        (pf["dp_Pa"][k], pc["dp_Pa"][k])
    assert sf["injected_mass_kg"][-1] == pytest.approx(sc["injected_mass_kg"][-1], rel=1e-12)
    import tomllib
    m_p = tomllib.loads(text)["crystals"]["rho"] * float(np.max(4 / 3 * np.pi * ck["radius"] ** 3))  # one crystal
    rf, rc_ = read_csv(os.path.join(full, "regions.csv")), read_csv(os.path.join(cut, "regions.csv"))
    regions = region_names(rf)
    assert sum(rf[c][-1] for c in regions) > 0, "no deposits to compare"
    for c in regions:
        # at most one crystal (a region's mass is a sum of crystal masses: compare to round-off)
        assert abs(rf[c][-1] - rc_[c][-1]) <= m_p * (1 + 1e-9), (c, rf[c][-1], rc_[c][-1])


@pytest.mark.coupled
def test_resume_with_other_fluid_ranks_is_refused(tmp_path):
    out = str(tmp_path / "n")
    _run(out, "t_end=2e-4")
    rc, log = _run(out, "t_end=3e-4", "resume=1", "n_procs=2", ok=False)
    assert rc != 0 and "was started with n_procs = 1" in log, log[-2000:]


@pytest.mark.coupled
@pytest.mark.parametrize("args,message", [
    (["scene=" + os.path.join(REPO, "yade_scripts", "scenes", "dtb_case_I.toml")], "is a 'dtb' scene, not 'pipe'"),
    (["n_procs=0"], "n_procs = 0 must be >= 1"),
    (["soften=0.5"], "soften = 0.5 is invalid"),
    (["scale=huge"], "scale 'huge' is not in the scene file"),
    (["morph=0.5"], "morph = 0.5 is invalid"),
    (["morph_spinup=-2"], "morph_spinup = -2.0 is invalid"),
    (["fluid_dt=-1e-5"], "fluid_dt = -1e-05 is invalid"),
    (["morph=3"], "morph = 3 needs [contact] model = \"capture\""),
    (["numerics.flow_hold=0.05"], "flow_hold = 0.05 is beyond the measured 0.01"),
    (["scales.default.length=10"], "[geometry.pipe] at [scales.default]: the mesh would have"),
])
def test_bad_study_arguments_are_named(tmp_path, args, message):
    rc, log, _ = run_yade(PIPE, [f"scene={SCENE}", f"out={tmp_path / 'o'}"] + args, 120)
    assert rc != 0 and message in log, log[-2000:]


@pytest.mark.coupled
def test_realizable_ke_study_starts_from_the_precursor_and_resumes(tmp_path):
    """[flow] model = realizableKE through the study machinery: the precursor's developed k,
    epsilon and nut become the initial fields (not the template's uniform inlet values), the
    checkpoint's fluid folder holds them, and the run resumes from it."""
    text = open(SCENE).read()
    assert 'model = "laminar"' in text and "precursor = 0.0 " in text
    scene = tmp_path / "ke.toml"
    scene.write_text(text.replace('model = "laminar"', 'model = "realizableKE"\nturbulence_intensity = 0.05\n'
                                  'turbulence_length = 3.5e-5').replace("precursor = 0.0 ", "precursor = 1e-4 "))
    out = str(tmp_path / "ke")
    for args in (["t_end=2e-4"], ["t_end=3e-4", "resume=1"]):
        rc, log, _ = run_yade(PIPE, [f"scene={scene}", f"out={out}", *args], 300)
        assert rc == 0, log[-3000:]
    for f in ("k", "epsilon", "nut"):
        assert "nonuniform" in open(os.path.join(out, "case", "0", f)).read(), f"0/{f} is not the precursor's field"
        assert os.path.exists(os.path.join(out, "case", "0.0002", f)), f
    s = read_csv(os.path.join(out, "series.csv"))
    assert np.allclose(s["t"], [1e-4, 2e-4, 3e-4]), s["t"]


def test_limits_refuse_what_was_not_measured_and_cite_their_source():
    """scaledem/study/limits.py, the one table of limits: each constant is the number its bench
    measured (read back from the JSON, so neither can drift), the DTB's Stokes relaxation time is
    rho_p d^2 / (18 mu) = 4.56e-4 s (case I: 2795 kg/m3, 25 um, 2.13e-4 Pa s), and a fluid step
    beyond the held drag's measured edge (1 relaxation time; it diverged at 2) is refused naming
    fluid_dt, the drag coupling and the bench, while the relaxed drag takes it (its edge: 10)."""
    import json
    from scaledem.study import limits, scene_file
    dr = json.load(open(os.path.join(REPO, "bench", "drag_relaxation.json")))
    assert limits.HELD_INTERVAL_OVER_TAU == dr["largest_interval_held_over_tau"]
    assert limits.RELAXED_INTERVAL_OVER_TAU == dr["largest_interval_relaxed_over_tau"]
    # the held variants ("fluid_dt:flight_safety"; a third field solves the flow: the held flow's own error)
    ve = {k: v for k, v in json.load(open(os.path.join(REPO, "bench", "valve_exchange.json")))["runs"].items() if k.count(":") == 1}
    within = [v["fluid_dt_over_tau"] for v in ve.values() if v.get("completed") and v["within_criterion"]]
    assert round(max(within), 1) == limits.RELAXED_INTERVAL_MAX[("ssv", "laminar")], within
    assert not any(v["fluid_dt_over_tau"] <= limits.RELAXED_INTERVAL_MAX[("ssv", "laminar")] for v in ve.values()
                   if v.get("completed") and not v["within_criterion"])
    assert dr["runs"]["held 2"]["diverged"] and not dr["runs"]["relaxed 10"]["diverged"]
    assert limits.RELAXED_PARTICLE_COURANT >= dr["runs"]["relaxed 30"]["particle_courant"] - 0.05
    fh = json.load(open(os.path.join(REPO, "bench", "flow_hold.json")))["held"]
    assert fh[f"{limits.FLOW_HOLD_MAX:g}"]["max_dp_difference"] < 0.02 < fh["0.02"]["max_dp_difference"]
    mf = os.path.join(REPO, "bench", "morph_factor.json")
    for kind, m in limits.MORPH_MAX.items():
        assert m <= json.load(open(mf))["summary"]["morph_limit_within_budget"], (kind, m)
    S = scene_file.load(os.path.join(REPO, "yade_scripts", "scenes", "dtb_case_I.toml"))
    tau = limits.relaxation_time(S)
    assert tau == pytest.approx(2795 * 25e-6 ** 2 / (18 * 2.13e-4), rel=1e-12) and tau == pytest.approx(4.56e-4, rel=2e-3)
    R = dict(scene_file.scale(S, "default"))
    limits.check("dtb", S, R, S["numerics"], 0.85, 8e-5)   # make dtb's own settings pass
    R["fluid_dt"] = 1.5 * tau
    with pytest.raises(limits.LimitError, match=r"fluid_dt = .* 1\.5 crystal relaxation times.*\"held\" for 'pipe' scenes is 1 .*drag_relaxation"):
        limits.check("pipe", S, R, S["numerics"], 0.85, 8e-5)
    # the DTB's own edge (bench/stability_map.json): 2e-5 s within the budget's resolution, 4e-5 s resolved beyond it
    sm = json.load(open(os.path.join(REPO, "bench", "stability_map.json")))["summary"]["fluid_dt"]["rows"]
    row = {r["value"]: r for r in sm}
    assert limits.HELD_INTERVAL_MAX_S["dtb"] == 2e-5 and row[2e-5]["error"] < row[2e-5]["resolution"]
    assert row[4e-5]["error"] - row[4e-5]["resolution"] > 0.1   # beyond the 10% budget by more than its resolution
    with pytest.raises(limits.LimitError, match=r"fluid_dt = 4e-05 s is beyond the 2e-05 s.*'dtb'.*stability_map"):
        limits.check("dtb", S, dict(R, fluid_dt=4e-5), S["numerics"], 0.85, 8e-5)
    S["forces"]["drag_coupling"] = "relaxed"
    limits.check("dtb", S, R, S["numerics"], 0.85, 2e-3)   # particle Courant 2 x 0.85 x 6.8e-4 / 2e-3 = 0.58
    with pytest.raises(limits.LimitError, match=r"particle Courant number of 1\.16.*0\.8"):
        limits.check("dtb", S, R, S["numerics"], 0.85, 1e-3)
    fc = json.load(open(os.path.join(REPO, "bench", "fluid_courant.json")))
    assert limits.FLUID_COURANT_MAX == round(fc["largest_stable_courant"], 1) < fc["smallest_unstable_courant"]
    S["forces"]["drag_coupling"] = "held"
    R["fluid_dt"] = 0.9 * tau   # within the held drag's edge, but 2 x 0.85 x 4.1e-4 / 8e-5 = 8.7 fluid Courant
    with pytest.raises(limits.LimitError, match=r"fluid Courant number of 8\.7.*3\.2.*fluid_courant"):
        limits.check("pipe", S, R, S["numerics"], 0.85, 8e-5)


@pytest.mark.coupled
def test_fuzzed_scene_files_end_in_a_dry_run_or_a_named_refusal(tmp_path, report):
    """Issue 17, item 4: 500 mutated scene files (tests/scene_fuzz.py, seed 1) through the loader and a
    dry run (scene built, 10 DEM steps, no fluid): each ends in a dry run that passes its checks or a
    refusal naming the file and section, never a traceback or a hang, in at most 60 s. A mutation
    that still makes a valid scene (a mild one, 40% of the cases) must reach the dry run often enough
    to exercise it. Found when it was written: a wall range of 0 divided by zero in the softening
    limit, a list as the scene kind, a huge freeze_check, a port across the sector's seam, a length
    that would have built a mesh of 1e8 cells."""
    rc, log, _ = run_yade(os.path.join(REPO, "tests", "scene_fuzz.py"), ["cases=500", "seed=1", f"out={tmp_path}"], 600)
    assert rc == 0, log[-3000:]
    with open(tmp_path / "fuzz.json") as fh:
        d = json.load(fh)
    report(f"{d['cases']} cases in {d['wall_s']:.1f} s: " + ", ".join(f"{k} {v}" for k, v in sorted(d["counts"].items()))
           + "; per scene " + "; ".join(f"{n} {c}" for n, c in sorted(d["per_scene"].items())))
    assert d["cases"] == 500 and not d["failures"], d["failures"][:3]
    assert d["counts"].get("ran", 0) >= 100 and d["counts"].get("refused", 0) >= 100, d["counts"]
    assert d["wall_s"] <= 60, d["slowest"]
