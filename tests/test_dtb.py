"""Issue 5: the DTB study machinery (a short coupled run of the real scene, resume, report)."""
import math
import os
import subprocess
import sys

import numpy as np
import pytest

from conftest import REPO, run_yade

sys.path.insert(0, REPO)
from scaledem.foamio.foam_fields import read_csv  # noqa: E402
from scaledem.coupling.deposit_file import read_deposit_file  # noqa: E402

SCENE = os.path.join(REPO, "yade_scripts", "scenes", "dtb_case_I.toml")


def _run(out, t_end, resume=False):
    rc, log, _ = run_yade(os.path.join(REPO, "yade_scripts", "dtb.py"),
                          [f"scene={SCENE}", "scale=default", f"out={out}", f"t_end={t_end}", f"resume={int(resume)}"], 900)
    assert rc == 0, log[-4000:]
    return read_csv(os.path.join(out, "series.csv"))


@pytest.mark.coupled
def test_dtb_smoke_run_balances_its_ledger_and_resumes(tmp_path):
    out = str(tmp_path / "dtb")
    s1 = _run(out, 4e-4)
    assert len(s1["t"]) == 2 and s1["injected_mass_kg"][-1] > 0
    # every crystal injected is present, removed at the outlet or lost (with a reason)
    bal = s1["injected_mass_kg"] - s1["present_mass_kg"] - s1["removed_mass_kg"] - s1["lost_mass_kg"]
    assert np.abs(bal).max() < 1e-12 * s1["injected_mass_kg"][-1] + 1e-30, bal
    assert os.listdir(os.path.join(out, "vtk")), "no particle VTK written"
    # resume to twice the time: rows continue, none lost or repeated, the ledger still balances
    s2 = _run(out, 8e-4, resume=True)
    assert np.allclose(s2["t"], [2e-4, 4e-4, 6e-4, 8e-4]), s2["t"]
    assert np.allclose(s2["injected_mass_kg"][:2], s1["injected_mass_kg"])
    bal = s2["injected_mass_kg"] - s2["present_mass_kg"] - s2["removed_mass_kg"] - s2["lost_mass_kg"]
    assert np.abs(bal).max() < 1e-12 * s2["injected_mass_kg"][-1], bal
    dp = read_csv(os.path.join(out, "case", "postProcessing", "pressureDrop.csv"))
    assert np.all(np.diff(dp["time"]) > 0), "pressureDrop.csv has repeated or reversed times after the resume"
    # the report runs on what was written
    p = subprocess.run(["/usr/bin/python3", os.path.join(REPO, "postproc", "dtb_report.py"), out],
                       stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True, timeout=300)
    assert p.returncode == 0, p.stdout[-3000:]
    for f in ("report.md", "pressure.png", "adhered_mass.png", "hotspots.png"):
        assert os.path.getsize(os.path.join(out, f)) > 0, f
    # the mass budget reads the tube from the walls. The section is the O-grid's regular polygon of
    # N = 4 n_core sides with the circle's area pi R^2, so its perimeter is 2 R sqrt(pi N tan(pi/N))
    # and R_eff = 2 V / A_wall = R sqrt(pi / (N tan(pi/N))) (1.15% below R for N = 12); by Pappus
    # the coil's wall area is that perimeter times L. To 1e-3: flat facets on the helix. And the
    # regions' deposits add up to the adhered mass.
    import json
    import tomllib
    b = json.load(open(os.path.join(out, "report.json")))["budget"]
    g = tomllib.loads(open(SCENE).read())["geometry"]["coil"]
    R, N = g["inner_diameter"] / 2, 4 * g["n_core"]
    L = json.load(open(os.path.join(out, "run.json")))["simulated_length_m"]
    assert abs(b["tube_radius_m"] / (R * np.sqrt(np.pi / (N * np.tan(np.pi / N)))) - 1) < 1e-3, b["tube_radius_m"]
    assert abs(b["wall_area_m2"] / (2 * R * np.sqrt(np.pi * N * np.tan(np.pi / N)) * L) - 1) < 1e-3, b["wall_area_m2"]
    assert abs(sum(r["mass_kg"] for r in b["regions"].values()) - s2["adhered_mass_kg"][-1]) <= 1e-12 * s2["injected_mass_kg"][-1]
    text = open(os.path.join(out, "report.md")).read()
    assert "## Mass budget" in text and "**Not calibrated**" in text   # the scene has no [calibrated] entries


