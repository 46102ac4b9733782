"""The fluid step's stability edge (issue 17, items 1-2): the pipe study (yade_scripts/pipe.py: the
DTB's capillary O-grid, case-I fluid and crystals, laminar PIMPLE with one outer corrector, the
held drag) at fluid steps of increasing fluid Courant number Co = 2 U dt / cell (U the mean
velocity, cell = (volume / cells)^(1/3): the a priori number scaledem/study/limits.py checks),
each for 2 ms of flow after the particle-free precursor at the same step. Per step: whether the
run survived (the solver's floating-point exception ends it), the clean dp at the end of the
precursor against Hagen-Poiseuille's (the O-grid's own error is about 2%) and against the smallest
step's, the largest continuity residual. The largest surviving Co whose clean dp is within 1% of
the smallest step's is the limit (limits.FLUID_COURANT_MAX). Writes bench/fluid_courant.json.
    /usr/bin/python3 bench/fluid_courant.py [dts=2e-5,5e-5,1e-4,2e-4,2.5e-4,3e-4]"""
import json
import math
import os
import subprocess
import sys
import tempfile
import time

import numpy as np

REPO = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
sys.path.insert(0, REPO)
from bench.harness import save  # noqa: E402
from scaledem.geometry.pipe import pipe  # noqa: E402
from scaledem.foamio.foam_fields import read_csv  # noqa: E402
from scaledem.study import scene_file  # noqa: E402
from scaledem.study.scene_tools import parse_args  # noqa: E402

P = parse_args(dict(dts="2e-5,5e-5,1e-4,2e-4,2.5e-4,3e-4"), sys.argv[1:])
S = scene_file.load(os.path.join(REPO, "yade_scripts", "scenes", "pipe.toml"))
R = scene_file.scale(S, "default")
geo = pipe(S["geometry"]["pipe"], scene_file.flow_rate(S), length=R["length"])
cell = (geo.volume / geo.n_cells) ** (1 / 3)
D, mu, Q = S["geometry"]["pipe"]["diameter"], S["fluid"]["mu"], scene_file.flow_rate(S)
dp_hp = 128 * mu * R["length"] * Q / (math.pi * D ** 4)   # Hagen-Poiseuille over the simulated length
work = tempfile.mkdtemp(prefix="fluid_courant_")
rows = []
for dt in [float(x) for x in str(P["dts"]).split(",")]:
    out = os.path.join(work, f"dt_{dt:g}")
    cmd = [os.path.join(REPO, "bin", "yade"), "-n", "-x", os.path.join(REPO, "yade_scripts", "pipe.py"), f"out={out}",
           f"fluid_dt={dt!r}", "t_end=2e-3", f"scales.default.output_dt={dt!r}", "scales.default.vtk_dt=2e-3",
           "scales.default.checkpoint_dt=2e-3"]
    t0 = time.time()
    p = subprocess.run(cmd, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True, timeout=1800)
    row = dict(fluid_dt=dt, courant=2 * geo.mean_velocity * dt / cell, survived=p.returncode == 0, returncode=p.returncode,
               wall_s=time.time() - t0, floating_point_exception="Floating point exception" in open(
                   os.path.join(out, "case", "log.scalePimpleFoam")).read() if os.path.exists(
                   os.path.join(out, "case", "log.scalePimpleFoam")) else None)
    if row["survived"]:
        cpl = read_csv(os.path.join(out, "case", "postProcessing", "coupling.csv"))
        pd = read_csv(os.path.join(out, "case", "postProcessing", "pressureDrop.csv"))
        row.update(clean_dp_over_hagen_poiseuille=float(pd["dp_Pa"][0]) / dp_hp,
                   continuity_local_max=float(np.max(cpl["continuity_local"])))
    rows.append(row)
    print(json.dumps(row), flush=True)
base = rows[0].get("clean_dp_over_hagen_poiseuille")
for r in rows:
    if r["survived"] and base:
        r["clean_dp_over_smallest_step"] = r["clean_dp_over_hagen_poiseuille"] / base
ok = [r["courant"] for r in rows if r["survived"] and abs(r.get("clean_dp_over_smallest_step", 2) - 1) < 0.01]
failed = [r["courant"] for r in rows if not r["survived"]]
save(os.path.join(REPO, "bench", "fluid_courant.json"), dict(
    date=time.strftime("%Y-%m-%dT%H:%M:%SZ", time.gmtime()), cell_m=cell, mean_velocity_m_s=geo.mean_velocity,
    hagen_poiseuille_dp_Pa=dp_hp, runs=rows, largest_stable_courant=max(ok) if ok else None,
    smallest_unstable_courant=min(failed) if failed else None,
    note="one scene (the pipe's O-grid, laminar, 1 outer corrector), one seed; the first step of a run is the precursor's"), "bench/fluid_courant.py", P)
print(f"fluid_courant: stable up to Co {max(ok) if ok else None}, unstable from {min(failed) if failed else None}")
