"""The morphological factor M against M = 1 (issue 14, item 1): the deposit set-up of
bench/deposit_setup.py with the wall layer, over the same deposit time T (t_dep = M t), for
M = 1, 3, 10, 30 and seeds 1-3. Error (scaledem/analysis/acceleration_error.py): the largest relative
difference over {adhered mass, mass per region, dp rise} against M = 1 at equal t_dep, counted where
the M = 1 signal exceeds 5 seed spreads. The criterion it is read against: the deposit may change
by at most EPS per flow-through, M t_ft |d ln Q / d t_dep| <= EPS (Q: dp, adhered mass; t_ft = simulated
length / mean velocity), measured on the M = 1 runs. Resumes (runs kept in the JSON).
Writes bench/morph_factor.json. setup=full: the same with the full law (softened E/1000, the 5 / 0.5 um
ranges, f_adh=...), its deposit the wall layer of the crystals that come to rest
(scaledem/study/rested_deposit.py), into bench/morph_factor_full.json.
    /usr/bin/python3 bench/morph_factor.py [t_dep=0.03] [morphs=1,3,10,30] [seeds=1,2,3] [setup=capture|full] [f_adh=400]"""
import json
import os
import sys
import tempfile
import time

import numpy as np

REPO = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
sys.path.insert(0, REPO)
from bench.deposit_setup import SCENE, dtb_capture_cmd  # noqa: E402
from bench.harness import Record, run_checked, sig7  # noqa: E402
from scaledem.analysis import acceleration_error  # noqa: E402
from scaledem.foamio.foam_fields import read_csv, region_names  # noqa: E402
from scaledem.study import scene_file  # noqa: E402
from scaledem.study.scene_tools import parse_args  # noqa: E402

P = parse_args(dict(t_dep=0.03, morphs="1,3,10,30", seeds="1,2,3", spinup=0.012, setup="capture", f_adh=400.0), sys.argv[1:])
if P["setup"] not in ("capture", "full"):
    raise SystemExit(f"morph_factor: setup = {P['setup']!r} must be capture or full")
FULL = P["setup"] == "full"
SETUP = (["contact.model=full", "soften=1000", f"crystals.f_adh={P['f_adh']!r}", "contact.range_pw=5e-6",
          "contact.range_pp=0.5e-6"] if FULL else [])
EPS = 0.1      # the deposit's largest relative change per flow-through
BUDGET = 0.1   # the error an acceleration may have (issue 14: the studies' 10%)
work = tempfile.mkdtemp(prefix="morph_factor_")
rec = Record(os.path.join("bench", "morph_factor_full.json" if FULL else "morph_factor.json"), "bench/morph_factor.py", P,
             one_line=True)
done, runs, save = rec.data, rec.runs, rec.save


def run(morph, seed):
    out = os.path.join(work, f"M{morph:g}_{seed}")
    ts = min(P["spinup"], P["t_dep"])   # flow time at M = 1 first (the crystals reach the deposit sites)
    t_end = scene_file.flow_time(dict(injection=1.0, morph=morph, morph_spinup=ts), P["t_dep"])
    cmd = dtb_capture_cmd(out, seed, t_end, *SETUP, "deposit.model=wallLayer", f"morph={morph:g}",
                          f"morph_spinup={ts:g}", "beyond_limits=1")
    t0 = time.time()
    if run_checked(cmd):
        raise SystemExit(f"{' '.join(cmd)} left the capture model's validity")
    s, g = read_csv(os.path.join(out, "series.csv")), read_csv(os.path.join(out, "regions.csv"))
    info = json.load(open(os.path.join(out, "run.json")))
    keep = ("t", "t_dep", "dp_Pa", "adhered_mass_kg", "added_mass_kg", "injected_mass_kg", "n_bodies", "n_frozen")
    # the full law's copies exist only in the wall layer (none owed: they need no room)
    m = scene_file.crystal_mass(scene_file.load(SCENE))
    cap = info.get("capture") or dict(morph_copies=round(float(s["added_mass_kg"][-1]) / m), morph_copies_owed=0,
                                      captured=int(s["n_frozen"][-1]))
    return dict(wall_s=time.time() - t0, series={k: sig7(s[k]) for k in keep},
                regions={k: sig7(g[k]) for k in ["t_dep"] + region_names(g)},
                flow_through_s=info["simulated_length_m"] / info["mean_velocity"],
                copies=cap["morph_copies"], copies_owed=cap["morph_copies_owed"], captured=cap["captured"])


