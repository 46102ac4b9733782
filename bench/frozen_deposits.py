"""Frozen deposits: effect on the result and on the cost. The ledger scene of the tests
(injection into a duct, wall adhesion, outflow; DEM only) with strong adhesion, freezing off and
on, one factor changed, for several injector seeds; per seed the adhered-mass change and the
speed-up (the same scene and simulated time: the same work), then median, min and max. Wall time
is the scene's run loop (no start-up). Writes bench/frozen_deposits.json.
    /usr/bin/python3 bench/frozen_deposits.py [steps=60000] [seeds=1,2,3]"""
import json
import os
import sys
import time

REPO = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
sys.path.insert(0, REPO)
from scaledem.study.scene_tools import parse_args  # noqa: E402
from bench.harness import save, spread  # noqa: E402
from bench.harness import run_yade_json  # noqa: E402

P = parse_args(dict(steps=60000, f_adh=50.0, vz=0.0, vx=0.05, rest_duration=2e-5, seeds="1,2,3"))


def run(freeze, seed):
    return run_yade_json("tests/dem_cases.py", ["ledger", f"steps={P['steps']}", "v=2e-6", f"f_adh={P['f_adh']}", "r=10e-6",
                                                 "E=1e7", f"vz={P['vz']}", f"vx={P['vx']}", f"freeze={freeze}",
                                                 f"rest_duration={P['rest_duration']}", f"seed={seed}"])



per_seed = []
for seed in [int(s) for s in str(P["seeds"]).split(",")]:
    off, on = run(False, seed), run(True, seed)
    per_seed.append(dict(
        seed=seed, freeze_off=dict(adhered_mass=off["adhered"][1], adhered_count=off["adhered"][0], wall_s=off["wall_seconds"]),
        freeze_on=dict(adhered_mass=on["adhered"][1], adhered_count=on["adhered"][0], wall_s=on["wall_seconds"],
                       frozen=on["frozen"], thawed=on["thawed"]),
        adhered_mass_change=on["adhered"][1] / off["adhered"][1] - 1 if off["adhered"][1] else None,
        speedup=off["wall_seconds"] / on["wall_seconds"]))
    print(json.dumps(per_seed[-1]), flush=True)
res = dict(command="/usr/bin/python3 bench/frozen_deposits.py " + " ".join(f"{k}={v}" for k, v in P.items()),
           date=time.strftime("%Y-%m-%dT%H:%M:%SZ", time.gmtime()),
           scene="tests/dem_cases.py ledger: 20 um spheres injected into a duct, f_adh=%g, 1 thread" % P["f_adh"],
           adhered_mass_change=spread(r["adhered_mass_change"] for r in per_seed),
           speedup=spread(r["speedup"] for r in per_seed), frozen_at_end=spread(r["freeze_on"]["frozen"] for r in per_seed),
           per_seed=per_seed)
save(os.path.join(REPO, "bench", "frozen_deposits.json"), res, "bench/frozen_deposits.py", P)
print(json.dumps(res, indent=1))
