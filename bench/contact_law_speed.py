"""Contact-law speed in a packed state: particle-steps per second with 1e3, 1e4 and 1e5 spheres
pre-packed on an FCC lattice (every neighbour pair overlapping by 1% of the diameter, ~10-12
contacts per sphere, closed box of 6 plane walls; bench/packed_positions.py writes the
positions once per n and every code loads that file). Rows at e = 1: our law against YADE's
stock Law2_ScGeom_FrictPhys_CundallStrack (the same physics) and LIGGGHTS 3.8 (hooke/stiffness,
the same stiffnesses); rows at e = 0.3: ours against LIGGGHTS. One thread each, codes
alternated within every repetition; medians, min, max and the median of the per-repetition
ratios. Every run counts its contacts at the end of the timed run and must keep >= 4 pair
contacts per sphere. Writes bench/contact_law_speed.json (or out=).
    /usr/bin/python3 bench/contact_law_speed.py [reps=3] [sizes=1000,10000,100000] [steps=0: 6e6 / n] [out=...]"""
import json
import os
import statistics
import subprocess
import sys
import tempfile
import time

REPO = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
sys.path.insert(0, REPO)
from scaledem.study.scene_tools import parse_args  # noqa: E402
from bench.harness import run_yade_json, save  # noqa: E402
from bench import packed_positions as pp  # noqa: E402
from bench.harness import spread  # noqa: E402

P = parse_args(dict(reps=3, sizes="1000,10000,100000", steps=0, out=os.path.join(REPO, "bench", "contact_law_speed.json")))
WARMUP = 100
# timed steps: 6e6 particle-steps (6000 steps at n = 1e3, 600 at 1e4, 60 at 1e5), >= ~3.5 s in the fastest
# code here (LIGGGHTS, 1.3-1.7e6 particle-steps/s packed at n = 1e3 and 1e4), ~8-20 s in YADE
PARTICLE_STEPS = 6 * 10 ** 6
CONTENDED = 0.9  # a run whose CPU time over wall time is below this shared its core: flagged in the JSON
SETS = [(1.0, ("ours", "stock", "liggghts")), (0.3, ("ours", "liggghts"))]
MIN_CONTACTS_PER_SPHERE = 4.0
SCENE = ("n equal spheres, r = 1 mm, density 2500 kg/m3, pre-packed on an FCC lattice by bench/packed_positions.py "
         "and loaded from the same text file by every code (YADE: utils.sphere; LIGGGHTS: read_data): nearest-neighbour "
         "distance 0.99 * 2r, so every lattice neighbour pair overlaps by 1% of the diameter (20 um), plus a seeded "
         "uniform jitter of +-10% of that overlap per coordinate (every pair still overlapping); a closed box of 6 "
         "infinite plane walls (YADE utils.wall with Ig2_Wall_Sphere_ScGeom; LIGGGHTS fix wall/gran primitive "
         "xplane/yplane/zplane), each placed so that the spheres next to it overlap it by the same 20 um (not the "
         "static-equilibrium wall overlap, so the boundary layers relax and the packing vibrates about a slightly "
         "expanded state: see max_speed and the overlap ranges at the end). Contacts, for pairs and walls alike: "
         "linear normal spring kn = E r = 1e4 N/m (E = 1e7 Pa), linear tangential spring ks = 0.25 kn with a Coulomb "
         "limit mu = 0.7 (static = dynamic), no rolling resistance, no adhesion; gravity 9.81 m/s2 along -z; no "
         "global (Cundall / numerical) damping; time step dt = 0.03 pi sqrt(m / (2 E r)) (the same in every code); "
         "neighbour skin 0.1 r (LIGGGHTS neighbor 0.1r bin; YADE InsertionSortCollider verletDist = 0.05 r with "
         "targetInterv = 0: bounds enlarged by verletDist on every side, i.e. a candidate gap of 0.1 r, and a new "
         "collision pass after a move of 0.05 r = skin/2, as LIGGGHTS rebuilds after a move of skin/2); "
         f"{WARMUP} untimed warm-up steps, then the timed steps; one thread. Counts at the end of the timed run, by "
         "each code: pair contacts with overlap > 0 (YADE: real interactions with penetrationDepth > 0; LIGGGHTS: "
         "compute contact/atom, summed, halved), pairs interacting without touching (YADE: real interactions with "
         "penetrationDepth <= 0; LIGGGHTS hooke: 0 by construction, no force beyond contact), sphere-wall contacts "
         "(YADE: real wall interactions with penetrationDepth > 0; LIGGGHTS: spheres with centre within r of a wall "
         "plane, counted with regions); contacts_per_sphere = 2 * pair contacts / n, required >= 4 in every run, and "
         "no pair or wall overlap above 10% of the diameter (the driver stops otherwise)")
