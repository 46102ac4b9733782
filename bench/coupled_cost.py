"""Coupled run cost: wall time of a run of exchanges (50 DEM steps each) with 1e3, 1e4 and 1e5
crystals, split into DEM (YADE's engines without the coupling one), exchange (YADE blocked in
FoamCoupling: packing, MPI, the fluid's particle search and force models) and the fluid's PIMPLE
step (which runs while YADE does its DEM steps), for both void-fraction models. The number of
exchanges makes every timed run last at least 10 s; medians, min and max of `reps` (>= 5) runs.
Writes bench/coupled_cost.json.
    /usr/bin/python3 bench/coupled_cost.py [reps=5] [sizes=1000,10000,100000]"""
import json
import os
import sys
import time

REPO = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
sys.path.insert(0, REPO)
from scaledem.study.scene_tools import parse_args  # noqa: E402
from bench.harness import save, spread  # noqa: E402
from bench.harness import run_yade_json  # noqa: E402

P = parse_args(dict(reps=5, sizes="1000,10000,100000", sub=50))
# exchanges per size: >= 10 s of timed run (measured 14 ms, 50 ms and ~1 s per exchange)
EXCHANGES = {1000: 800, 10000: 220, 100000: 20}

rows = []
for n in [int(s) for s in P["sizes"].split(",")]:
    for vf in ("diffusionKernel", "centreCell"):
        ex = EXCHANGES.get(n, max(20, 8 * 10 ** 5 // n))
        runs = [run_yade_json("bench/coupled_cost_scene.py", [f"n={n}", f"void_fraction={vf}", f"sub={P['sub']}",
                                                               f"exchanges={ex}"])
                for _ in range(P["reps"])]
        row = dict(n=n, void_fraction=vf, exchanges=ex, dem_steps_per_exchange=P["sub"], reps=P["reps"],
                   exchange_fraction=spread(r["exchange_s"] / r["wall_s"] for r in runs),
                   dem_fraction=spread(r["dem_s"] / r["wall_s"] for r in runs),
                   fluid_fraction_overlapped=spread(r["fluid_s"] / r["wall_s"] for r in runs),
                   fluid_locate_s=spread(r["fluid_side"]["t_locate_s"] for r in runs),
                   fluid_forces_s=spread(r["fluid_side"]["t_forces_s"] for r in runs),
                   **{k: spread(r[k] for r in runs) for k in ("wall_s", "dem_s", "exchange_s", "fluid_s")})
        rows.append(row)
        print(json.dumps(row), flush=True)
out = dict(command="/usr/bin/python3 bench/coupled_cost.py " + " ".join(f"{k}={v}" for k, v in P.items()),
           date=time.strftime("%Y-%m-%dT%H:%M:%SZ", time.gmtime()), cells=4000, reps=P["reps"],
           target="exchange at most 10% of wall time at 1e4 particles", rows=rows)
save(os.path.join(REPO, "bench", "coupled_cost.json"), out, "bench/coupled_cost.py", P)
