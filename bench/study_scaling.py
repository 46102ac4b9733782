"""How a study scales its two halves on this machine: YADE's threads (-j) and the fluid's ranks
(n_procs), on the DTB default scene (case I, 5 mm coil). Wall time of the run loop only
(run.json wall_seconds_this_run: no start-up, no precursor), reps repetitions each, median,
min and max; ratios against 1 thread / 1 rank measured in the same run. Writes
bench/study_scaling.json.
    /usr/bin/python3 bench/study_scaling.py [t_end=4e-4] [reps=3]"""
import json
import os
import subprocess
import sys
import tempfile
import time

import numpy as np

REPO = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
sys.path.insert(0, REPO)
from yade_scripts.scene_tools import parse_args  # noqa: E402

P = parse_args(dict(t_end=4e-4, reps=3))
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
rows = [dict(yade_threads=j, fluid_ranks=npr, wall_s=dict(median=float(np.median(w)), min=float(min(w)), max=float(max(w))),
             speedup_vs_1x1=float(base / np.median(w)), runs=w) for (j, npr), w in walls.items()]
with open(os.path.join(REPO, "bench", "study_scaling.json"), "w") as fh:
    json.dump(dict(command="/usr/bin/python3 bench/study_scaling.py " + " ".join(f"{k}={v}" for k, v in P.items()),
                   date=time.strftime("%Y-%m-%dT%H:%M:%SZ", time.gmtime()), cores=os.cpu_count(),
                   scene="yade_scripts/scenes/dtb_case_I.toml, scale default", rows=rows), fh, indent=1)
for r in rows:
    print(r)