@pytest.mark.coupled
def test_dtb_refuses_a_bad_scene_with_its_name(tmp_path):
    bad = tmp_path / "bad.toml"
    bad.write_text(open(SCENE).read().replace("d = 25e-6", "d = -25e-6", 1))
    rc, log, _ = run_yade(os.path.join(REPO, "yade_scripts", "dtb.py"), [f"scene={bad}", f"out={tmp_path / 'o'}"], 120)
    assert rc != 0 and "[crystals] d must be > 0" in log, log[-2000:]


@pytest.mark.coupled
def test_dtb_resume_without_a_checkpoint_says_so(tmp_path):
    rc, log, _ = run_yade(os.path.join(REPO, "yade_scripts", "dtb.py"),
                          [f"scene={SCENE}", f"out={tmp_path / 'none'}", "resume=1"], 120)
    assert rc != 0 and "no checkpoint" in log, log[-2000:]


@pytest.mark.coupled
def test_dtb_with_the_capture_model_balances_resumes_and_keeps_its_deposits(tmp_path):
    """The DTB scene with [contact] model = "capture" (mu_r = 0.1, the crystal rate unscaled, where
    capture is valid): the ledger balances exactly, every adhered crystal is a non-dynamic deposit,
    no two crystals overlap (a capture lands a crystal on the deposit in its way, never through
    it: without the swept landing 600-840 pairs overlapped in 4 ms, bench/capture_vs_full.json),
    the roll after landing is the full law's (rollTime measured, linear in v_t within 10%: at the
    DTB's near-wall 0.5 m/s that is 2 um of an 18 um roll, below the 2.5 um landing grid),
    and a resume (1 -> 2 ms) brings back the
    deposits (non-dynamic) and the agglomerates in flight (same members), so no deposit moves or
    is counted twice: the captured count only grows, and the adhered mass at 0.4 ms is unchanged."""
    import json
    out = str(tmp_path / "cap")
    args = [f"scene={SCENE}", "scale=default", f"out={out}", "contact.model=capture", "contact.mu_r=0.1", "injection=1"]
    rc, log, _ = run_yade(os.path.join(REPO, "yade_scripts", "dtb.py"), args + ["t_end=1e-3"], 600)
    assert rc == 0, log[-4000:]
    s1 = read_csv(os.path.join(out, "series.csv"))
    r1 = json.load(open(os.path.join(out, "run.json")))
    cap1 = r1["capture"]
    assert cap1["captured"] > 0 and r1["dem_steps_per_fluid_step"] < 50, cap1
    arr = np.load(os.path.join(out, "checkpoint.npz"))
    assert len(arr["static"]) >= s1["adhered_count"][-1] > 0, (len(arr["static"]), s1["adhered_count"][-1])
    groups1 = sorted(np.bincount(arr["group_number"]).tolist()) if len(arr["group_number"]) else []
    from scipy.spatial import cKDTree
    pos, rad = arr["pos"], arr["radius"]
    pairs = cKDTree(pos).query_pairs(2 * rad.max(), output_type="ndarray")
    gaps = np.linalg.norm(pos[pairs[:, 0]] - pos[pairs[:, 1]], axis=1) - rad[pairs[:, 0]] - rad[pairs[:, 1]]
    assert len(gaps) and gaps.min() > -1e-9 * rad.max(), np.sort(gaps)[:5]
    # and every deposit crystal inside the wall: within 2% of r, what the kink between the coil's
    # facet rings (2e-3 rad per 0.1 mm) moves a facet's plane over a crystal's landing (before the
    # landing took the planes of the wall elements near it, oriented from the crystal's side in
    # flight, crystals were pushed through a polygon's corner: 3 of 72 outside the wall at 1 ms)
    from scaledem.geometry.coil import coil
    from scaledem.study import scene_file
    from scaledem.study.captured_deposit import WallDistance
    S = scene_file.load(SCENE)
    tube = coil(S["geometry"]["coil"], scene_file.flow_rate(S), length=r1["simulated_length_m"])
    wall = WallDistance(tube.wall_triangles()[0])
    dist = np.array([wall(pos[k:k + 1], rad[k])[0] / rad[k] for k in arr["static"]])
    assert dist.min() > 0.98, np.sort(dist)[:5]
    # nothing is captured in the entrance, where crystals appear (a landing onto a deposit crystal
    # just past it moves a crystal by at most the particle range): without it the injection slab
    # collects captures at birth, and the pile grown there stopped the injection in a 30 ms run
    axial = (pos[arr["static"]] - tube.inlet.point) @ tube.inlet.normal
    L_e = S["numerics"]["entrance_length"] * S["crystals"]["d"]
    assert axial.min() > L_e - S["crystals"]["d"], (np.sort(axial)[:5], L_e)
    assert cap1["roll_time_s"] > 0 and cap1["roll_time_linearity"] < 0.1 and cap1["settled"] > 0, cap1
    rc, log, _ = run_yade(os.path.join(REPO, "yade_scripts", "dtb.py"), args + ["t_end=2e-3", "resume=1"], 600)
    assert rc == 0, log[-4000:]
    s2 = read_csv(os.path.join(out, "series.csv"))
    bal = s2["injected_mass_kg"] - s2["present_mass_kg"] - s2["removed_mass_kg"] - s2["lost_mass_kg"]
    assert np.abs(bal).max() < 1e-12 * s2["injected_mass_kg"][-1], bal
    n1 = len(s1["t"])
    assert np.allclose(s2["adhered_mass_kg"][:n1], s1["adhered_mass_kg"]) and np.all(np.diff(s2["adhered_mass_kg"]) >= 0)
    r2 = json.load(open(os.path.join(out, "run.json")))["capture"]
    assert r2["captured"] >= cap1["captured"] and r2["captured"] == sum(int(k) * v for k, v in r2["captured_sizes"].items()), r2
    assert groups1 == sorted(len(g) for g in json.load(open(os.path.join(out, "run.json")))["capture"]["resumed_groups"]), groups1


