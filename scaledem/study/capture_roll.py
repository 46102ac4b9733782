"""The capture model's roll after landing (CaptureEngine.rollTime): with the full law a crystal
that lands on a wall keeps rolling along it, and its travel is v_t x roll_time, v_t its speed
along the wall when it enters the wall range (linear in v_t and independent of the normal
speed: bench/capture_vs_full.json part roll). roll_time is measured here with the full law,
unsoftened, for a scene's crystal and contacts: one crystal landing on a flat wall, in a YADE
subprocess, cached under $SCALEDEM_CACHE/capture-roll by its parameters.

    roll_time(S) -> (seconds, measurement dict)        Python, from a scene dictionary
    bin/yade -n -x scaledem/study/capture_roll.py out=F key=value ...   the measurement itself
"""
import hashlib
import json
import math
import os
import subprocess
import sys

from scaledem import REPO
from scaledem.physics import STANDARD_GRAVITY

SPEEDS = (0.1, 1.0)    # v_t [m/s]: the travel is checked linear between them
NORMAL_OVER_TANGENTIAL = 0.2


def parameters(S):
    """The crystal and contact parameters the roll depends on, from a scene dictionary."""
    c, k = S["crystals"], S["contact"]
    return dict(r=c["d"] / 2, rho=c["rho"], E=k["E"], e=k["e_pw"], mu_s=k["mu_s"], mu_d=k["mu_d"], mu_r=k["mu_r"],
                f_adh=c["f_adh"], range_pw=k["range_pw"], range_pp=k["range_pp"])


def roll_time(S, cache=None):
    """roll_time [s] for the scene S (measured once per parameter set), and the measurement."""
    p = parameters(S)
    if not p["mu_r"] > 0:
        raise ValueError("capture_roll: [contact] mu_r must be > 0 (without rolling resistance a landed crystal rolls on)")
    cache = cache or os.path.join(os.environ.get("SCALEDEM_CACHE", os.path.expanduser("~/.cache/scaledem")), "capture-roll")
    key = hashlib.sha256(json.dumps(dict(p, speeds=SPEEDS, script=_script_hash()), sort_keys=True).encode()).hexdigest()[:16]
    path = os.path.join(cache, key + ".json")
    if not os.path.exists(path):
        os.makedirs(cache, exist_ok=True)
        tmp = path + f".{os.getpid()}.tmp"
        cmd = [os.path.join(REPO, "bin", "yade"), "-n", "-x", os.path.abspath(__file__), f"out={tmp}"] + [
            f"{a}={b}" for a, b in p.items()]
        run = subprocess.run(cmd, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True, timeout=600)
        if run.returncode != 0 or not os.path.exists(tmp):
            raise RuntimeError(f"capture_roll: the full-law measurement failed ({' '.join(cmd)}):\n{run.stdout[-2000:]}")
        os.replace(tmp, path)
    m = json.load(open(path))
    return m["roll_time_s"], m


def _script_hash():
    with open(os.path.abspath(__file__), "rb") as fh:
        return hashlib.sha256(fh.read()).hexdigest()[:12]


def measure(p, v_t, normal_ratio=NORMAL_OVER_TANGENTIAL):
    """One crystal entering the wall range at (v_t, 0, -normal_ratio v_t) over a flat facet, full law,
    no gravity, no fluid, run until it has stopped. Returns its travel along the wall and the
    part the pull-in alone gives (v_t times the pull-in time)."""
    from yade import O, utils
    from scaledem.study import scene_tools as st
    O.reset()
    r, rpw = p["r"], p["range_pw"]
    mat = st.adhesive_material(E=p["E"], e=p["e"], mu_s=p["mu_s"], mu_d=p["mu_d"], f_adh=p["f_adh"], range_pp=p["range_pp"],
                               range_pw=rpw, density=p["rho"], mu_r=p["mu_r"])
    O.materials.append(mat)
    L = 1e4 * r
    O.bodies.append(utils.facet([(-L, -L, 0), (L, -L, 0), (0, L, 0)], material=mat, fixed=True))
    s = O.bodies.append(utils.sphere((0, 0, r + 0.999 * rpw), r, material=mat))
    v_n = normal_ratio * v_t
    O.bodies[s].state.vel = (v_t, 0, -v_n)
    O.engines = st.dem_engines(range_factor=1 + p["range_pp"] / (2 * r), wall_range=rpw, contact_model="full",
                               verlet_dist=0.2 * r)
    b = O.bodies[s].state
    m, K1 = b.mass, p["E"] * r
    O.dt = 0.02 * math.pi / 2 * (math.sqrt(m / K1) + math.sqrt(m * p["e"] ** 2 / K1))
    a = p["f_adh"] * STANDARD_GRAVITY
    t_pull = (math.sqrt(v_n * v_n + 2 * a * 0.999 * rpw) - v_n) / a
    t_max = 0.05
    while True:   # until it stops along the wall (a softened contact keeps vibrating along the normal)
        O.run(2000, True)
        along = math.hypot(b.vel[0], b.vel[1])
        if O.time > 3 * t_pull and along < 1e-3 * v_t:
            break
        if O.time > t_max:
            raise RuntimeError(f"capture_roll: the crystal still rolls at {along:.3g} m/s after {t_max} s")
    return dict(v_t=v_t, travel_m=b.pos[0], pull_in_m=v_t * t_pull, stopped_after_s=O.time,
                roll_time_s=(b.pos[0] - v_t * t_pull) / v_t)


if __name__ == "__main__" and "yade" in sys.modules:
    from scaledem.study.scene_tools import parse_args
    P = parse_args(dict(out="roll.json", r=0.0, rho=0.0, E=0.0, e=0.0, mu_s=0.0, mu_d=0.0, mu_r=0.0, f_adh=0.0,
                        range_pw=0.0, range_pp=0.0, normal_ratio=NORMAL_OVER_TANGENTIAL), sys.argv[1:])
    out, ratio = P.pop("out"), P.pop("normal_ratio")
    rows = [measure(P, v, ratio) for v in SPEEDS]
    times = [row["roll_time_s"] for row in rows]
    result = dict(parameters=P, rows=rows, roll_time_s=sum(times) / len(times),
                  linearity=max(times) / min(times) - 1, softening=1)
    with open(out, "w") as fh:
        json.dump(result, fh, indent=1)
