"""The acceleration ladder (issue 14, item 2): every rung the DTB can use, measured in one run on
this machine, 3 seeds each, on the deposit set-up of bench/deposit_setup.py (case I, 5 mm piece,
crystal rate unscaled, mu_r 0.2, frozen deposits on).

Two windows of deposit time t_dep:
- short (t_short): the direct reference (full law, unsoftened, deposit as particles, flow solved
  every step, held drag, M = 1) against every rung, same window: error and speed-up against
  the direct reference. The window is what the reference reaches in about 20 minutes per seed
  (3 seeds in 1 hour).
- long (t_long): the capture-model rungs against "deposits out" (capture + wall layer), the
  cheapest rung validated on the short window, over a window where the deposit develops.
  error_bound_vs_direct adds the short-window error of "deposits out" (triangle inequality).
Error: scaledem/analysis/acceleration_error.py (largest relative difference over adhered mass, mass per
region and dp rise at equal t_dep, counted where the reference exceeds 5 seed spreads). Wall
time: the run loop's (run.json wall_seconds_this_run). Speed-up: the reference's wall time per
second of t_dep over the rung's, seed by seed (median, min, max). Runs are kept in the JSON and
skipped when found, so an interrupted ladder resumes. Writes bench/acceleration_ladder.json.
    /usr/bin/python3 bench/acceleration_ladder.py [t_short=0.004] [t_long=0.02] [seeds=1,2,3]
        [spinup_short=0.001] [spinup_long=0.008] [windows=short,long] [out=bench/acceleration_ladder.json]
        [set="crystals.solid_rate_reading=per_m3_tube_day ..."]   (scene entries for every run: the
        ladder of another regime, e.g. a calibrated one, into another out=)"""
import json
import os
import sys
import tempfile
import time

import numpy as np

REPO = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
sys.path.insert(0, REPO)
from bench.deposit_setup import SCENE, dtb_capture_cmd, lengths  # noqa: E402
from bench.harness import Record, run_checked, sig7  # noqa: E402
from bench.harness import spread  # noqa: E402
from scaledem.analysis import acceleration_error  # noqa: E402
from scaledem.foamio.foam_fields import read_csv, region_names  # noqa: E402
from scaledem.study import scene_file  # noqa: E402
from scaledem.study.scene_tools import parse_args  # noqa: E402

P = parse_args(dict(t_short=0.004, t_long=0.02, seeds="1,2,3", spinup_short=0.001, spinup_long=0.008,
                    windows="short,long", out=os.path.join("bench", "acceleration_ladder.json"), set=""),
               sys.argv[1:])
BUDGET = 0.1   # the studies' error budget (issue 14)
# the relaxed drag's exchange interval: at the limit of a particle Courant number 2 U dt / cell of
# 0.8 with the 84 um cells of the O-grid (scaledem/study/limits.py), about twice the held default 2e-5 s
RELAXED_DT = 3.9e-5
CAPTURE = ["contact.model=capture"]
# deposits out: the wall layer with every deposit crystal out of YADE, held by CaptureEngine (the
# same physics as its surface kept as bodies, at half the cost: bench/deposit_cost.json)
OUT_OF_DEM = CAPTURE + ["deposit.model=wallLayer", "deposit.surface=held"]
# name, what it changes, its arguments (after bench/deposit_setup.py's; the full law needs
# contact.model=full, the set-up selects the capture model) and the rungs it combines, named as
# scaledem/analysis/acceleration_error.rungs_used names a run's (a study report finds its row by them)
HELD, RELAXED = ["numerics.flow_hold=0.01"], ["forces.drag_coupling=relaxed", f"fluid_dt={RELAXED_DT:g}"]
OUT_PARTS = ["capture", "deposits out"]
RUNGS = [
    ("direct", "full law, unsoftened, particles, flow every step, held drag, M 1",
     ["contact.model=full", "soften=1"], []),
    ("soften 4", "full law, E / 4", ["contact.model=full", "soften=4"], ["soften 4"]),
    ("soften 10 + injection 5", "full law, E / 10, injection x5 (scale default as shipped)",
     ["contact.model=full", "soften=10", "injection=5"], ["soften 10 + injection 5"]),
    ("capture", "capture events, deposit crystals stay coupled particles", CAPTURE, ["capture"]),
    ("deposits out", "capture + wall layer (deposit crystals out of YADE, held by CaptureEngine)", OUT_OF_DEM, OUT_PARTS),
    ("held flow", "deposits out + flow held until the deposit's drag changes by 1%", OUT_OF_DEM + HELD,
     OUT_PARTS + ["held flow"]),
    ("relaxed drag", f"deposits out + drag relaxed at every DEM step, exchange every {RELAXED_DT:g} s",
     OUT_OF_DEM + RELAXED, OUT_PARTS + ["relaxed drag"]),
] + [(f"M {m}", f"deposits out + morphological factor {m}", OUT_OF_DEM + [f"morph={m}"], OUT_PARTS + [f"M {m}"])
     for m in (3, 10, 30)] + [
    (f"combined M {m}", f"deposits out + held flow + relaxed drag + M {m}", OUT_OF_DEM + HELD + RELAXED + [f"morph={m}"],
     OUT_PARTS + ["held flow", "relaxed drag", f"M {m}"]) for m in (3, 10)]
