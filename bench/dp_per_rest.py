"""What one crystal at rest on the wall adds to the DTB piece's dp, and what that means for reading
the seed's B from a short run (issue 15, deliverable 1).

The calibration surrogate's fluid case (the scene's [calibration] scale and fixed entries: its mesh,
force models and developed clean flow, from a run of one fluid step) is replayed by the solver alone
while crystals at rest join it in batches (constant/depositHistory: the deposit as the fluid feels it
in a run, particles at rest with the run's force models), placed uniformly by area over the adhesive
wall (past the entrance and the wall range beyond it), touching it. dp is read on each batch's
plateau (the mean over its second half, the flow having settled over the first); the dp per crystal
is the slope of dp against the count, per placement seed. Reference: a sphere resting on a wall in
the shear flow u = G y feels 1.7005 x 6 pi mu a^2 G (Goldman, Cox & Brenner 1967), i.e. adds that
over the section to dp, with the clean pipe's wall shear 8 U / D. That is Stokes flow; at the
centre's velocity G a the crystal's Reynolds number is about 18, where the standard drag curve is
about twice Stokes' (given beside it: context, not a check).

From it: the crystals at rest per second that the seed's growth needs on this piece (its B as a
rate c, scaledem/analysis/calibrate.rate_as_B, times the clean dp, over the dp per crystal), the events per
seed a 95% interval within the target's tolerance needs from 3 seeds
(scaledem/analysis/calibrate.events_for_interval), hence the flow time per evaluation, and, at the wall time
per flow time of the scene's profile runs (its calibration.json), the hours per evaluation.
    /usr/bin/python3 bench/dp_per_rest.py [case=I] [batches=100,100,200,200] [steps=60] [seeds=1,2,3]
Writes bench/dp_per_rest.json."""
import json
import os
import shutil
import subprocess
import sys
import tempfile
import time

import numpy as np

REPO = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
sys.path.insert(0, REPO)
from bench.harness import save  # noqa: E402
from scaledem.coupling import yadefoam  # noqa: E402
from scaledem.coupling import deposit_file  # noqa: E402
from scaledem.geometry.coil import coil  # noqa: E402
from scaledem.geometry.interface import points_on_walls  # noqa: E402
from scaledem.analysis.calibrate import events_for_interval, rate_as_B  # noqa: E402
from scaledem.foamio.foam_fields import read_csv  # noqa: E402
from scaledem.physics import wall_drag  # noqa: E402
from scaledem.study import scene_file  # noqa: E402
from scaledem.study.scene_tools import parse_args  # noqa: E402

P = parse_args(dict(case="I", batches="100,100,200,200", steps=60, seeds="1,2,3"), sys.argv[1:])
SCENE = os.path.join(REPO, "yade_scripts", "scenes", f"dtb_case_{P['case']}.toml")
OUT = os.path.join(REPO, "bench", "dp_per_rest.json")


