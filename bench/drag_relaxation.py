"""The exchange interval each drag coupling allows (issue 13, item 3): a sphere settling at Re 5
(tests/fluid_cases.py settling: drag and pressure gradient, the density from the Morsi-Alexander
table) with the exchange interval a multiple of its relaxation time m/beta, for the held force
(the fluid's force of an exchange held until the next) and the relaxed drag (yade_plugin/RelaxedDrag:
the drag beta (u_f - u_p) applied each DEM step, semi-implicitly, the fluid feeling its mean).
Per run: the terminal velocity's error against Morsi-Alexander, the velocity's spread over the last
quarter (settled or oscillating), whether it diverged. The largest interval within 3% is what each
coupling allows. The particle Courant number of the largest interval is reported too: the relaxed
drag uses the fluid velocity of the exchange, stale once a crystal crosses cells.
Writes bench/drag_relaxation.json.
    /usr/bin/python3 bench/drag_relaxation.py [ratios=0.1,0.3,1,2,3,10,30]"""
import json
import os
import subprocess
import sys
import tempfile
import time

import numpy as np

REPO = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
sys.path.insert(0, REPO)
sys.path.insert(0, os.path.join(REPO, "tests"))
from references import cd_morsi_alexander  # noqa: E402
from bench.harness import save  # noqa: E402
from scaledem.physics import STANDARD_GRAVITY as G  # noqa: E402
from scaledem.study.scene_tools import parse_args  # noqa: E402

P = parse_args(dict(ratios="0.1,0.3,1,2,3,10,30"), sys.argv[1:])
OUT = os.path.join(REPO, "bench", "drag_relaxation.json")
work = tempfile.mkdtemp(prefix="drag_relaxation_")
Re, rho, mu, d = 5.0, 1000.0, 1e-3, 1e-3
vt = Re * mu / (rho * d)
rho_p = rho + 0.75 * rho * cd_morsi_alexander(Re) * vt ** 2 / (G * d)
tau = rho_p * np.pi / 6 * d ** 3 / (np.pi / 8 * mu * d * cd_morsi_alexander(Re) * Re)
cell = 10e-3   # the settling box's cells (tests/fluid_cases.py: 60 mm / 6)


def run(coupling, ratio):
    out = os.path.join(work, f"{coupling}_{ratio}")
    dt = ratio * tau
    steps = int(np.ceil(12 * tau / dt)) + 4
    cmd = [os.path.join(REPO, "bin", "yade"), "-n", "-x", os.path.join(REPO, "tests", "fluid_cases.py"), "settling",
           f"out={out}", f"rho_p={rho_p!r}", f"fluid_dt={dt!r}", f"fluid_steps={steps}",
           "forces=MorsiAlexanderDrag,pressureGradient", f"drag_coupling={coupling}", "dem_sub=1"]
    t0 = time.time()
    p = subprocess.run(cmd, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
    wall = time.time() - t0
    if p.returncode != 0:
        return dict(completed=False, log=p.stdout[-500:], wall_s=wall)
    v = -np.array(json.load(open(os.path.join(out, "result.json")))["vel"])[:, 0]
    tail = v[int(0.75 * len(v)):]
    diverged = bool(not np.isfinite(v).all() or np.abs(v).max() > 10 * vt)
    return dict(completed=True, exchange_interval_s=dt, steps=steps, v_end=float(tail.mean()),
                error=float(abs(tail.mean() - vt) / vt), spread=float(tail.std() / vt), diverged=diverged,
                within_3pct=bool(not diverged and abs(tail.mean() - vt) < 0.03 * vt and tail.std() < 0.003 * vt),
                particle_courant=float(np.abs(v).max() * dt / cell), wall_s=wall)


res = {"command": "/usr/bin/python3 bench/drag_relaxation.py " + " ".join(f"{k}={v}" for k, v in P.items()),
       "Re": Re, "terminal_velocity_m_s": vt, "relaxation_time_s": tau, "runs": {}}
ratios = [float(r) for r in str(P["ratios"]).split(",")]
for coupling in ("held", "relaxed"):
    for r in ratios:
        res["runs"][f"{coupling} {r:g}"] = x = run(coupling, r)
        print(coupling, r, {k: v for k, v in x.items() if k != "log"}, flush=True)
for coupling in ("held", "relaxed"):
    ok = [r for r in ratios if res["runs"][f"{coupling} {r:g}"].get("within_3pct")]
    res[f"largest_interval_{coupling}_over_tau"] = max(ok) if ok else None
res["date"] = time.strftime("%Y-%m-%dT%H:%M:%SZ", time.gmtime())
save(OUT, res, "bench/drag_relaxation.py", P)
print(json.dumps({k: v for k, v in res.items() if k != "runs"}, indent=1))