RUNG = {r[0]: r for r in RUNGS}


def arg(name, key, default=1.0):
    """A rung's value of a command-line key (injection, morph), or its default."""
    return float(next((a.split("=", 1)[1] for a in RUNG[name][2] if a.startswith(key + "=")), default))


FULL = {r[0] for r in RUNGS if "contact.model=full" in r[2]}
WINDOWS = {"short": dict(t_dep=P["t_short"], spinup=P["spinup_short"], reference="direct", rungs=[r[0] for r in RUNGS]),
           "long": dict(t_dep=P["t_long"], spinup=P["spinup_long"], reference="deposits out",
                        rungs=[r[0] for r in RUNGS if r[0] not in FULL])}
work = tempfile.mkdtemp(prefix="acceleration_ladder_")
rec = Record(P["out"], "bench/acceleration_ladder.py", P, one_line=True)
done, runs, save = rec.data, rec.runs, rec.save


def run(name, window, seed):
    W = WINDOWS[window]
    morph = arg(name, "morph")
    out = os.path.join(work, f"{window}_{name.replace(' ', '_')}_{seed}")
    extra = P["set"].split() + RUNG[name][2]
    if morph > 1:
        extra += [f"morph_spinup={W['spinup']:g}", "beyond_limits=1"]   # M > 1 is measured here, not yet allowed
    clock = dict(injection=arg(name, "injection"), morph=morph, morph_spinup=W["spinup"] if morph > 1 else 0.0)
    cmd = dtb_capture_cmd(out, seed, scene_file.flow_time(clock, W["t_dep"]), *extra)
    t0 = time.time()
    stopped = run_checked(cmd)   # a capture run that left its validity: compare what it reached
    s, g = read_csv(os.path.join(out, "series.csv")), read_csv(os.path.join(out, "regions.csv"))
    info = json.load(open(os.path.join(out, "run.json")))

    series = {c: sig7(s[c]) for c in KEEP}
    series["dp_avg_Pa"] = sig7(acceleration_error.interval_mean_dp(
        s["t"], read_csv(os.path.join(out, "case", "postProcessing", "pressureDrop.csv"))))
    return dict(wall_s=float(info["wall_seconds_this_run"]), process_s=time.time() - t0, t_dep_end=float(s["t_dep"][-1]),
                stopped=stopped, folder=out, series=series,
                regions={c: sig7(g[c]) for c in ["t_dep"] + region_names(g)})


KEEP = ("t", "t_dep", "dp_Pa", "adhered_mass_kg", "injected_mass_kg", "n_bodies", "wall_s")
seeds = [int(s) for s in str(P["seeds"]).split(",")]
windows = [w for w in str(P["windows"]).split(",") if w]
if len(seeds) < 2:
    raise SystemExit("acceleration_ladder: seeds needs at least 2 seeds (the error counts against the seed spread)")
if set(windows) - set(WINDOWS) or not windows:
    raise SystemExit(f"acceleration_ladder: windows = {P['windows']!r}; known: {', '.join(WINDOWS)}")
for key in ("t_short", "t_long"):
    if P[key] <= 0:
        raise SystemExit(f"acceleration_ladder: {key} = {P[key]} must be > 0 s of deposit time")
for r in runs.values():   # runs recorded before a column was kept: from their folder, while it exists
    if "wall_s" not in r["series"] and os.path.exists(os.path.join(r.get("folder", ""), "series.csv")):
        r["series"]["wall_s"] = sig7(read_csv(os.path.join(r["folder"], "series.csv"))["wall_s"])
for window in windows:
    for name in WINDOWS[window]["rungs"]:
        for seed in seeds:
            key = f"{window}/{name}/{seed}"
            if key not in runs:
                runs[key] = run(name, window, seed)
                r = runs[key]
                print(key, f"wall {r['wall_s']:.0f} s, t_dep {r['t_dep_end']:.4g} s", r["stopped"] or "", flush=True)
                save()


def tables(key):
    r = runs[key]
    return {c: np.array(v) for c, v in r["series"].items()}, {c: np.array(v) for c, v in r["regions"].items()}