morphs = [float(m) for m in str(P["morphs"]).split(",")]
seeds = [int(s) for s in str(P["seeds"]).split(",")]
for morph in morphs:
    for seed in seeds:
        key = f"M{morph:g} seed {seed}" if morph == 1 else f"M{morph:g} spinup {P['spinup']:g} seed {seed}"
        if key not in runs:
            runs[key] = run(morph, seed)
            print(key, {k: v for k, v in runs[key].items() if k not in ("series", "regions")}, flush=True)
            save()


def tables(key):
    r = runs[key]
    return {k: np.array(v) for k, v in r["series"].items()}, {k: np.array(v) for k, v in r["regions"].items()}


ref = [tables(f"M1 seed {s}") for s in seeds]
# the criterion from M = 1: the deposit's fastest relative change per unit deposit time
t_ft = runs[f"M1 seed {seeds[0]}"]["flow_through_s"]
rates = {}
for name, col in (("dp", "dp_Pa"), ("adhered mass", "adhered_mass_kg")):
    t = np.mean([s["t_dep"] for s, _ in ref], axis=0)
    q = np.mean([s[col] for s, _ in ref], axis=0)
    k = t >= 0.5 * t[-1]   # the developed deposit: the window's second half
    rates[name] = float(np.max(np.abs(np.gradient(np.log(q[k]), t[k])))) if k.sum() > 2 else float("nan")
rate = max(rates.values())
summary = dict(flow_through_s=t_ft, eps=EPS, log_rate_per_s=rates, morph_limit=EPS / (t_ft * rate))
summary["by_morph"] = {}
for morph in morphs:
    if morph == 1:
        continue
    keys = [f"M{morph:g} spinup {P['spinup']:g} seed {s}" for s in seeds]
    acc = [tables(k) for k in keys]
    e = acceleration_error.error(ref, acc, t_from=P["spinup"])   # after the spin-up, where the runs differ
    wall = float(np.mean([runs[k]["wall_s"] for k in keys]))
    e.update(wall_s=wall, speedup=float(np.mean([runs[f"M1 seed {s}"]["wall_s"] for s in seeds])) / wall,
             change_per_flow_through=morph * t_ft * rate,
             copies_owed_at_end=float(np.mean([runs[k]["copies_owed"] for k in keys])),
             copies_at_end=float(np.mean([runs[k]["copies"] for k in keys])))
    summary["by_morph"][f"{morph:g}"] = e
# the same without the spin-up, if measured (spinup=0): the deposit then starts M times later in
# deposit time (the crystals' transit is flow time)
summary["by_morph_no_spinup"] = {}
for morph in morphs:
    keys = [f"M{morph:g} spinup 0 seed {s}" for s in seeds]
    if morph > 1 and all(k in runs for k in keys):
        e = acceleration_error.error(ref, [tables(k) for k in keys])
        e["copies_owed_at_end"] = float(np.mean([runs[k]["copies_owed"] for k in keys]))
        summary["by_morph_no_spinup"][f"{morph:g}"] = e
# the largest M whose error, and every smaller M's, is within the budget (what limits.MORPH_MAX may take)
ok = 1.0
for morph in sorted(m for m in morphs if m > 1):
    if summary["by_morph"][f"{morph:g}"]["error"] > BUDGET:
        break
    ok = morph
summary["morph_limit_within_budget"] = ok
summary["budget"] = BUDGET
done["summary"] = summary
save()
print(json.dumps(summary, indent=1))