@pytest.mark.coupled
def test_dtb_refuses_the_capture_model_where_it_is_not_valid(tmp_path):
    """Without rolling resistance a held crystal rolls with the flow, which capture cannot do:
    refused before the run, naming the moment margin and mu_r."""
    rc, log, _ = run_yade(os.path.join(REPO, "yade_scripts", "dtb.py"),
                          [f"scene={SCENE}", f"out={tmp_path / 'o'}", "contact.model=capture", "contact.mu_r=0"], 120)
    assert rc != 0 and "moment margin" in log and "mu_r" in log, log[-2000:]


@pytest.mark.coupled
def test_dtb_with_the_edges_model_rolls_crystals_on_the_walls_shear_and_resumes(tmp_path):
    """[contact] sticking = "edges" in the study (f_adh 200, mu_r 0.2, where the clean coil's wall
    shear of about 4 U / R = 1.4e4 1/s beats the rolling limit on most of the wall): the study gives
    every wall element its shear (wall_shear.npz, one vector per facet of walls.npz), the critical
    shear in run.json is mu_r F_adh / (10 pi mu a^2) from the scene's numbers (to 1e-9), crystals
    roll and bounce, and a resume (1 -> 2 ms) reads the same shear back (its case's latest fields
    are no longer the clean flow), its counters continuing and the ledger balanced."""
    import json
    out = str(tmp_path / "edges")
    args = [f"scene={SCENE}", "scale=default", f"out={out}", "contact.model=capture", "contact.mu_r=0.2", "injection=1",
            "contact.sticking=edges", "crystals.f_adh=200", "deposit.model=wallLayer", "deposit.surface=held"]
    rc, log, _ = run_yade(os.path.join(REPO, "yade_scripts", "dtb.py"), args + ["t_end=1e-3"], 600)
    assert rc == 0, log[-4000:]
    r1 = json.load(open(os.path.join(out, "run.json")))
    S, c1 = r1["scene_data"], r1["capture"]
    a = S["crystals"]["d"] / 2
    F = S["crystals"]["f_adh"] * 9.81 * S["crystals"]["rho"] * 4 / 3 * math.pi * a ** 3
    G_c = 0.2 * F / (10 * math.pi * S["fluid"]["mu"] * a * a)
    assert abs(c1["sticking"]["critical_shear_1_s"] / G_c - 1) < 1e-9, (c1["sticking"], G_c)
    G = np.load(os.path.join(out, "wall_shear.npz"))["shear"]
    assert G.shape == (len(np.load(os.path.join(out, "walls.npz"))["triangles"]), 3)
    U = r1["mean_velocity"]
    R = S["geometry"]["coil"]["inner_diameter"] / 2
    assert 0.5 < np.median(np.linalg.norm(G, axis=1)) / (4 * U / R) < 2, np.median(np.linalg.norm(G, axis=1))
    assert c1["sticking"]["rolling_wall_area_fraction"] > 0.5 and c1["roll_starts"] > 0, c1
    rc, log, _ = run_yade(os.path.join(REPO, "yade_scripts", "dtb.py"), args + ["t_end=2e-3", "resume=1"], 600)
    assert rc == 0, log[-4000:]
    c2 = json.load(open(os.path.join(out, "run.json")))["capture"]
    assert np.array_equal(np.load(os.path.join(out, "wall_shear.npz"))["shear"], G)
    assert c2["sticking"] == c1["sticking"], (c2["sticking"], c1["sticking"])
    assert c2["roll_starts"] >= c1["roll_starts"] and c2["bounces"] >= c1["bounces"] and c2["captured"] > c1["captured"], (c1, c2)
    s = read_csv(os.path.join(out, "series.csv"))
    bal = (s["injected_mass_kg"] + s["added_mass_kg"] - s["present_mass_kg"] - s["removed_mass_kg"] - s["lost_mass_kg"]
           - s["archived_mass_kg"])
    assert np.abs(bal).max() < 1e-12 * s["injected_mass_kg"][-1], bal


