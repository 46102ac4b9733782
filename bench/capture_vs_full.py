"""The capture model against the full contact law (issue 12, item 4). Writes
bench/capture_vs_full.json; resumes from it if interrupted (finished parts are kept).
    /usr/bin/python3 bench/capture_vs_full.py [parts=sticking,dtb,softening] [seeds=1,2,3] [t_end=4e-3]
    (parts=clusters work=DIR: clusters in flight and landings again from an earlier bench's runs;
     runs=capture: only these of the dtb part's runs full, full1, capture)

sticking: the full law (DTB case I crystals and contacts, softening 1, no fluid, no gravity):
  chains of n = 1, 2, 4, 8 touching crystals moving at speed v towards a wall from the wall
  range's edge, along the normal and at 60 degrees; sticking = all n adhered at the end. Speeds
  in units of the energy criterion's edge for the chain (scaledem/study/capture_validity.py
  sticking_edge with the wall range and the chain's mass): capture is valid where all stick.
dtb: the validation set-up: the DTB case I scene (yade_scripts/scenes/dtb_case_I.toml, scale
  default but the crystal rate unscaled (injection 1: at the default 5x, crystals in flight
  agglomerate and the capture model is refused, dtb_injection_5 in the JSON) and 4 ms; mu_r = 0.1
  for both: the capture model needs a rolling limit, capture_validity; the deposit stays below
  1% of the piece's volume) with the full law at softening 4 and with the capture model, the same
  seeds: adhered fraction, mass per region,
  landing positions along the coil (two-sample Kolmogorov-Smirnov on the pooled landings),
  pressure rise per adhered mass, captured agglomerate sizes, loop wall time.
softening: the reference's own softening: the full law at 1 and 4 over 1 ms, same set-up.
roll: the full law's roll along the wall after landing (scaledem/study/capture_roll.py, one DTB
  case I crystal on a flat wall): roll time at v_t 0.1 and 1 m/s, with the normal speed 0.2 and
  1 x v_t, mu_r 0.05/0.1/0.2, softening 1 and 4."""
import json
import math
import os
import subprocess
import sys
import tempfile

import numpy as np

REPO = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
sys.path.insert(0, REPO)
from bench import harness  # noqa: E402
from bench.harness import spread  # noqa: E402
from scaledem.foamio.foam_fields import read_csv, region_names  # noqa: E402
from scaledem.physics import sticking_edge  # noqa: E402
from scaledem.study import scene_file  # noqa: E402
from scaledem.study.scene_tools import parse_args  # noqa: E402

P = parse_args(dict(parts="sticking,dtb,softening", seeds="1,2,3", t_end=4e-3, injection=1.0, work="", runs="full,full1,capture"),
               sys.argv[1:])
OUT = os.path.join(REPO, "bench", "capture_vs_full.json")
SCENE = os.path.join(REPO, "yade_scripts", "scenes", "dtb_case_I.toml")
S = scene_file.load(SCENE)
work = P["work"] or tempfile.mkdtemp(prefix="capture_vs_full_")   # work=DIR: the run folders of an earlier bench
done = json.load(open(OUT)) if os.path.exists(OUT) else {}


def save():
    done.update(harness.save(OUT, done, "bench/capture_vs_full.py", P))


