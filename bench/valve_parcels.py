"""The parcel weight on the valve (issue 16, item 4): does a simulated crystal standing for W
crystals change what the study measures? Each variant runs the default scale's sector at the m3/h
reading (realizable k-epsilon, the README's command: precursor 3 s at 5e-3 s) to t_end, with the
parcel weight W and seeds 1..n; the error of the heavier parcels against the lightest, defined once
(scaledem/analysis/acceleration_error.error: adhered mass and mass per region, at equal time, counted where
the reference's signal exceeds 5 seed spreads), with its resolution (2 standard errors of the
difference of the seed means: below it W's effect is not told from the counting noise). The valve's
deposit is sparse over such a window, so W acts through the counting noise (and the 1/W of the
deposit the fluid and later crystals meet, which the dp rise would show: left out, it is ~0 here).
Writes bench/valve_parcels.json (resumes: finished runs are kept).
    /usr/bin/python3 bench/valve_parcels.py [t_end=1.0] [weights=250,1000] [seeds=3]"""
import os
import shutil
import subprocess
import sys
import tempfile
import time

import numpy as np

REPO = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
sys.path.insert(0, REPO)
from bench.harness import Record, sig7  # noqa: E402
from scaledem.analysis import acceleration_error  # noqa: E402
from scaledem.foamio.foam_fields import read_csv, region_names  # noqa: E402
from scaledem.study.scene_tools import parse_args  # noqa: E402

SCENE = os.path.join(REPO, "yade_scripts", "scenes", "ssv.toml")
READING = ["fluid.flow_rate_unit=m3/h", "flow.model=realizableKE", "numerics.precursor=3.0",
           "numerics.precursor_dt=0.005", "numerics.precursor_settle=0.2"]


def run(W, seed, P, folder):
    out = os.path.join(folder, f"W{W:g}_s{seed}")
    cmd = [os.path.join(REPO, "bin", "yade"), "-n", "-x", os.path.join(REPO, "yade_scripts", "ssv.py"), f"scene={SCENE}",
           "scale=default", f"out={out}", f"t_end={P['t_end']}", f"parcel_weight={W:g}", f"seed={seed}", *READING]
    t0 = time.time()
    p = subprocess.run(cmd, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
    wall = time.time() - t0
    if p.returncode != 0:
        return dict(completed=False, log_tail=p.stdout[-1500:], wall_s=wall)
    s, r = read_csv(os.path.join(out, "series.csv")), read_csv(os.path.join(out, "regions.csv"))
    keep = {k: sig7(s[k]) for k in ("t", "t_dep", "dp_Pa", "adhered_mass_kg", "adhered_count", "injected_mass_kg")}
    return dict(completed=True, wall_s=wall, series=keep,
                regions={k: sig7(r[k]) for k in ["t", "t_dep"] + region_names(r)})


def as_arrays(entry):
    return ({k: np.array(v) for k, v in entry["series"].items()}, {k: np.array(v) for k, v in entry["regions"].items()})


def main():
    P = parse_args(dict(t_end=1.0, weights="250,1000", seeds=3), sys.argv[1:])
    weights = [float(w) for w in str(P["weights"]).split(",")]
    seeds = range(1, int(P["seeds"]) + 1)
    rec = Record("bench/valve_parcels.json", "bench/valve_parcels.py", P, one_line=True)
    rec.data.update(reading=READING, reference_weight=min(weights))
    folder = tempfile.mkdtemp(prefix="valve_parcels_")
    try:
        for W in weights:
            for seed in seeds:
                key = f"W{W:g}:seed{seed}"
                if rec.runs.get(key, {}).get("completed"):
                    continue
                rec.runs[key] = run(W, seed, P, folder)
                rec.save()
                print(f"{key}: {'done' if rec.runs[key]['completed'] else 'FAILED'} in {rec.runs[key]['wall_s']:.0f} s", flush=True)
    finally:
        shutil.rmtree(folder, ignore_errors=True)
    W0 = min(weights)
    ref = [as_arrays(rec.runs[f"W{W0:g}:seed{s}"]) for s in seeds if rec.runs[f"W{W0:g}:seed{s}"]["completed"]]
    summary = {}
    for W in weights:
        runs = [rec.runs[f"W{W:g}:seed{s}"] for s in seeds]
        done = [as_arrays(e) for e in runs if e["completed"]]
        walls = [e["wall_s"] for e in runs if e["completed"]]
        adhered = [int(e["series"]["adhered_count"][-1]) for e in runs if e["completed"]]
        entry = dict(completed=len(done), wall_s=walls, parcels_adhered=adhered)
        if W != W0 and len(ref) >= 2 and done:
            entry.update(acceleration_error.error(ref, done, skip=("dp rise",)))
        summary[f"{W:g}"] = entry
        print(f"W {W:g}: {entry}", flush=True)
    rec.data["summary"] = summary
    rec.save()


if __name__ == "__main__":
    main()
