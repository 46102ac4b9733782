"""A resumed run against uninterrupted ones (issue 13, item 4): DTB case I, the capture set-up of
bench/deposit_cost.py, deposit as the wall layer (crystals in the layer, buried ones archived out
of YADE, agglomerates in flight). Seeds 1-3 run uninterrupted to t_end; seed 1 runs again, is
killed (SIGKILL, whole process group) once it passes t_kill, and resumed (resume=1) to t_end.
Compared at t_end: adhered mass, archived mass, dp and the mass per region; the resumed run must
differ from its own uninterrupted run by less than the spread (max - min) of the 3 seeds.
Writes bench/resume_match.json.
    /usr/bin/python3 bench/resume_match.py [t_end=0.02] [t_kill=0.0105] [model=wallLayer]"""
import json
import os
import signal
import subprocess
import sys
import tempfile
import time

import numpy as np

REPO = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
sys.path.insert(0, REPO)
from bench.harness import save  # noqa: E402
from bench.deposit_setup import dtb_capture_cmd  # noqa: E402
from scaledem.foamio.foam_fields import read_csv, region_names  # noqa: E402
from scaledem.study.scene_tools import parse_args  # noqa: E402

P = parse_args(dict(t_end=0.02, t_kill=0.0105, model="wallLayer"), sys.argv[1:])
OUT = os.path.join(REPO, "bench", "resume_match.json")
work = tempfile.mkdtemp(prefix="resume_match_")


def cmd(out, seed, extra=()):
    return dtb_capture_cmd(out, seed, P["t_end"], f"deposit.model={P['model']}", *extra)


def finish(out, seed, extra=()):
    p = subprocess.run(cmd(out, seed, extra), stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
    if p.returncode != 0:
        raise SystemExit(f"run {out} failed:\n{p.stdout[-3000:]}")
    return p.stdout


def end_state(out):
    s = read_csv(os.path.join(out, "series.csv"))
    r = read_csv(os.path.join(out, "regions.csv"))
    regions = {k: float(r[k][-1]) for k in region_names(r)}
    return dict(t=float(s["t"][-1]), adhered_mass_kg=float(s["adhered_mass_kg"][-1]),
                archived_mass_kg=float(s["archived_mass_kg"][-1]), dp_Pa=float(s["dp_Pa"][-1]),
                n_rows=len(s["t"]), rows_unique=bool(len(np.unique(s["t"])) == len(s["t"])), regions=regions)


runs = {}
for seed in (1, 2, 3):
    out = os.path.join(work, f"seed{seed}")
    finish(out, seed)
    runs[f"seed {seed}"] = end_state(out)
    print(seed, runs[f"seed {seed}"], flush=True)

# seed 1 again, killed past t_kill, then resumed
out = os.path.join(work, "resumed")
p = subprocess.Popen(cmd(out, 1), stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL, start_new_session=True)
t_killed = None
while p.poll() is None:
    time.sleep(0.5)
    try:
        t = read_csv(os.path.join(out, "series.csv"))["t"]
    except (OSError, KeyError, ValueError, IndexError):
        continue
    if len(t) and t[-1] >= P["t_kill"]:
        os.killpg(p.pid, signal.SIGKILL)
        p.wait()
        t_killed = float(t[-1])
if t_killed is None:
    raise SystemExit("the run to interrupt finished before t_kill")
ckpt = json.load(open(os.path.join(out, "checkpoint.json")))["t"]
finish(out, 1, ["resume=1"])
runs["seed 1 resumed"] = dict(end_state(out), killed_at_t=t_killed, resumed_from_t=ckpt)

seeds = [runs[f"seed {s}"] for s in (1, 2, 3)]
res = runs["seed 1 resumed"]
compare = {}
for key in ("adhered_mass_kg", "archived_mass_kg", "dp_Pa"):
    v = [s[key] for s in seeds]
    compare[key] = dict(resumed=res[key], uninterrupted=v[0], difference=abs(res[key] - v[0]),
                        seed_spread=max(v) - min(v), within_spread=abs(res[key] - v[0]) <= max(v) - min(v))
for name in seeds[0]["regions"]:
    v = [s["regions"][name] for s in seeds]
    compare[f"region {name}"] = dict(resumed=res["regions"][name], uninterrupted=v[0],
                                     difference=abs(res["regions"][name] - v[0]), seed_spread=max(v) - min(v),
                                     within_spread=abs(res["regions"][name] - v[0]) <= max(v) - min(v))
doc = {"command": "/usr/bin/python3 bench/resume_match.py " + " ".join(f"{k}={v}" for k, v in P.items()),
       "runs": runs, "compare": compare, "all_within_spread": all(c["within_spread"] for c in compare.values()),
       "date": time.strftime("%Y-%m-%dT%H:%M:%SZ", time.gmtime())}
save(OUT, doc, "bench/resume_match.py", P)
print(json.dumps(doc, indent=1))
