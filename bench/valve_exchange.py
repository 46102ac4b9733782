"""The exchange interval and the DEM step the valve allows (issue 16, item 2). The crystals relax in
tau = 3.75e-5 s, far below the seed's fluid step of 1e-2 s; with the relaxed drag (implicit, the
drag's beta and u_f of the last exchange applied at every DEM step) the question is how far the
fluid may fall behind the crystals (the exchange interval fluid_dt) and how long a DEM step may be
(numerics flight_safety: the step in relaxation times, capped by the capture's swept limit).

Each variant runs the default scale's sector (coarse mesh, parcels of `weight`) to t_end, seed 1,
from the same particle-free precursor; crystals are matched by id (the same injection sequence).
Error against the reference (fluid_dt 3.125e-4 s = 8.3 tau, flight_safety 0.3): the median, 95th
percentile and largest distance between a crystal's positions at t_end, also in units of the wall
capture range delta_pw; the crystals counted in the annulus, ports and bore; wall time; whether the
p95 error is within CRITERION (r + delta_pw) (about 10% of an interception capture).
Every variant holds the flow (the scene's flow_hold: the precursor's field, since a sparse deposit
never changes dp by 1%); a key with a third field "fluid_dt:flight_safety:flow_hold" runs that
flow_hold (0: the flow solved at every step), and its distance from its held twin
("fluid_dt:flight_safety") is the held flow's error on the valve (the laminar flow is not quite
steady: the clean dp still moves by ~2% over the precursor's last 10 s).
Writes bench/valve_exchange.json (resumes: finished variants are kept).
    /usr/bin/python3 bench/valve_exchange.py [t_end=1.5] [weight=1000]
        [variants=3.125e-4:0.3,3.125e-4:1,3.125e-4:3,1e-3:3,3.125e-3:3,1e-2:3,1e-3:3:0]"""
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
from bench.harness import Record  # noqa: E402
from scaledem.physics import relaxation_time  # noqa: E402
from scaledem.study import scene_file  # noqa: E402
from scaledem.study.scene_tools import parse_args  # noqa: E402

SCENE = os.path.join(REPO, "yade_scripts", "scenes", "ssv.toml")
REFERENCE = "3.125e-4:0.3"
CRITERION = 0.05
# a crystal is captured when it comes within r + delta_pw of a wall; with the flow's shear near
# the wall the flux of those is ~ (r + delta_pw)^2, so a position error e moves the captured
# fraction by ~2 e / (r + delta_pw): 0.05 of it is about 10%


def where(pos, g):
    """Crystals in the annulus, the ports (between the bore and the housing) and the bore."""
    r = np.hypot(pos[:, 0], pos[:, 1])
    return dict(annulus=int((r > g["housing_od"] / 2).sum()),
                ports=int(((r <= g["housing_od"] / 2) & (r > g["bore_diameter"] / 2)).sum()),
                bore=int((r <= g["bore_diameter"] / 2).sum()))