PHYSICS = {
    1.0: "e = 1, elastic, the same physics in the three codes: ours with restitution 1 (unloading stiffness K2 = K1) and "
         "f_adh = 0; stock Law2_ScGeom_FrictPhys_CundallStrack with FrictMat (poisson = ks/kn = 0.25, frictionAngle = "
         "atan 0.7); LIGGGHTS pair gran model hooke/stiffness tangential history with gamman = gammat = 0",
    0.3: "e = 0.3, ours against LIGGGHTS only, realised differently: ours by Walton-Braun linear hysteresis (loading K1 = "
         "kn, unloading/reloading K2 = K1/e^2, no viscous term, force never attractive: a contact can overlap and carry "
         "no force, see pair_contacts_with_force), LIGGGHTS hooke/stiffness by a viscous normal dashpot gamma_n set "
         "for e = 0.3 at the pair's effective mass m/2 and at a wall's m (wall type 2), tangential_damping off, "
         "limitForce off (the dashpot can pull briefly at the end of a contact; limitForce on would raise the "
         "restitution of a head-on collision at 0.1 m/s to 0.39, measured); the same loading stiffness, friction "
         "and everything else"}
DIFFERENCES = [
    "integrators: YADE NewtonIntegrator (leapfrog) and LIGGGHTS fix nve/sphere (velocity Verlet): the same dt and "
    "forces, trajectories that differ in the last digits and then diverge, so the end counts and energies differ slightly",
    "neighbour search: YADE collides axis-aligned bounds enlarged by verletDist = skin/2 and re-collides when a body "
    "moves by more than skin/2 along any axis; LIGGGHTS lists pairs closer than r_i + r_j + skin and rebuilds when an "
    "atom moves by more than skin/2 (Euclidean). In this packing both find exactly the lattice neighbours (second "
    "neighbours are 0.8 r apart); the rebuilds in the timed run are counted per run (collider_runs_timed, "
    "neighbor_builds_timed) and may differ, as the criteria do",
    "tangential spring: YADE rotates the stored shear force with the contact (ScGeom::rotate), LIGGGHTS keeps a "
    "tangential displacement history; both Coulomb-capped linear springs with ks = 0.25 kn. At e = 0.3 LIGGGHTS caps "
    "with mu times the whole normal force (spring + dashpot), ours with mu times the elastic force",
    "at e = 0.3 the dissipation mechanism (hysteresis vs dashpot), see physics",
    "timers: YADE wall time around O.run(steps), LIGGGHTS' Loop time of the timed run; both exclude start-up, loading "
    "and the warm-up",
]
# 10x the packed overlap: beyond it the packing was crushed or blew up. The wall overlaps grow on their own to
# ~2-3.5% (the walls start at the pair overlap, below the ~2.8% of static equilibrium of a face sphere)
MAX_OVERLAP_OVER_DIAMETER = 0.10
KEEP = ("pair_contacts", "contacts_per_sphere", "pairs_interacting_not_touching", "pair_contacts_with_force", "wall_contacts",
        "walls_interacting_not_touching",
        "pair_overlap_min", "pair_overlap_max", "wall_overlap_min", "wall_overlap_max", "max_speed", "kinetic_energy",
        "collider_runs_timed", "neighbor_builds_timed", "seconds",
        "cpu_over_wall_timed", "cpu_over_wall_process", "pair_contacts_from_positions", "wall_contacts_from_positions")


