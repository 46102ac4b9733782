"""Packed scene of the contact-law speed benchmark (run inside bin/yade, 1 thread):
    bin/yade -n -j1 -x bench/contact_law_scene.py law=ours|stock pos=p.txt steps=2000 e=1 out=x.json
Loads the pre-packed positions of bench/packed_positions.py (FCC, every neighbour overlapping,
closed box of 6 utils.wall planes), runs `warmup` untimed steps, times `steps` steps and
counts, at the end of the timed run: pair contacts (overlap > 0), real pairs that do not touch
(within an adhesive range), sphere-wall contacts, overlap ranges, speed and kinetic energy.
The same bodies, walls, geometry functors, collider skin and integrator for both laws; with
e = 1 and f_adh = 0 our law is the same physics as the stock one (kn = E r, ks = 0.25 kn,
Coulomb mu = 0.7, no damping), so the figure is the cost of the contact law itself.
Without pos= the positions for n are generated into a temporary file."""
import math
import os
import sys
import tempfile
import time

sys.path.insert(0, os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
from bench import packed_positions as pp  # noqa: E402
from scaledem.study import scene_tools as st  # noqa: E402
from scaledem.physics import STANDARD_GRAVITY  # noqa: E402
from yade import O, utils  # noqa: E402
import yade  # noqa: E402

P = st.parse_args(dict(law="ours", pos="", n=1000, warmup=100, steps=500, out="bench.json", E=1e7, rho=2500.0,
                       mu=0.7, e=1.0, f_adh=0.0, range_pp=0.0, damping=0.0, skin=0.1))
if P["pos"]:
    centres, scene = pp.load(P["pos"])
else:
    P["pos"] = os.path.join(tempfile.mkdtemp(), f"packed_{P['n']}.txt")
    centres, scene, _ = pp.make(P["pos"], P["n"])
r, n = scene["r"], scene["n"]
if P["law"] == "ours":
    # e = 1 and f_adh = 0 make it the same physics as the stock law (same kn, ks and Coulomb limit)
    mat = st.adhesive_material(P["E"], P["e"], P["mu"], P["mu"], P["f_adh"], P["range_pp"], 0.0, P["rho"])
    ip2 = yade.Ip2_AdhesiveFrictMat_AdhesiveFrictMat_AdhesivePhys()
    law = yade.Law2_ScGeom_AdhesivePhys_ConstantAdhesion()
elif P["law"] == "stock":
    if P["e"] != 1.0 or P["f_adh"] != 0.0 or P["range_pp"] != 0.0:
        raise SystemExit("law=stock (Law2_ScGeom_FrictPhys_CundallStrack) is elastic and non-adhesive: use e=1 f_adh=0 range_pp=0")
    mat = yade.FrictMat(young=P["E"], poisson=0.25, frictionAngle=math.atan(P["mu"]), density=P["rho"])
    ip2 = yade.Ip2_FrictMat_FrictMat_FrictPhys()
    law = yade.Law2_ScGeom_FrictPhys_CundallStrack()
else:
    raise SystemExit(f"law must be 'ours' or 'stock', got {P['law']}")
O.materials.append(mat)
lo, hi = scene["box_lo"], scene["box_hi"]
# 6 infinite planes, each interacting on the side of the spheres (as LIGGGHTS' primitive walls)
for ax in range(3):
    O.bodies.append(utils.wall(lo[ax], axis=ax, sense=1, material=mat))
    O.bodies.append(utils.wall(hi[ax], axis=ax, sense=-1, material=mat))
nwalls = len(O.bodies)
O.bodies.append([utils.sphere(tuple(c), r, material=mat) for c in centres])
factor = 1 + P["range_pp"] / (2 * r)
# Neighbour skin: YADE enlarges every bound by verletDist on each side and re-runs the collider
# once a body has moved by more than verletDist, so candidate pairs have a gap below 2 verletDist.
# LIGGGHTS `neighbor skin bin` lists pairs with a gap below skin and rebuilds after a move of skin/2:
# the same skin is verletDist = skin/2. targetInterv=0 keeps that length fixed (no adaptive bounds).
O.engines = [
    yade.ForceResetter(),
    yade.InsertionSortCollider([yade.Bo1_Sphere_Aabb(aabbEnlargeFactor=factor), yade.Bo1_Wall_Aabb()],
                               verletDist=P["skin"] * r / 2, targetInterv=0),
    yade.InteractionLoop([yade.Ig2_Sphere_Sphere_ScGeom(interactionDetectionFactor=factor), yade.Ig2_Wall_Sphere_ScGeom()],
                         [ip2], [law]),
    yade.NewtonIntegrator(damping=P["damping"], gravity=(0, 0, -STANDARD_GRAVITY)),
]
mass = 4 / 3 * math.pi * r ** 3 * P["rho"]
O.dt = 0.1 * math.pi * math.sqrt(mass / 2 / (P["E"] * r)) * 0.3  # the same step in every code
O.run(P["warmup"], True)
runs0 = O.engines[1].numAction
t0, c0 = time.time(), time.process_time()
O.run(P["steps"], True)
wall, cpu = time.time() - t0, time.process_time() - c0
collider_runs = O.engines[1].numAction - runs0

# counts at the end of the timed run (untimed)
pair_pd, pair_gap, wall_pd, wall_gap, loaded = [], 0, [], 0, 0
for i in O.interactions:
    if not i.isReal:
        continue
    pd = i.geom.penetrationDepth
    if min(i.id1, i.id2) < nwalls:
        if pd > 0:
            wall_pd.append(pd)
        else:
            wall_gap += 1
    elif pd > 0:
        pair_pd.append(pd)
        loaded += i.phys.normalForce.squaredNorm() > 0
    else:
        pair_gap += 1
vmax, ke = 0.0, 0.0
for b in O.bodies:
    if b.id < nwalls:
        continue
    v2 = b.state.vel.squaredNorm()
    vmax = max(vmax, v2)
    w, inertia = b.state.angVel, b.state.inertia
    ke += 0.5 * b.state.mass * v2 + 0.5 * sum(inertia[k] * w[k] ** 2 for k in range(3))
st.write_json(P["out"], dict(
    code="yade", law=P["law"], n=n, warmup=P["warmup"], steps=P["steps"], seconds=wall, cpu_over_wall_timed=cpu / wall,
    particle_steps_per_s=n * P["steps"] / wall, dt=O.dt, e=P["e"], f_adh=P["f_adh"], damping=P["damping"],
    verlet_dist=O.engines[1].verletDist, collider_runs_timed=collider_runs, positions=os.path.abspath(P["pos"]),
    pair_contacts=len(pair_pd), contacts_per_sphere=2 * len(pair_pd) / n, pairs_interacting_not_touching=pair_gap,
    pair_contacts_with_force=int(loaded), wall_contacts=len(wall_pd), walls_interacting_not_touching=wall_gap,
    pair_overlap_min=min(pair_pd, default=None), pair_overlap_max=max(pair_pd, default=None),
    wall_overlap_min=min(wall_pd, default=None), wall_overlap_max=max(wall_pd, default=None),
    max_speed=math.sqrt(vmax), kinetic_energy=ke))
