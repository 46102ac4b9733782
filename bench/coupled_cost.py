"""Coupled run cost: wall time of 20 exchanges (50 DEM steps each) with 1e3, 1e4 and 1e5 crystals,
split into DEM (YADE's engines without the coupling one), exchange (YADE blocked in FoamCoupling:
packing, MPI, the fluid's particle search and force models) and the fluid's PIMPLE step (which
runs while YADE does its DEM steps), for both void-fraction models. Medians of `reps` runs.
Writes bench/coupled_cost.json.
    /usr/bin/python3 bench/coupled_cost.py [reps=3] [sizes=1000,10000,100000]"""
import json
import os
import statistics
import sys
import time

REPO = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
sys.path.insert(0, REPO)
from yade_scripts.scene_tools import parse_args  # noqa: E402
from bench.yade_json import run_yade_json  # noqa: E402

P = parse_args(dict(reps=3, sizes="1000,10000,100000", sub=50))
rows = []
for n in [int(s) for s in P["sizes"].split(",")]:
    for vf in ("diffusionKernel", "centreCell"):
        runs = [run_yade_json("bench/coupled_cost_scene.py", [f"n={n}", f"void_fraction={vf}", f"sub={P['sub']}"])
                for _ in range(P["reps"])]
        med = {k: statistics.median(r[k] for r in runs) for k in ("wall_s", "dem_s", "exchange_s", "fluid_s")}
        row = dict(n=n, void_fraction=vf, exchanges=runs[0]["params"]["exchanges"], dem_steps_per_exchange=P["sub"],
                   exchange_fraction=statistics.median(r["exchange_s"] / r["wall_s"] for r in runs),
                   dem_fraction=statistics.median(r["dem_s"] / r["wall_s"] for r in runs),
                   fluid_fraction_overlapped=statistics.median(r["fluid_s"] / r["wall_s"] for r in runs),
                   fluid_locate_s=statistics.median(r["fluid_side"]["t_locate_s"] for r in runs),
                   fluid_forces_s=statistics.median(r["fluid_side"]["t_forces_s"] for r in runs), **med)
        rows.append(row)
        print(json.dumps(row), flush=True)
out = dict(command="/usr/bin/python3 bench/coupled_cost.py " + " ".join(f"{k}={v}" for k, v in P.items()),
           date=time.strftime("%Y-%m-%dT%H:%M:%SZ", time.gmtime()), cells=4000, reps=P["reps"],
           target="exchange at most 10% of wall time at 1e4 particles", rows=rows)
with open(os.path.join(REPO, "bench", "coupled_cost.json"), "w") as fh:
    json.dump(out, fh, indent=1)