def yade(script, args):
    cmd = [os.path.join(REPO, "bin", "yade"), "-n", "-x", os.path.join(REPO, script), *args]
    p = subprocess.run(cmd, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
    if p.returncode != 0:
        raise SystemExit(f"{' '.join(cmd)} failed:\n{p.stdout[-3000:]}")


def sticking():
    c, k = S["crystals"], S["contact"]
    m, F = scene_file.crystal_mass(S), scene_file.adhesion_force(S)
    e = min(k["e_pp"], k["e_pw"])
    rows = done.setdefault("sticking", {}).setdefault("rows", [])
    seen = {(r["n"], r["angle"], r["v_over_edge"]) for r in rows}
    for n in (1, 2, 4, 8):
        edge = sticking_edge(F, k["range_pw"], n * m, e)
        for angle in (0, 60):
            for ratio in (0.1, 0.3, 0.5, 0.7, 1.0, 1.4, 2.0):
                if (n, angle, ratio) in seen:
                    continue
                v = ratio * edge / math.cos(math.radians(angle))   # the normal component is ratio x edge
                out = os.path.join(work, f"approach_{n}_{angle}_{ratio}.json")
                yade("tests/dem_cases.py", ["approach", f"out={out}", f"n={n}", f"v={v}", f"angle={angle}",
                                            f"r={c['d'] / 2}", f"rho={c['rho']}", f"E={k['E']}", f"e={e}",
                                            f"f_adh={c['f_adh']}", f"range_pp={k['range_pp']}", f"range_pw={k['range_pw']}",
                                            f"mu_s={k['mu_s']}", f"mu_d={k['mu_d']}", "dt_frac=0.02"])
                r = json.load(open(out))
                rows.append(dict(n=n, angle=angle, v_over_edge=ratio, v_m_s=v, edge_m_s=edge, adhered=r["adhered"],
                                 sticks=r["adhered"] == n))
                print("sticking", rows[-1], flush=True)
                save()
    # the edge per chain: the smallest speed ratio at which some chain does not stick
    edges = {}
    for n in (1, 2, 4, 8):
        bad = [r["v_over_edge"] for r in rows if r["n"] == n and not r["sticks"]]
        good = [r["v_over_edge"] for r in rows if r["n"] == n and r["sticks"]]
        edges[str(n)] = dict(first_not_sticking=min(bad) if bad else None, all_stick_below=max(
            [g for g in good if not bad or g < min(bad)], default=None))
    done["sticking"]["measured_edge_over_criterion"] = edges
    save()


# the dtb part's runs: the reference at softening 4 and 1, and the capture model
RUNS = {"full": ("full", 4), "full1": ("full", 1), "capture": ("capture", None)}


def dtb_run(name, seed, soften=None, t_end=None):
    model, soften = RUNS[name][0], soften or RUNS[name][1]
    out = os.path.join(work, f"dtb_{name}_{seed}" + (f"_soften{soften}" if t_end else ""))
    args = [f"scene={SCENE}", "scale=default", f"out={out}", f"seed={seed}", f"t_end={t_end or P['t_end']}",
            f"injection={P['injection']}", "contact.mu_r=0.1", f"contact.model={model}"] + (
                [f"soften={soften}"] if model == "full" else [])
    yade("yade_scripts/dtb.py", args)
    s = read_csv(os.path.join(out, "series.csv"))
    dp = read_csv(os.path.join(out, "case", "postProcessing", "pressureDrop.csv"))["dp_Pa"]
    reg = read_csv(os.path.join(out, "regions.csv"))
    run = json.load(open(os.path.join(out, "run.json")))
    sland = landings(out, run)
    adh = float(s["adhered_mass_kg"][-1])
    inj = float(s["injected_mass_kg"][-1])
    return dict(wall_s=float(run["wall_seconds_this_run"]), adhered_fraction=adh / inj, adhered_ug=1e9 * adh,
                dp_rise_Pa_per_ug=float((dp[-5:].mean() - dp[0]) / (1e9 * adh)) if adh > 0 else None,
                regions_ug={kk: 1e9 * float(reg[kk][-1]) for kk in region_names(reg)},
                landings_s_m=[float(x) for x in sland], dem_steps_per_fluid_step=run["dem_steps_per_fluid_step"],
                capture=run.get("capture", {}), lost_kg=run["ledger"]["lostMasses"], flight_clusters=flight_clusters(out),
                structure=structure(out, run))


def structure(out, run):
    """Wall-gap classes of the adhered crystals and overlapping pairs at the end (scaledem/analysis/deposit_structure)."""
    from scaledem.geometry.coil import coil
    from scaledem.analysis.deposit_structure import structure as measure
    arr = np.load(os.path.join(out, "checkpoint.npz"))
    tube = coil(S["geometry"]["coil"], scene_file.flow_rate(S), length=run["simulated_length_m"])
    return measure(arr["pos"][arr["capture_index"]], arr["pos"], S["crystals"]["d"], tube.wall_triangles()[0])


def landings(out, run):
    """Arc length of every capture position [m], on a 2.5 um grid (the default 25 um grid ties
    half the landings, which a Kolmogorov-Smirnov test cannot take)."""
    from scaledem.geometry.coil import coil
    arr = np.load(os.path.join(out, "checkpoint.npz"))
    tube = coil(S["geometry"]["coil"], scene_file.flow_rate(S), length=run["simulated_length_m"])
    if not len(arr["capture_index"]):
        return np.zeros(0)
    return tube.section_coordinates(arr["capture_pos"], per_cell=40)[0]


def ks_landings(runs, seeds, a="full", b="capture"):
    from scipy.stats import ks_2samp
    land = {m: np.concatenate([runs[f"{m} {s}"]["landings_s_m"] for s in seeds]) for m in (a, b)}
    ks = ks_2samp(land[a], land[b])
    return dict(D=float(ks.statistic), p=float(ks.pvalue), target_D_below=0.1,
                first_0_1mm={m: float((land[m] < 1e-4).mean()) for m in land},
                quantiles_mm={m: [float(x) for x in np.percentile(land[m] * 1e3, [10, 25, 50, 75, 90])] for m in land})


def flight_clusters(out):
    """Sizes of the clusters in flight at the end of a run, one rule for both models: crystals
    joined by particle pairs within the particle range (connected components), in flight when no
    member is within the wall range of the (polygonal) wall."""
    from scaledem.geometry.coil import coil
    run = json.load(open(os.path.join(out, "run.json")))
    arr = np.load(os.path.join(out, "checkpoint.npz"))
    g, k = S["geometry"]["coil"], S["contact"]
    tube = coil(g, scene_file.flow_rate(S), length=run["simulated_length_m"])
    _, x1, x2, _ = tube.section_coordinates(arr["pos"])
    N = 4 * g["n_core"]
    apothem = g["inner_diameter"] / 2 * math.sqrt(math.pi / (N * math.tan(math.pi / N)))   # the equal-area polygon's
    wall_gap = apothem - np.hypot(x1, x2) - arr["radius"]
    n = len(arr["radius"])
    parent = list(range(n))

    def find(i):
        while parent[i] != i:
            parent[i] = parent[parent[i]]
            i = parent[i]
        return i
    pp = arr["contact_pairs"]
    pp = pp[(pp[:, 0] >= 0) & (pp[:, 1] >= 0)]
    gap = np.linalg.norm(arr["pos"][pp[:, 0]] - arr["pos"][pp[:, 1]], axis=1) - arr["radius"][pp[:, 0]] - arr["radius"][pp[:, 1]]
    for a, b in pp[gap <= k["range_pp"]]:
        parent[find(a)] = find(b)
    members = {}
    for i in range(n):
        members.setdefault(find(i), []).append(i)
    sizes = [len(m) for m in members.values() if all(wall_gap[i] > k["range_pw"] for i in m)]
    return dict(n_in_flight=int(sum(sizes)), clusters={str(s): sizes.count(s) for s in sorted(set(sizes))},
                fraction_in_clusters=float(sum(s for s in sizes if s > 1) / max(1, sum(sizes))))


def dtb():
    seeds = [int(x) for x in str(P["seeds"]).split(",")]
    runs = done.setdefault("dtb", {}).setdefault("runs", {})
    for seed in seeds:
        for model in RUNS:
            key = f"{model} {seed}"
            if key not in runs and model in str(P["runs"]).split(","):
                runs[key] = dtb_run(model, seed)
                print(key, {k: v for k, v in runs[key].items() if k != "landings_s_m"}, flush=True)
                save()
    summary = {}
    if any(f"{m} {s}" not in runs for m in RUNS for s in seeds):
        return    # the other runs= still to come
    for model in RUNS:
        rs = [runs[f"{model} {s}"] for s in seeds]
        summary[model] = {k: spread([r[k] for r in rs]) for k in ("wall_s", "adhered_fraction", "dp_rise_Pa_per_ug",
                                                                  "dem_steps_per_fluid_step")}
        summary[model]["landings"] = sum(len(r["landings_s_m"]) for r in rs)
        summary[model]["regions_ug"] = {reg: spread([r["regions_ug"][reg] for r in rs]) for reg in rs[0]["regions_ug"]}
        if all("structure" in r for r in rs):
            summary[model]["structure_3_seeds"] = {
                part: {k: sum(r["structure"][part][k] for r in rs) for k in rs[0]["structure"][part]}
                for part in rs[0]["structure"]}
    summary["landing_ks"] = ks_landings(runs, seeds)
    summary["landing_ks_vs_softening_1"] = ks_landings(runs, seeds, "full1", "capture")
    summary["landing_ks_softening_1_vs_4"] = ks_landings(runs, seeds, "full1", "full")
    summary["fraction_in_flight_clusters"] = {
        m: spread([runs[f"{m} {s}"]["flight_clusters"]["fraction_in_clusters"] for s in seeds]) for m in RUNS}
    summary["flight_cluster_sizes_3_seeds"] = {m: {} for m in RUNS}
    for m in RUNS:
        for s in seeds:
            for size, count in runs[f"{m} {s}"]["flight_clusters"]["clusters"].items():
                pooled = summary["flight_cluster_sizes_3_seeds"][m]
                pooled[size] = pooled.get(size, 0) + count
    summary["capture_event_sizes_3_seeds"] = {}
    for s in seeds:
        for size, count in runs[f"capture {s}"]["capture"]["captured_sizes"].items():
            summary["capture_event_sizes_3_seeds"][size] = summary["capture_event_sizes_3_seeds"].get(size, 0) + count
    summary["speedup_wall"] = spread([runs[f"full {s}"]["wall_s"] / runs[f"capture {s}"]["wall_s"] for s in seeds])
    done["dtb"]["summary"] = summary
    save()
    print(json.dumps(summary, indent=1))


def softening():
    """The reference itself: the full law at softening 1 against 4 over a short window (1 ms),
    the same seeds and set-up as the dtb part."""
    seeds = [int(x) for x in str(P["seeds"]).split(",")]
    runs = done.setdefault("softening", {}).setdefault("runs", {})
    for seed in seeds:
        for soften in (1, 4):
            key = f"soften {soften} {seed}"
            if key not in runs:
                r = dtb_run("full", seed, soften=soften, t_end=1e-3)
                r.pop("landings_s_m")
                runs[key] = r
                print(key, r["adhered_fraction"], r["wall_s"], flush=True)
                save()
    done["softening"]["summary"] = {f"soften {k}": {q: spread([runs[f"soften {k} {s}"][q] for s in seeds])
                                                    for q in ("adhered_fraction", "wall_s", "dem_steps_per_fluid_step")}
                                    for k in (1, 4)}
    done["softening"]["summary"]["adhered_4_over_1"] = spread(
        [runs[f"soften 4 {s}"]["adhered_fraction"] / runs[f"soften 1 {s}"]["adhered_fraction"] for s in seeds])
    save()


def roll():
    from scaledem.study import capture_roll
    rows = done.setdefault("roll", {}).setdefault("rows", [])
    seen = {(r["mu_r"], r["softening"], r["normal_ratio"]) for r in rows}
    base = capture_roll.parameters(dict(S, contact=dict(S["contact"], mu_r=0.1)))
    for mu_r in (0.05, 0.1, 0.2):
        for soften in (1, 4):
            for ratio in (0.2, 1.0):
                if (mu_r, soften, ratio) in seen:
                    continue
                p = dict(base, mu_r=mu_r, E=base["E"] / soften)
                out = os.path.join(work, f"roll_{mu_r}_{soften}_{ratio}.json")
                try:
                    yade("scaledem/study/capture_roll.py", [f"out={out}", f"normal_ratio={ratio}"] + [f"{k}={v}" for k, v in p.items()])
                except SystemExit as e:   # it never stops (the full law at softening 4 and mu_r 0.05)
                    rows.append(dict(mu_r=mu_r, softening=soften, normal_ratio=ratio, roll_time_s=None,
                                     error=[ln for ln in str(e).splitlines() if "capture_roll:" in ln][-1:]))
                    print("roll", rows[-1], flush=True)
                    save()
                    continue
                m = json.load(open(out))
                rows.append(dict(mu_r=mu_r, softening=soften, normal_ratio=ratio, roll_time_s=m["roll_time_s"],
                                 linearity=m["linearity"], rows=m["rows"]))
                print("roll", {k: v for k, v in rows[-1].items() if k != "rows"}, flush=True)
                save()


def clusters():
    """Clusters in flight, landings (2.5 um grid) and deposit structure of the dtb part's runs
    (work=DIR of that bench), into the JSON; then the dtb summary again."""
    seeds = [int(x) for x in str(P["seeds"]).split(",")]
    runs = done["dtb"]["runs"]
    for seed in seeds:
        for model in RUNS:
            out = os.path.join(work, f"dtb_{model}_{seed}")
            run = json.load(open(os.path.join(out, "run.json")))
            runs[f"{model} {seed}"]["flight_clusters"] = flight_clusters(out)
            runs[f"{model} {seed}"]["landings_s_m"] = [float(x) for x in landings(out, run)]
            runs[f"{model} {seed}"]["structure"] = structure(out, run)
    dtb()


for part in str(P["parts"]).split(","):
    {"sticking": sticking, "dtb": dtb, "clusters": clusters, "softening": softening, "roll": roll}[part]()
