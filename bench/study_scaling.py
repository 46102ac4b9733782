"""How a study scales its two halves on this machine: YADE's threads (-j) and the fluid's ranks
(n_procs). part=dtb: the DTB default scene (case I, 5 mm coil), wall time of the run loop only
(run.json wall_seconds_this_run: no start-up, no precursor). part=dense: YADE's threads where the
DEM is 89-96% of the coupled wall time (bench/coupled_cost_scene.py, 1e4 and 1e5 crystals, 20
exchanges), DEM engines' time and wall time. reps repetitions each, interleaved, median, min
and max; ratios against 1 thread / 1 rank of the same run. Writes its part of
bench/study_scaling.json.
    /usr/bin/python3 bench/study_scaling.py part=dtb|dense [t_end=4e-4] [reps=3]"""
import json
import os
import subprocess
import sys
import tempfile
import time

import numpy as np

REPO = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
sys.path.insert(0, REPO)
from bench.harness import save  # noqa: E402
from scaledem.study.scene_tools import parse_args  # noqa: E402

P = parse_args(dict(part="dtb", t_end=4e-4, reps=3))
JSON = os.path.join(REPO, "bench", "study_scaling.json")
data = json.load(open(JSON)) if os.path.exists(JSON) else {}


def stats(w):
    return dict(median=float(np.median(w)), min=float(min(w)), max=float(max(w)))


if P["part"] == "dense":
    rows = []
    with tempfile.TemporaryDirectory() as d:
        res = {}
        for rep in range(P["reps"]):
            for n in (10000, 100000):
                for j in (1, 2):
                    out = os.path.join(d, f"n{n}_j{j}.json")
                    cmd = [os.path.join(REPO, "bin", "yade"), f"-j{j}", "-n", "-x",
                           os.path.join(REPO, "bench", "coupled_cost_scene.py"), f"n={n}", f"out={out}"]
                    p = subprocess.run(cmd, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
                    if p.returncode != 0:
                        raise SystemExit(f"{' '.join(cmd)} failed:\n{p.stdout[-3000:]}")
                    r = json.load(open(out))
                    res.setdefault((n, j), []).append((r["dem_s"], r["wall_s"]))
                    print(n, j, res[(n, j)][-1], flush=True)
    for (n, j), v in res.items():
        dem, wall = [x[0] for x in v], [x[1] for x in v]
        base = res[(n, 1)]
        rows.append(dict(crystals=n, yade_threads=j, dem_s=stats(dem), wall_s=stats(wall),
                         dem_speedup_vs_1=float(np.median([x[0] for x in base]) / np.median(dem)),
                         wall_speedup_vs_1=float(np.median([x[1] for x in base]) / np.median(wall))))
    data["dense"] = dict(command="/usr/bin/python3 bench/study_scaling.py " + " ".join(f"{k}={v}" for k, v in P.items()),
                         date=time.strftime("%Y-%m-%dT%H:%M:%SZ", time.gmtime()),
                         scene="bench/coupled_cost_scene.py: 0.1 mm crystals in a 4000-cell duct, 50 DEM steps per exchange",
                         rows=rows)
    save(JSON, data, "bench/study_scaling.py", P)
    for r in rows:
        print(r)
    raise SystemExit(0)

CONFIGS = [(1, 1), (2, 1), (1, 2), (2, 2)]   # (YADE threads, fluid ranks)
walls = {c: [] for c in CONFIGS}
with tempfile.TemporaryDirectory() as d:
    for rep in range(P["reps"]):
        for j, npr in CONFIGS:   # interleaved, so a drift of the machine hits every configuration
            out = os.path.join(d, f"j{j}_np{npr}")
            cmd = [os.path.join(REPO, "bin", "yade"), f"-j{j}", "-n", "-x", os.path.join(REPO, "yade_scripts", "dtb.py"),
                   f"out={out}", f"t_end={P['t_end']}", f"n_procs={npr}"]
            p = subprocess.run(cmd, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
            if p.returncode != 0:
                raise SystemExit(f"{' '.join(cmd)} failed:\n{p.stdout[-3000:]}")
            with open(os.path.join(out, "run.json")) as fh:
                walls[(j, npr)].append(json.load(fh)["wall_seconds_this_run"])
            print(j, npr, walls[(j, npr)][-1], flush=True)
base = np.median(walls[(1, 1)])
rows = [dict(yade_threads=j, fluid_ranks=npr, wall_s=stats(w), speedup_vs_1x1=float(base / np.median(w)), runs=w)
        for (j, npr), w in walls.items()]
data["dtb"] = dict(command="/usr/bin/python3 bench/study_scaling.py " + " ".join(f"{k}={v}" for k, v in P.items()),
                   date=time.strftime("%Y-%m-%dT%H:%M:%SZ", time.gmtime()), cores=os.cpu_count(),
                   scene="yade_scripts/scenes/dtb_case_I.toml, scale default", rows=rows)
save(JSON, data, "bench/study_scaling.py", P)
for r in rows:
    print(r)