@pytest.mark.coupled
@pytest.mark.parametrize("surface", ["bodies", "held"])
def test_dtb_with_the_deposit_as_a_wall_layer_balances_and_resumes(surface, tmp_path):
    """[deposit] model = "wallLayer" (capture model), with the surface crystals as bodies or held
    out of YADE by CaptureEngine: every deposit crystal is written to the
    fluid's constant/depositCrystals (as many as the adhered count, each inside the mesh, so the
    solver's wall layer holds them all), the ledger balances with the crystals taken out of YADE
    (injected = present + removed + lost + archived, to round-off), and a resume (1 -> 2 ms)
    writes the same deposit back before its first exchange: the file's crystals at 1 ms are all
    in it again at 2 ms, and the adhered mass never falls. The resumed run is timed (timing=1):
    engines.csv splits each output interval's wall clock into YADE's engines and the study's
    outputs, so the parts add up to the interval (from 80%: a few calls between engines are not
    timed; a double count or a cumulative column would pass 100%). With the full law a held
    surface is refused, naming both keys (CaptureEngine holds it). Held: no deposit crystal is left a YADE body after an output, and
    crystals in flight still meet the held ones: no two deposit crystals overlap (beyond 1e-9 r;
    a crystal that flew into a held sphere unseen and was captured there would)."""
    import json
    out = str(tmp_path / "wl")
    args = [f"scene={SCENE}", "scale=default", f"out={out}", "contact.model=capture", "contact.mu_r=0.1", "injection=1",
            "deposit.model=wallLayer", f"deposit.surface={surface}"]
    rc, log, _ = run_yade(os.path.join(REPO, "yade_scripts", "dtb.py"), args + ["t_end=1e-3"], 600)
    assert rc == 0, log[-4000:]
    dep = os.path.join(out, "case", "constant", "depositCrystals")

    def crystals():
        n, rows = read_deposit_file(dep)
        return {tuple(round(float(v), 12) for v in line.split()[1:]) for line in rows}, n
    s1 = read_csv(os.path.join(out, "series.csv"))
    c1, n1 = crystals()
    assert n1 == s1["adhered_count"][-1] > 0 and len(c1) == n1, (n1, s1["adhered_count"][-1])
    rc, log, _ = run_yade(os.path.join(REPO, "yade_scripts", "dtb.py"), args + ["t_end=2e-3", "resume=1", "timing=1"], 600)
    assert rc == 0, log[-4000:]
    s2 = read_csv(os.path.join(out, "series.csv"))
    e = read_csv(os.path.join(out, "engines.csv"))
    assert np.allclose(e["t"], s2["t"][s2["t"] > 1e-3 + 1e-12]), (e["t"], s2["t"])
    parts = sum(e[k] for k in e if k.endswith("_s") and k != "wall_s")
    assert {"collider_s", "newton_s", "capture_s", "FoamCoupling_s", "outputs_s"} <= set(e), sorted(e)
    assert np.all(parts >= 0.8 * e["wall_s"]) and np.all(parts <= 1.02 * e["wall_s"] + 1e-3), (parts, e["wall_s"])
    bal = (s2["injected_mass_kg"] + s2["added_mass_kg"] - s2["present_mass_kg"] - s2["removed_mass_kg"] - s2["lost_mass_kg"]
           - s2["archived_mass_kg"])
    assert np.abs(bal).max() < 1e-12 * s2["injected_mass_kg"][-1], bal
    assert np.all(np.diff(s2["adhered_mass_kg"]) >= 0)
    c2, n2 = crystals()
    assert c1 <= c2 and n2 == s2["adhered_count"][-1], (len(c1 - c2), n2)
    from scipy.spatial import cKDTree
    a = np.loadtxt(dep, skiprows=1, ndmin=2)[:, 1:]   # unrounded
    pos, rad = a[:, :3], a[:, 3] / 2
    pairs = cKDTree(pos).query_pairs(2 * rad.max() * (1 + 1e-6), output_type="ndarray")
    gaps = np.linalg.norm(pos[pairs[:, 0]] - pos[pairs[:, 1]], axis=1) - rad[pairs[:, 0]] - rad[pairs[:, 1]]
    assert len(gaps) and gaps.min() > -1e-9 * rad.max(), np.sort(gaps)[:5]
    # the solver's layer holds exactly the crystals it last read (held: appended to the file and
    # read on from where it stopped, PROTOCOL.md §7; a line skipped or read twice would show)
    import re
    flog = open(os.path.join(out, "case", "log.scalePimpleFoam")).read()
    n_read = [int(m) for m in re.findall(r"^deposit crystals: (\d+)", flog, re.M)]
    v_layer = [float(m) for m in re.findall(r"^deposit wallLayer: crystal volume (\S+) m3", flog, re.M)]
    assert len(n_read) == len(v_layer) > 2 and n_read[-1] > 0, (len(n_read), len(v_layer))
    if surface == "held":   # the file only grows: what the solver last read is its first n_read lines
        v_file = math.pi / 6 * float((a[:n_read[-1], 3] ** 3).sum())
        assert abs(v_layer[-1] - v_file) < 2e-5 * v_file, (v_layer[-1], v_file, n_read[-1])   # Info's 6 digits
        assert "added)" in flog, "the held deposit's file was never read incrementally"
    ck = np.load(os.path.join(out, "checkpoint.npz"))
    if surface == "held":
        assert len(ck["static"]) == 0 and len(ck["archived_ids"]) == n2, (len(ck["static"]), len(ck["archived_ids"]), n2)
    assert "ERROR" not in log and "not found in fluid domain" not in log, log[-3000:]
    run = json.load(open(os.path.join(out, "run.json")))
    assert run["capture"]["validity"]["measured"]["held_forces"] == "a priori", run["capture"]["validity"]
    rc, log, _ = run_yade(os.path.join(REPO, "yade_scripts", "dtb.py"),
                          [f"scene={SCENE}", f"out={tmp_path / 'full'}", "deposit.model=wallLayer", "deposit.surface=held"], 120)
    assert rc != 0 and "[deposit] surface" in log and "[contact] model" in log, log[-2000:]


