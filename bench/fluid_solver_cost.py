"""Per-step cost of our solver with no particles against stock /usr/bin/pimpleFoam on the same
mesh, schemes and tolerances (alternated A B A B, medians of the per-step ExecutionTime).
Writes bench/fluid_solver_cost.json.
    /usr/bin/python3 bench/fluid_solver_cost.py [reps=3] [steps=100]"""
import json
import os
import re
import statistics
import subprocess
import sys
import tempfile
import time

REPO = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
sys.path.insert(0, REPO)
from bench.harness import save  # noqa: E402
from scaledem.coupling import yadefoam  # noqa: E402
from scaledem.foamio import case as foam_case  # noqa: E402
from scaledem.geometry.tube import Straight, Tube  # noqa: E402
from scaledem.study.scene_tools import parse_args  # noqa: E402

P = parse_args(dict(reps=3, steps=100, dt=2e-5))
rho, mu, U, D, L = 934.8, 2.13e-4, 0.849, 0.5e-3, 20e-3
tube = Tube(Straight(L), D / 2, n_core=6, n_ring=4, cell_length=0.05e-3)


def run(exe, case):
    import shutil
    for t in os.listdir(case):  # always start from 0
        if t != "0" and t.replace(".", "").replace("e-", "").isdigit():
            shutil.rmtree(os.path.join(case, t))
    p = subprocess.run([exe, "-case", case], stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True,
                       env=foam_case.foam_environment())
    if p.returncode != 0:
        raise SystemExit(f"{exe} failed:\n{p.stdout[-2000:]}")
    t = [float(x) for x in re.findall(r"ExecutionTime = ([0-9.eE+-]+) s", p.stdout)]
    return (t[-1] - t[0]) / (len(t) - 1)


with tempfile.TemporaryDirectory() as d:
    case = yadefoam.prepare_case("conduit", os.path.join(d, "c"), tube, yadefoam.case_values(
        rho=rho, mu=mu, initial_U=tube.poiseuille(tube.cell_centres(), U), inlet_U=lambda t: t.inlet_profile(U),
        end_time=P["steps"] * P["dt"], fluid_dt=P["dt"], write_interval=10 ** 6,
        force_models={"MorsiAlexanderDrag": {}}))
    ours_exe = os.path.join(REPO, "bin", "scalePimpleFoam")
    ours, stock, ratio = [], [], []
    for _ in range(P["reps"]):
        a, b = run(ours_exe, case), run("/usr/bin/pimpleFoam", case)
        ours.append(a)
        stock.append(b)
        ratio.append(a / b)
res = dict(command="/usr/bin/python3 bench/fluid_solver_cost.py reps=%d steps=%d" % (P["reps"], P["steps"]),
           date=time.strftime("%Y-%m-%dT%H:%M:%SZ", time.gmtime()), cells=tube.n_cells, steps=P["steps"],
           ours_s_per_step=statistics.median(ours), stock_s_per_step=statistics.median(stock),
           ours_over_stock=statistics.median(ratio), runs=dict(ours=ours, stock=stock), target="at most 1.2")
save(os.path.join(REPO, "bench", "fluid_solver_cost.json"), res, "bench/fluid_solver_cost.py", P)
print(json.dumps(res, indent=1))