def run(code, pos, steps, e, d):
    load = os.getloadavg()[0]
    args = [f"pos={pos}", f"warmup={WARMUP}", f"steps={steps}", f"e={e}"]
    if code in ("ours", "stock"):
        res = run_yade_json("bench/contact_law_scene.py", [f"law={code}", *args])
    else:
        p = subprocess.run(["/usr/bin/python3", os.path.join(REPO, "bench", "liggghts_scene.py"), *args],
                           stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
        if p.returncode != 0:
            raise SystemExit(f"liggghts scene failed:\n{p.stdout[-2000:]}")
        res = json.loads(p.stdout.strip().splitlines()[-1])
    res["load_avg_1min_before"] = load
    cps = res["contacts_per_sphere"]
    if not cps >= MIN_CONTACTS_PER_SPHERE:
        raise SystemExit(f"{code}, n={res['n']}, e={e}: {cps:.3f} pair contacts (overlap > 0) per sphere at the end of "
                         f"the timed run, below {MIN_CONTACTS_PER_SPHERE}: the packing did not stay packed, so this "
                         f"run would not time the contact law in a packed state")
    worst = max(res["pair_overlap_max"], res["wall_overlap_max"] or 0) / d
    if not worst <= MAX_OVERLAP_OVER_DIAMETER:
        raise SystemExit(f"{code}, n={res['n']}, e={e}: an overlap of {worst:.3%} of the diameter at the end of the timed "
                         f"run (packed at 1%, limit {MAX_OVERLAP_OVER_DIAMETER:.0%}): the packing did not stay packed")
    return res


def summary(values):
    return dict(spread(values), runs=values)


def counts(res, d):
    c = {k: res[k] for k in KEEP if k in res}
    for k in ("pair", "wall"):
        if c.get(f"{k}_overlap_min") is not None:
            c[f"{k}_overlap_over_diameter"] = [c[f"{k}_overlap_min"] / d, c[f"{k}_overlap_max"] / d]
    c["load_avg_1min_before"] = res["load_avg_1min_before"]
    return c


rows = []
with tempfile.TemporaryDirectory() as tmp:
    for n in [int(s) for s in P["sizes"].split(",")]:
        steps = P["steps"] or max(20, PARTICLE_STEPS // n)
        pos = os.path.join(tmp, f"packed_{n}.txt")
        _, scene, start = pp.make(pos, n)  # once per n: every code and repetition loads this file
        d = 2 * scene["r"]
        for e, codes in SETS:
            res = {c: [] for c in codes}
            for rep in range(P["reps"]):
                for c in codes:  # alternated: ours, stock, liggghts, ours, stock, liggghts, ...
                    res[c].append(run(c, pos, steps, e, d))
            psps = {c: [x["particle_steps_per_s"] for x in res[c]] for c in codes}
            ratios = {f"ours_over_{c}": statistics.median(a / b for a, b in zip(psps["ours"], psps[c])) for c in codes if c != "ours"}
            row = dict(n=n, e=e, warmup=WARMUP, steps=steps, dt=res["ours"][0]["dt"], codes=list(codes), physics=PHYSICS[e],
                       particle_steps_per_s={c: summary(psps[c]) for c in codes}, **ratios,
                       contacts_per_sphere_min={c: min(x["contacts_per_sphere"] for x in res[c]) for c in codes},
                       contended_runs={c: sum(x.get("cpu_over_wall_timed", x.get("cpu_over_wall_process", 1)) < CONTENDED
                                              for x in res[c]) for c in codes},
                       packing_at_start=dict(start, sites=scene["sites"], pair_overlap_over_diameter=[
                           start["pair_overlap_min"] / d, start["pair_overlap_max"] / d]),
                       contacts_at_end={c: [counts(x, d) for x in res[c]] for c in codes})
            rows.append(row)
            print(json.dumps(dict(n=n, e=e, steps=steps, **ratios, psps={c: round(row["particle_steps_per_s"][c]["median"]) for c in codes},
                                  contacts_per_sphere_min=row["contacts_per_sphere_min"], contended_runs=row["contended_runs"])), flush=True)
res = dict(command="/usr/bin/python3 bench/contact_law_speed.py reps=%d sizes=%s%s" % (P["reps"], P["sizes"], f" steps={P['steps']}" if P["steps"] else ""),
           date=time.strftime("%Y-%m-%dT%H:%M:%SZ", time.gmtime()), threads=1, scene=SCENE,
           differences_not_made_equal=DIFFERENCES, min_contacts_per_sphere=MIN_CONTACTS_PER_SPHERE,
           contended=f"a run is counted in contended_runs when its CPU time over wall time is below {CONTENDED} (YADE: "
                     "the timed run; LIGGGHTS: the whole process), i.e. it shared its core and its speed is low",
           target="ours within 15% of stock (ours_over_stock >= 0.85)", rows=rows)
save(P["out"], res, "bench/contact_law_speed.py", P)