@pytest.mark.coupled
def test_dtb_full_law_with_a_wall_layer_adds_M_crystals_per_rest_and_resumes(tmp_path):
    """The full law with [deposit] model = "wallLayer" (scaledem/study/rested_deposit.py) and the
    morphological factor M = 4 (beyond the DTB's measured limit: beyond_limits=1): every crystal the
    tracker freezes at rest joins the fluid's layer with M - 1 copies (at f_adh 1000 none thaws in
    3 ms with or without the thaw rule, so this does not test that it is switched off), so constant/depositCrystals holds exactly M lines per frozen crystal, the
    ledger's added mass is (M - 1) x the frozen mass, injected + added = present + removed + lost +
    archived to round-off, the adhered mass counts the copies and regions.csv adds up to it. Each
    copy touches its region's wall (its centre one radius inside its facet) and the copies of a
    crystal are spread over its region, not stacked (their spread along the axis is more than 10 d
    in a 0.5 mm segment). The solver's layer holds every line it read (its volume). A resume (2 ->
    3 ms; crystals begin to freeze at about 1.4 ms) writes the same layer back first: the file at 2 ms
    is the start of the file at 3 ms."""
    out = str(tmp_path / "rest")
    M = 4
    args = [f"scene={SCENE}", "scale=default", f"out={out}", "soften=1000", "crystals.f_adh=1000", "injection=1",
            "deposit.model=wallLayer", f"morph={M}", "beyond_limits=1"]
    rc, log, _ = run_yade(os.path.join(REPO, "yade_scripts", "dtb.py"), args + ["t_end=2e-3"], 600)
    assert rc == 0, log[-4000:]
    dep = os.path.join(out, "case", "constant", "depositCrystals")
    before = open(dep).read().split("\n")[1:]
    rc, log, _ = run_yade(os.path.join(REPO, "yade_scripts", "dtb.py"), args + ["t_end=3e-3", "resume=1"], 600)
    assert rc == 0, log[-4000:]
    s = read_csv(os.path.join(out, "series.csv"))
    n_frozen = s["n_frozen"]
    assert n_frozen[-1] >= 5 and np.all(np.diff(n_frozen) >= 0), n_frozen
    m = 2795.0 * math.pi / 6 * 25e-6 ** 3   # a crystal's mass [kg]
    assert abs(s["added_mass_kg"][-1] - (M - 1) * n_frozen[-1] * m) < 1e-9 * s["added_mass_kg"][-1], (s["added_mass_kg"][-1], n_frozen[-1])
    bal = (s["injected_mass_kg"] + s["added_mass_kg"] - s["present_mass_kg"] - s["removed_mass_kg"] - s["lost_mass_kg"]
           - s["archived_mass_kg"])
    assert np.abs(bal).max() < 1e-12 * s["injected_mass_kg"][-1], bal
    g = read_csv(os.path.join(out, "regions.csv"))
    total = sum(g[k][-1] for k in g if k not in ("t", "t_dep"))
    assert abs(total - s["adhered_mass_kg"][-1]) < 1e-9 * total and s["adhered_mass_kg"][-1] >= M * n_frozen[-1] * m * (1 - 1e-9)
    after = open(dep).read().split("\n")[1:]
    n, rows = read_deposit_file(dep)
    assert n == M * n_frozen[-1] and after[:len(before) - 1] == before[:-1], (n, n_frozen[-1], len(before))
    a = np.array([[float(v) for v in r.split()] for r in rows])
    copies = a[a[:, 0] >= 2e9]
    assert len(copies) == (M - 1) * n_frozen[-1]
    from scaledem.study.captured_deposit import WallDistance
    tris = np.load(os.path.join(out, "walls.npz"))["triangles"]
    gap = WallDistance(tris)(copies[:, 1:4], 12.5e-6)
    # one radius inside its own facet: to round-off at its nearest wall, or, by a corner of the 12-gon,
    # cos 30 deg r from the neighbouring facet
    assert np.all(gap <= 12.5e-6 * (1 + 1e-9)) and np.all(gap >= 12.5e-6 * math.cos(math.pi / 6) * (1 - 1e-6)), (gap.min(), gap.max())
    assert np.median(np.abs(gap - 12.5e-6)) < 1e-9 * 12.5e-6
    blocks = a.reshape(-1, M, 5)   # each crystal's line, then its copies'
    assert np.all(blocks[:, 0, 0] < 2e9) and np.all(blocks[:, 1:, 0] >= 2e9)
    far = np.linalg.norm(blocks[:, 1:, 1:4] - blocks[:, :1, 1:4], axis=2).max(axis=1)
    assert np.median(far) > 4 * 25e-6, np.sort(far)[:5]   # spread over the region: a stack would be 0
    import re
    flog = open(os.path.join(out, "case", "log.scalePimpleFoam")).read()
    v_layer = [float(x) for x in re.findall(r"^deposit wallLayer: crystal volume (\S+) m3", flog, re.M)]
    n_read = [int(x) for x in re.findall(r"^deposit crystals: (\d+)", flog, re.M)]
    # the file only grows: what the solver last read (the last output's lines come after its last step) is its start
    v_file = math.pi / 6 * float((a[:n_read[-1], 4] ** 3).sum())
    assert v_layer and n_read[-1] > 0 and abs(v_layer[-1] - v_file) < 2e-5 * v_file, (v_layer[-1:], v_file, n_read[-1])