def surrogate():
    """The scene with its calibration's fixed entries, the surrogate's scale, and a run of one fluid
    step of it at the profile's first value (its case: mesh, models, the developed clean flow in 0/)."""
    S0 = scene_file.load(SCENE)
    C = S0.get("calibration")
    if C is None:
        raise SystemExit(f"{SCENE} has no [calibration]: the surrogate is what this bench measures")
    fixed = dict(x.split("=", 1) for x in C["fixed"])
    S = scene_file.load(SCENE, fixed)
    R = scene_file.scale(S, C["scale"])
    out = os.path.join(work, "run")
    cmd = [os.path.join(REPO, "bin", "yade"), "-n", "-x", os.path.join(REPO, "yade_scripts", "dtb.py"), f"scene={SCENE}",
           f"scale={C['scale']}", f"out={out}", f"t_end={R['fluid_dt']!r}", *C["fixed"],
           f"{C['parameter']}={C['values'][0]!r}"]   # the DEM is as in an evaluation (the fluid case is the same for any)
    p = subprocess.run(cmd, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
    if p.returncode != 0:
        raise SystemExit(f"{' '.join(cmd)} failed:\n{p.stdout[-3000:]}")
    return S, C, R, out


def wall_points(S, R, n, seed):
    """n crystal centres at rest on the adhesive wall of the piece, uniform by area."""
    geo = coil(S["geometry"]["coil"], scene_file.flow_rate(S), length=R["length"])
    d = S["crystals"]["d"]
    tris = np.asarray(geo.wall_triangles()[0], float)
    entrance, _ = geo.entrance_walls(scene_file.entrance_wall_length(S))
    return points_on_walls(tris[~entrance], n, np.random.default_rng(seed), offset=d / 2)


def replay(run_dir, S, R, counts, seed):
    """dp on each plateau: clean, then after each batch of crystals at rest has joined."""
    case = os.path.join(work, f"seed{seed}")
    shutil.rmtree(case, ignore_errors=True)
    os.makedirs(case)
    for sub in ("constant", "system", "0"):
        shutil.copytree(os.path.join(run_dir, "case", sub), os.path.join(case, sub))
    for f in ("depositCrystals", "depositHistory"):
        if os.path.exists(os.path.join(case, "constant", f)):
            os.remove(os.path.join(case, "constant", f))
    dt, steps, d = R["fluid_dt"], int(P["steps"]), S["crystals"]["d"]
    n = int(sum(counts))
    x = wall_points(S, R, n, seed)
    joins = np.repeat([(b + 1) * steps * dt + 0.5 * dt for b in range(len(counts))], counts)
    # ids from 1: the solver keeps per-particle history (virtual mass) in arrays by id
    deposit_file.write_deposit_crystals(case, np.arange(n) + 1, x, np.full(n, d), times=joins)
    yadefoam.set_control(case, endTime=(len(counts) + 1) * steps * dt, writeInterval=10 ** 9)
    t0 = time.time()
    with open(os.path.join(case, "log"), "w") as fh:
        rc = subprocess.call([os.path.join(REPO, "bin", "scalePimpleFoam"), "-case", case], stdout=fh, stderr=subprocess.STDOUT)
    if rc != 0:
        raise SystemExit(f"replay seed {seed} failed; log: {case}/log")
    dp = read_csv(os.path.join(case, "postProcessing", "pressureDrop.csv"))["dp_Pa"]
    if len(dp) != (len(counts) + 1) * steps:
        raise SystemExit(f"replay seed {seed}: {len(dp)} fluid steps, expected {(len(counts) + 1) * steps}")
    plateaus = [float(dp[b * steps + steps // 2:(b + 1) * steps].mean()) for b in range(len(counts) + 1)]
    return dict(count=[0] + [int(c) for c in np.cumsum(counts)], dp_Pa=plateaus, wall_s=time.time() - t0,
                plateau_sd_Pa=[float(dp[b * steps + steps // 2:(b + 1) * steps].std()) for b in range(len(counts) + 1)])


try:
    counts = [int(c) for c in str(P["batches"]).split(",")]
    seeds = [int(s) for s in str(P["seeds"]).split(",")]
except ValueError:
    raise SystemExit(f"dp_per_rest: batches and seeds are comma-separated integers (got batches={P['batches']}, "
                     f"seeds={P['seeds']})")
if min(counts) < 1 or len(counts) < 2 or P["steps"] < 4:
    raise SystemExit(f"dp_per_rest: batches needs at least 2 counts >= 1 (got {P['batches']}) and steps >= 4 "
                     f"(got {P['steps']}): the slope is read over the plateaus")
if not os.path.exists(SCENE):
    raise SystemExit(f"dp_per_rest: case={P['case']}: no scene file {SCENE}")
work = tempfile.mkdtemp(prefix="dp_per_rest_")
S, C, R, run_dir = surrogate()
res = {"command": "/usr/bin/python3 bench/dp_per_rest.py " + " ".join(f"{k}={v}" for k, v in P.items()),
       "scene": os.path.relpath(SCENE, REPO), "surrogate": dict(scale=C["scale"], fixed=C["fixed"], length_m=R["length"]),
       "replays": {}}
slopes = []
for s in seeds:
    r = replay(run_dir, S, R, counts, s)
    r["dp_per_crystal_Pa"] = float(np.polyfit(r["count"], r["dp_Pa"], 1)[0])
    r["increments_per_crystal_Pa"] = [float(x) for x in np.diff(r["dp_Pa"]) / np.asarray(counts)]
    res["replays"][f"seed {s}"] = r
    slopes.append(r["dp_per_crystal_Pa"])
    print(f"seed {s}: {r['dp_per_crystal_Pa']:.4g} Pa per crystal; plateaus {r['dp_Pa']}", flush=True)

# the reference: a resting sphere in the clean pipe's wall shear, times the DTB's drag fraction
rho, mu = S["fluid"]["rho"], S["fluid"]["mu"]
D, d = S["geometry"]["coil"]["inner_diameter"], S["crystals"]["d"]
U = scene_file.flow_rate(S) / (np.pi / 4 * D ** 2)
G = 8 * U / D
F_gcb = wall_drag(mu, d / 2, G)[0]
dp_gcb = F_gcb / (np.pi / 4 * D ** 2)
Re_a = rho * G * d / 2 * d / mu        # the crystal's Reynolds number at its centre's velocity G a: not creeping flow
A_piece = float(np.mean([r["dp_Pa"][0] for r in res["replays"].values()]))
per = float(np.mean(slopes))
T = S["seed_fit"]["t_fit"]
c_seed = S["seed_fit"]["B"] / rate_as_B(1.0, T)          # the seed's B as a relative rate [1/s]
rests_per_s = c_seed * A_piece / per
tol = 0.10                                              # issue 15's target: within 10% of the seed's B
N = events_for_interval(tol, 3)
flow_s = N / rests_per_s
cal = os.path.join(REPO, "results", f"dtb_calibrate_{P['case']}", "calibration.json")
cost = None
if os.path.exists(cal):
    ev = json.load(open(cal))["evaluations"].values()
    per_flow = sorted(e["wall_s"] / e["t_dep_end_s"] for e in ev)
    cost = dict(source=os.path.relpath(cal, REPO), wall_s_per_flow_s=[per_flow[0], float(np.median(per_flow)), per_flow[-1]],
                hours_per_evaluation=[flow_s * x / 3600 for x in (per_flow[0], float(np.median(per_flow)), per_flow[-1])])
res["summary"] = dict(
    clean_dp_Pa=A_piece, dp_per_crystal_Pa=per, dp_per_crystal_sd_Pa=float(np.std(slopes, ddof=1)) if len(slopes) > 1 else None,
    stokes_goldman_cox_brenner_Pa=dp_gcb, wall_shear_8U_over_D=G, ratio_to_stokes=per / dp_gcb,
    centre_Re=Re_a, drag_curve_factor_at_centre_Re=1 + 0.15 * Re_a ** 0.687,
    seed_rate_per_s=c_seed, seed_rise_Pa_per_s=c_seed * A_piece, rests_per_s_for_the_seeds_B=rests_per_s,
    events_per_seed_for_10pct_from_3_seeds=N, flow_s_per_evaluation=flow_s, cost=cost)
res["date"] = time.strftime("%Y-%m-%dT%H:%M:%SZ", time.gmtime())
save(OUT, res, "bench/dp_per_rest.py", P)
print(json.dumps(res["summary"], indent=1))
shutil.rmtree(work, ignore_errors=True)