def run(key, P, folder):
    fluid_dt, flight, *hold = key.split(":")
    out = os.path.join(folder, key.replace(":", "_"))
    cmd = [os.path.join(REPO, "bin", "yade"), "-n", "-x", os.path.join(REPO, "yade_scripts", "ssv.py"), f"scene={SCENE}",
           "scale=default", f"out={out}", f"t_end={P['t_end']}", f"parcel_weight={P['weight']}", f"fluid_dt={fluid_dt}",
           f"numerics.flight_safety={flight}", "beyond_limits=1", "seed=1"] + [f"numerics.flow_hold={h}" for h in hold]
    t0 = time.time()
    p = subprocess.run(cmd, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
    wall = time.time() - t0
    if p.returncode != 0:
        return dict(completed=False, log_tail=p.stdout[-1500:], wall_s=wall)
    ck = np.load(os.path.join(out, "checkpoint.npz"))
    with open(os.path.join(out, "run.json")) as fh:
        r = json.load(fh)
    return dict(completed=True, ids=ck["ids"].tolist(), pos=ck["pos"].tolist(), wall_s=wall,
                dem_dt_s=r["dem_dt"], dem_steps_per_fluid_step=r["dem_steps_per_fluid_step"],
                fluid_dt_s=r["fluid_dt"], wall_seconds_run=r["wall_seconds_this_run"])


def distances(a, b):
    """(distances, how many matched) between two runs' crystals, matched by id."""
    ref_pos = dict(zip(b["ids"], np.array(b["pos"])))
    pos = np.array(a["pos"])
    common = [k for k, i in enumerate(a["ids"]) if i in ref_pos]
    err = np.linalg.norm(pos[common] - np.array([ref_pos[a["ids"][k]] for k in common]), axis=1)
    return err, len(common)


def main():
    P = parse_args(dict(t_end=1.5, weight=1000.0,
                        variants="3.125e-4:0.3,3.125e-4:1,3.125e-4:3,1e-3:3,3.125e-3:3,1e-2:3,1e-3:3:0"), sys.argv[1:])
    S = scene_file.load(SCENE)
    g, tau = S["geometry"]["valve"], relaxation_time(S["crystals"]["rho"], S["crystals"]["d"], S["fluid"]["mu"])
    rec = Record("bench/valve_exchange.json", "bench/valve_exchange.py", P, one_line=True)
    allowed = S["crystals"]["d"] / 2 + S["contact"]["range_pw"]
    rec.data.update(relaxation_time_s=tau, range_pw_m=S["contact"]["range_pw"], reference=REFERENCE,
                    criterion=f"p95 position error <= {CRITERION:g} (r + range_pw) = {1e6 * CRITERION * allowed:.3g} um")
    folder = tempfile.mkdtemp(prefix="valve_exchange_")
    keys = P["variants"].split(",")
    if REFERENCE not in keys:
        keys.insert(0, REFERENCE)
    for key in list(keys):   # a flow_hold variant needs its held twin
        twin = ":".join(key.split(":")[:2])
        if twin != key and twin not in keys:
            keys.insert(keys.index(key), twin)
    raw = {}
    try:
        for key in keys:
            if key in rec.runs and "raw" in rec.runs[key]:
                raw[key] = rec.runs[key]["raw"]
                continue
            res = run(key, P, folder)
            raw[key] = res
            rec.runs[key] = dict(raw=res)
            rec.save()
            print(f"{key}: {'done' if res['completed'] else 'FAILED'} in {res['wall_s']:.0f} s", flush=True)
    finally:
        shutil.rmtree(folder, ignore_errors=True)
    ref = raw[REFERENCE]
    for key in keys:
        res = raw[key]
        entry = rec.runs[key]
        entry.update(fluid_dt_over_tau=float(key.split(":")[0]) / tau, flight_safety=float(key.split(":")[1]),
                     completed=res["completed"], wall_s=res["wall_s"])
        if not res["completed"]:
            continue
        pos = np.array(res["pos"])
        err, matched = distances(res, ref)
        twin = ":".join(key.split(":")[:2])
        if twin != key and raw[twin]["completed"]:
            e, m = distances(raw[twin], res)
            entry.update(flow_hold=float(key.split(":")[2]), held_twin=twin, held_flow_matched=m,
                         held_flow_error_p95_over_range_pw=float(np.percentile(e, 95)) / S["contact"]["range_pw"],
                         held_flow_error_max_over_range_pw=float(e.max()) / S["contact"]["range_pw"])
        entry.update(crystals=len(res["ids"]), matched=matched, where=where(pos, g),
                     error_median_m=float(np.median(err)), error_p95_m=float(np.percentile(err, 95)),
                     error_max_m=float(err.max()), error_p95_over_range_pw=float(np.percentile(err, 95)) / S["contact"]["range_pw"],
                     within_criterion=bool(np.percentile(err, 95) <= CRITERION * allowed),
                     dem_dt_s=res["dem_dt_s"], wall_seconds_run=res["wall_seconds_run"],
                     speedup_vs_reference=ref["wall_seconds_run"] / res["wall_seconds_run"])
    rec.save()
    for key in keys:
        e = rec.runs[key]
        if e.get("completed"):
            print(f"{key}: fluid_dt {e['fluid_dt_over_tau']:.3g} tau, DEM dt {e['dem_dt_s']:.3g} s: error p95 "
                  f"{1e6 * e['error_p95_m']:.3g} um ({e['error_p95_over_range_pw']:.3g} range_pw), max {1e6 * e['error_max_m']:.3g} um, "
                  f"{e['where']}, x{e['speedup_vs_reference']:.3g}"
                  + (f"; held twin {e['held_twin']} is {e['held_flow_error_p95_over_range_pw']:.3g} range_pw off (p95)"
                     if "held_twin" in e else ""))


if __name__ == "__main__":
    main()