def _calibration_scene(tmp_path):
    """Case I with the capture model and a [calibration] of the wall range on a short scale: 2 ms of
    the 5 mm piece after a 3 ms precursor (about 8 s per run)."""
    import re
    text = open(SCENE).read()
    text = re.sub(r"\n\[calibration\].*?\n(?=# Run scales)", """
[calibration]
parameter = "contact.range_pw"
values = [90e-6, 180e-6]
seeds = [1, 2, 3]
scale = "tiny"
fixed = ["contact.mu_r=0.1", "numerics.precursor=3e-3"]
""", text, flags=re.S)
    text = text.replace('model = "full"  ', 'model = "capture"  ', 1) + """
[scales.tiny]
length = 5e-3
t_end = 2e-3
soften = 1.0
injection = 1.0
freeze = 1
fluid_dt = 2e-5
output_dt = 1e-4
vtk_dt = 2e-3
checkpoint_dt = 1e-3
"""
    path = tmp_path / "scene.toml"
    path.write_text(text)
    return str(path)


@pytest.mark.coupled
def test_calibration_recovers_a_wall_range_from_a_synthetic_target(tmp_path):
    """make dtb-calibrate's procedure (yade_scripts/dtb_calibrate.py) on a short capture-model scene: a
    target B is made with the wall range at 120 um (3 seeds), then the wall range is calibrated on a
    profile at 90 and 180 um (over which the 2 ms dp slope, read as B, rises about 4x). The recovered
    value lies between them, its 95% interval (from the seeds' spread carried through the profile)
    holds 120 um, and the check at it meets the target within the two seed sets' 95% intervals. A
    calibration that did not pass the parameter to the runs (a flat profile: refused), read B
    against another A than the run's own, or inverted the profile's interpolation would miss it.
    The scene is not written where the check is outside the tolerance; rerunning resumes (no new run)."""
    import json
    from scaledem.analysis.calibrate import interval95
    from yade_scripts import dtb_calibrate
    from scaledem.study import scene_file
    scene = _calibration_scene(tmp_path)
    S = scene_file.load(scene)
    P = dict(dtb_calibrate.ARGS, S=S, scene=scene)
    made = [dtb_calibrate.evaluate(P, S["calibration"], str(tmp_path / "target" / f"seed{s}"), 120e-6, s) for s in (1, 2, 3)]
    assert all(r["reading"] == "late rate" for r in made), made
    target, t_half = interval95([r["B"] for r in made])
    cal = [sys.executable, os.path.join(REPO, "yade_scripts", "dtb_calibrate.py"), f"scene={scene}"]
    env = dict(os.environ, PYTHONPATH="")
    p = subprocess.run(cal + [f"out={tmp_path / 'cal'}", f"target={target!r}", "tolerance=0.01"], capture_output=True, text=True,
                       env=env, timeout=900)
    assert p.returncode == 0, p.stdout[-3000:] + p.stderr[-3000:]
    rec = json.load(open(tmp_path / "cal" / "calibration.json"))
    res = rec["result"]
    assert res["found"], res
    lo, hi = res["interval95"]
    assert 90e-6 < res["value"] < 180e-6 and (lo or 0) <= 120e-6 <= (hi or 1), (res, rec["profile"])
    assert abs(res["check_B"] - target) <= res["check_half95"] + t_half, (res, target, t_half)
    mean90, mean180 = rec["profile"]["9e-05"]["mean"], rec["profile"]["0.00018"]["mean"]
    assert mean180 > 2 * mean90 > 0, rec["profile"]   # the parameter reaches the runs
    assert "written_to" not in res or res["within_tolerance"]
    assert os.path.exists(tmp_path / "cal" / "report.md") and os.path.exists(tmp_path / "cal" / "profile.png")
    n = len(rec["evaluations"])
    p = subprocess.run(cal + [f"out={tmp_path / 'cal'}", f"target={target!r}", "tolerance=0.01"], capture_output=True, text=True,
                       env=env, timeout=300)
    assert p.returncode == 0 and "seed 1\n" not in p.stdout and len(json.load(open(tmp_path / "cal" / "calibration.json"))["evaluations"]) == n