def per_t_dep(key):
    return runs[key]["wall_s"] / runs[key]["t_dep_end"]


def per_t_dep_after(key, t_from):
    """Wall time per second of t_dep after flow time t_from (the M rungs' rate once the spin-up
    at M = 1 is over: what a long run pays), from the series' wall clock."""
    s = runs[key]["series"]
    t, td, w = (np.array(s[c]) for c in ("t", "t_dep", "wall_s"))
    k = np.flatnonzero(t >= t_from - 1e-12)
    i = k[0] if len(k) > 1 else 0   # a run shorter than the spin-up: its whole
    return float((w[-1] - w[i]) / (td[-1] - td[i]))


# a mass's spread is at least its counting noise: one crystal of the runs' scene (set= included)
CRYSTAL = scene_file.crystal_mass(scene_file.load(SCENE, dict(a.split("=", 1) for a in P["set"].split())))
summary = {}
for window in windows:
    W = WINDOWS[window]
    ref = W["reference"]
    rows = {}
    for name in W["rungs"]:
        _, what, args, parts = RUNG[name]
        t_from = W["spinup"] if arg(name, "morph") > 1 else 0.0   # the M rungs differ after the spin-up
        keys = [f"{window}/{name}/{s}" for s in seeds]
        row = dict(what=what, args=args, parts=parts, wall_s_per_s_t_dep=spread([per_t_dep(k) for k in keys]),
                   wall_s_per_s_t_dep_after_spinup=spread([per_t_dep_after(k, W["spinup"]) for k in keys]),
                   t_dep_reached=spread([runs[k]["t_dep_end"] for k in keys]),
                   stopped=[runs[k]["stopped"] for k in keys if runs[k]["stopped"]])
        if name != ref:
            pair = [tables(f"{window}/{ref}/{s}") for s in seeds], [tables(k) for k in keys]
            e = acceleration_error.error(*pair, t_from=t_from, quantum=CRYSTAL)
            m = acceleration_error.error(*pair, t_from=t_from, skip=("dp rise",), quantum=CRYSTAL)
            row.update(error_masses=m["error"] if m["counted"] else None, error_masses_where=m["where"])
            row.update(error=e["error"], error_where=e["where"], error_resolution=e["resolution"],
                       error_window_s=e["window_s"],
                       counted=e["counted"], not_counted=e["not_counted"],
                       speedup=spread([per_t_dep(f"{window}/{ref}/{s}") / per_t_dep(k) for s, k in zip(seeds, keys)]))
        rows[name] = row
    summary[window] = dict(t_dep=W["t_dep"], spinup=W["spinup"], reference=ref, rungs=rows)
def resolved(row):
    """The rung's error, or None where no quantity of the reference rose above 5 seed spreads."""
    return row["error"] if row.get("counted") else None


if "short" in summary and "long" in summary:
    # the long window's reference is bounded by its own short-window error
    base = resolved(summary["short"]["rungs"]["deposits out"])
    for name, row in summary["long"]["rungs"].items():
        own = 0.0 if name == "deposits out" else resolved(row)
        row["error_bound_vs_direct"] = None if base is None or own is None else own + base
# item 3's targets against the measured rates: the long window's wall time per second of t_dep after
# the spin-up (with the deposit held out of YADE its cost per ms no longer grows with the deposit,
# bench/deposit_cost_long.json; the particle rungs' still does); the whole coil has COIL_OVER_PIECE
# times the piece's cells and crystals in flight
PIECE, COIL = lengths()
COIL_OVER_PIECE = COIL / PIECE
targets = dict(note="projections from the long window's wall time per s of t_dep after the spin-up (flat for the rungs "
                    "with the deposit held out of YADE, bench/deposit_cost_long.json; lower bounds for the others); the "
                    "paper scale is the whole 0.26 m coil, taken as 52 times the 5 mm piece's work",
               make_dtb=dict(t_dep_s=2.0, wall_limit_s=1200.0), paper_case_I=dict(t_dep_s=27.0, wall_limit_s=7200.0),
               rungs={})
if "long" in summary:
    for name, row in summary["long"]["rungs"].items():
        rate = row["wall_s_per_s_t_dep_after_spinup"]["median"]   # a long run: the spin-up is negligible
        err = row.get("error_bound_vs_direct")
        targets["rungs"][name] = dict(error_bound_vs_direct=err, within_budget=err is not None and err <= BUDGET,
                                      make_dtb_wall_s=2.0 * rate, paper_case_I_wall_s=27.0 * rate * COIL_OVER_PIECE)
done["targets"] = targets
done["summary"] = summary
done["budget"] = BUDGET
save()


print(acceleration_error.ladder_table(summary))
print(json.dumps(targets, indent=1))
