"""The flow at the deposit's pace (issue 13, item 2): the same deposit history replayed by the fluid
solver alone, solved at every step (the transient coupled solve's fluid side) and held between
deposit changes (numerics flow_hold = dpChange, coupling/scalePimpleFoam/flowHold/flowHold.H).

The history comes from a DTB case I capture run (the set-up of bench/deposit_cost.py, seed 1): each
deposit crystal joins at the first particle VTK frame (every 0.5 ms) that holds it. The replay
starts from that run's developed clean flow and feels the deposit as particles at rest (the
deposit model "particles"); crystals in flight are not replayed (the same for both settings).

Measured per setting: dp over time against the transient solve (largest relative difference),
dp at the end, the steps solved, the fluid's wall time. Targets: dp within 2% of the transient
solve; halving dpChange changes dp at the end by under 2%. Writes bench/flow_hold.json.
    /usr/bin/python3 bench/flow_hold.py [t_end=0.02] [holds=0.04,0.02,0.01,0.005] [settle=1e-4]"""
import glob
import json
import os
import re
import shutil
import subprocess
import sys
import tempfile
import time

import numpy as np

REPO = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
sys.path.insert(0, REPO)
from bench.harness import save  # noqa: E402
from bench.deposit_setup import SCENE, dtb_capture_cmd  # noqa: E402
from scaledem.coupling import yadefoam  # noqa: E402
from scaledem.coupling import deposit_file  # noqa: E402
from scaledem.study import scene_file  # noqa: E402
from scaledem.foamio.foam_fields import read_csv  # noqa: E402
from scaledem.study.scene_tools import parse_args  # noqa: E402

P = parse_args(dict(t_end=0.02, holds="0.04,0.02,0.01,0.005", settle=1e-4), sys.argv[1:])
OUT = os.path.join(REPO, "bench", "flow_hold.json")
work = tempfile.mkdtemp(prefix="flow_hold_")


def record_history():
    """A capture run; its deposit crystals with the time each first appears in a VTK frame."""
    import meshio
    out = os.path.join(work, "run")
    cmd = dtb_capture_cmd(out, 1, P["t_end"])
    p = subprocess.run(cmd, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
    if p.returncode != 0:
        raise SystemExit(f"{' '.join(cmd)} failed:\n{p.stdout[-3000:]}")
    dt = scene_file.load(SCENE)["scales"]["default"]["fluid_dt"]
    seen = {}
    for f in sorted(glob.glob(os.path.join(out, "vtk", "particles_*.vtu"))):
        t = int(re.search(r"_(\d+)\.vtu$", f).group(1)) * dt
        m = meshio.read(f)
        dep = m.point_data["region"] >= 0
        for x, r in zip(m.points[dep], m.point_data["radius"][dep]):
            seen.setdefault(tuple(np.round(x, 12)), (t, float(r)))   # captured crystals never move
    rows = sorted((t, x, r) for x, (t, r) in seen.items())
    return out, rows


def replay(run_dir, rows, hold):
    case = os.path.join(work, f"replay_{hold}")
    shutil.rmtree(case, ignore_errors=True)
    os.makedirs(case)
    for d in ("constant", "system", "0"):
        shutil.copytree(os.path.join(run_dir, "case", d), os.path.join(case, d))
    for f in ("depositCrystals",):
        if os.path.exists(os.path.join(case, "constant", f)):
            os.remove(os.path.join(case, "constant", f))
    # ids from 1: the solver keeps per-particle history (virtual mass) in arrays by id
    deposit_file.write_deposit_crystals(case, np.arange(len(rows)) + 1, [r[1] for r in rows], [2 * r[2] for r in rows],
                                    times=[r[0] for r in rows])
    cp = os.path.join(case, "constant", "couplingProperties")
    text, n = re.subn(r"^flowHold\s.*$", f"flowHold {{ dpChange {hold!r}; settle {P['settle']!r}; }};",
                      open(cp).read(), flags=re.M)
    assert n == 1, "couplingProperties has no flowHold entry"
    open(cp, "w").write(text)
    yadefoam.set_control(case, endTime=P["t_end"], writeInterval=10 ** 9)
    t0 = time.time()
    with open(os.path.join(case, "log"), "w") as fh:
        rc = subprocess.call([os.path.join(REPO, "bin", "scalePimpleFoam"), "-case", case], stdout=fh, stderr=subprocess.STDOUT)
    if rc != 0:
        raise SystemExit(f"replay with flowHold {hold} failed; log: {case}/log")
    wall = time.time() - t0
    dp = read_csv(os.path.join(case, "postProcessing", "pressureDrop.csv"))
    c = read_csv(os.path.join(case, "postProcessing", "coupling.csv"))
    return dict(t=dp["time"], dp=dp["dp_Pa"], solved=int(c["fluid_solved"].sum()), steps=len(c["time"]), wall_s=wall)


run_dir, rows = record_history()
ref = replay(run_dir, rows, 0.0)
res = {"command": "/usr/bin/python3 bench/flow_hold.py " + " ".join(f"{k}={v}" for k, v in P.items()),
       "deposit_crystals": len(rows), "history_frames": len({r[0] for r in rows}),
       "transient": dict(dp_start_Pa=float(ref["dp"][0]), dp_end_Pa=float(ref["dp"][-1]), wall_s=ref["wall_s"],
                         steps=ref["steps"]), "held": {}}
holds = [float(h) for h in str(P["holds"]).split(",")]
for h in holds:
    r = replay(run_dir, rows, h)
    assert np.allclose(r["t"], ref["t"])
    dev = np.abs(r["dp"] - ref["dp"]) / ref["dp"]
    res["held"][repr(h)] = dict(max_dp_difference=float(dev.max()), dp_end_Pa=float(r["dp"][-1]),
                                dp_end_difference=float(dev[-1]), solved_fraction=r["solved"] / r["steps"],
                                wall_s=r["wall_s"], speedup=ref["wall_s"] / r["wall_s"])
    print(h, res["held"][repr(h)], flush=True)
for a, b in zip(holds, holds[1:]):
    if abs(b - a / 2) < 1e-12 * a:
        ra, rb = res["held"][repr(a)], res["held"][repr(b)]
        ra["halving_changes_dp_end_by"] = abs(ra["dp_end_Pa"] - rb["dp_end_Pa"]) / rb["dp_end_Pa"]
res["date"] = time.strftime("%Y-%m-%dT%H:%M:%SZ", time.gmtime())
save(OUT, res, "bench/flow_hold.py", P)
print(json.dumps(res, indent=1))