def test_a_calibrated_scene_loads_and_names_its_calibration(tmp_path):
    """scene_file.write_calibrated: the calibrated entry and the fixed ones get their values and a
    comment naming the calibration, [calibrated] lists them, the file loads (validated) with the
    rest unchanged, a second calibration adds to the list, make dtb's report names them (a scene
    without any is "Not calibrated"), and a calibrated key that is no scene entry is refused naming it."""
    import shutil
    from scaledem.study import scene_file
    path = str(tmp_path / "dtb.toml")
    shutil.copy(SCENE, path)
    before = scene_file.load(path)
    note = "make dtb-calibrate 2026-12-24: B = 1.04e-3 +- 5e-5 against 1.05e-3"
    scene_file.write_calibrated(path, {"contact.range_pw": 5e-6, "crystals.f_adh": 312.5}, note)
    S = scene_file.load(path)
    assert S["crystals"]["f_adh"] == 312.5 and S["contact"]["range_pw"] == 5e-6
    assert S["calibrated"] == {"contact.range_pw": note, "crystals.f_adh": note}
    assert "f_adh = 312.5   # calibrated: make dtb-calibrate" in open(path).read()
    for sec in ("fluid", "geometry", "scales", "seed_fit", "calibration", "numerics"):
        assert S[sec] == before[sec], sec
    scene_file.write_calibrated(path, {"contact.mu_r": 0.3}, "another")
    S = scene_file.load(path)
    assert S["contact"]["mu_r"] == 0.3 and S["calibrated"]["contact.mu_r"] == "another" and S["crystals"]["f_adh"] == 312.5
    from scaledem.analysis.dtb_report import calibrated_text   # make dtb's report names them (and not "Not calibrated")
    text = calibrated_text({"calibrated": S["calibrated"]})
    assert "`crystals.f_adh`: " + note in text and "a calibration, not a result" in text and "Not calibrated" not in text
    assert "Not calibrated" in calibrated_text({"calibrated": {}})
    with pytest.raises(scene_file.SceneFileError, match="'crystals.colour' is not a numeric scene entry"):
        scene_file.write_calibrated(path, {"crystals.colour": 1.0}, "x")
    assert scene_file.load(path)["calibrated"]["contact.mu_r"] == "another"   # the refused write changed nothing
