"""Contact-law speed: particle-steps per second of the settling-and-packing scene with 1e3, 1e4
and 1e5 spheres, our law against YADE's stock Law2_ScGeom_FrictPhys_CundallStrack (same scene,
same run, alternated A B A B, medians and the median of pairwise ratios), and against LIGGGHTS
(hooke) on the equivalent scene. One thread each. Writes bench/contact_law_speed.json.
    /usr/bin/python3 bench/contact_law_speed.py [reps=3]"""
import json
import os
import statistics
import subprocess
import sys
import time

REPO = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
sys.path.insert(0, REPO)
from yade_scripts.scene_tools import parse_args  # noqa: E402
from bench.yade_json import run_yade_json  # noqa: E402

P = parse_args(dict(reps=3, sizes="1000,10000,100000"))
STEPS = {1000: 20000, 10000: 2000, 100000: 200}


def yade(law, n, steps):
    return run_yade_json("bench/contact_law_scene.py", [f"law={law}", f"n={n}", f"steps={steps}"])


def liggghts(n, steps):
    p = subprocess.run(["/usr/bin/python3", os.path.join(REPO, "bench", "liggghts_scene.py"), f"n={n}", f"steps={steps}"],
                       stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
    if p.returncode != 0:
        raise SystemExit(f"liggghts scene failed:\n{p.stdout[-2000:]}")
    return json.loads(p.stdout.strip().splitlines()[-1])


rows = []
for n in [int(s) for s in P["sizes"].split(",")]:
    steps = STEPS.get(n, max(100, 2 * 10 ** 7 // n))
    ours, stock, ratios, lig = [], [], [], []
    for _ in range(P["reps"]):
        a = yade("ours", n, steps)
        b = yade("stock", n, steps)
        ours.append(a["particle_steps_per_s"])
        stock.append(b["particle_steps_per_s"])
        ratios.append(a["particle_steps_per_s"] / b["particle_steps_per_s"])
        lig.append(liggghts(n, steps)["particle_steps_per_s"])
    row = dict(n=n, steps=steps, ours_psps=statistics.median(ours), stock_psps=statistics.median(stock),
               liggghts_psps=statistics.median(lig), ours_over_stock=statistics.median(ratios),
               ours_over_liggghts=statistics.median(ours) / statistics.median(lig),
               runs=dict(ours=ours, stock=stock, liggghts=lig), contacts_ours=a["contacts"], contacts_stock=b["contacts"])
    rows.append(row)
    print(json.dumps(row))
res = dict(command="/usr/bin/python3 bench/contact_law_speed.py reps=%d sizes=%s" % (P["reps"], P["sizes"]),
           date=time.strftime("%Y-%m-%dT%H:%M:%SZ", time.gmtime()), threads=1,
           scene="lattice of spheres settling into a box of 5 Box walls, E=1e7 Pa, e=0.3, mu=0.7, r=1 mm, no damping",
           target="ours within 15% of stock (ours_over_stock >= 0.85)", rows=rows)
with open(os.path.join(REPO, "bench", "contact_law_speed.json"), "w") as fh:
    json.dump(res, fh, indent=1)
