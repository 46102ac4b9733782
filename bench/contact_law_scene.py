"""Settling-and-packing scene for the contact-law speed benchmark (run inside bin/yade, 1 thread):
    bin/yade -n -j1 -x bench/contact_law_scene.py law=ours|stock n=10000 steps=500 out=x.json
A lattice of spheres falls into a box of 5 Box walls under gravity; the same scene, walls,
geometry functors and numerical damping for both laws, and (by default e = 1, f_adh = 0) the
same contact physics, so the figure is the cost of the contact law itself."""
import json
import math
import os
import sys
import time

sys.path.insert(0, os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
from yade_scripts import scene_tools as st  # noqa: E402
from yade_scripts.scene_file import STANDARD_GRAVITY  # noqa: E402
from yade import O, utils  # noqa: E402
import yade  # noqa: E402

P = st.parse_args(dict(law="ours", n=1000, steps=500, out="bench.json", r=1e-3, E=1e7, rho=2500.0,
                       f_adh=0.0, range_pp=0.0, e=1.0, damping=0.3))
r, n = P["r"], P["n"]
m = int(math.ceil(n ** (1 / 3)))
a = 2.05 * r  # lattice spacing: a 2.5% gap, closed within the warm-up
side = a * m
if P["law"] == "ours":
    # e = 1 and f_adh = 0 make it the same physics as the stock law (same kn, ks and Coulomb limit)
    mat = st.adhesive_material(P["E"], P["e"], 0.7, 0.7, P["f_adh"], P["range_pp"], 0.0, P["rho"])
    ip2 = yade.Ip2_AdhesiveFrictMat_AdhesiveFrictMat_AdhesivePhys()
    law = yade.Law2_ScGeom_AdhesivePhys_ConstantAdhesion()
elif P["law"] == "stock":
    mat = yade.FrictMat(young=P["E"], poisson=0.25, frictionAngle=math.atan(0.7), density=P["rho"])
    ip2 = yade.Ip2_FrictMat_FrictMat_FrictPhys()
    law = yade.Law2_ScGeom_FrictPhys_CundallStrack()
else:
    raise SystemExit(f"law must be 'ours' or 'stock', got {P['law']}")
O.materials.append(mat)
t = 0.5 * r
for c, h in [((side / 2, side / 2, -t), (side / 2, side / 2, t)), ((-t, side / 2, side), (t, side / 2, side)),
             ((side + t, side / 2, side), (t, side / 2, side)), ((side / 2, -t, side), (side / 2, t, side)),
             ((side / 2, side + t, side), (side / 2, t, side))]:
    O.bodies.append(utils.box(c, h, material=mat, fixed=True))
k = 0
for i in range(m):
    for j in range(m):
        for l in range(m):
            if k < n:
                b = O.bodies.append(utils.sphere(((i + 0.5) * a, (j + 0.5) * a, l * a + 1.02 * r), r, material=mat))
                O.bodies[b].state.vel = (0, 0, -0.1)
                k += 1
factor = 1 + P["range_pp"] / (2 * r)
O.engines = [
    yade.ForceResetter(),
    yade.InsertionSortCollider([yade.Bo1_Sphere_Aabb(aabbEnlargeFactor=factor), yade.Bo1_Box_Aabb()]),
    yade.InteractionLoop([yade.Ig2_Sphere_Sphere_ScGeom(interactionDetectionFactor=factor), yade.Ig2_Box_Sphere_ScGeom()], [ip2], [law]),
    yade.NewtonIntegrator(damping=P["damping"], gravity=(0, 0, -STANDARD_GRAVITY)),  # the same settling for both laws
]
mass = 4 / 3 * math.pi * r ** 3 * P["rho"]
O.dt = 0.1 * math.pi * math.sqrt(mass / 2 / (P["E"] * r)) * 0.3  # same step for both laws
# warm up until the layers have closed, so the timed steps are packing, not free fall
O.run(400, True)
t0 = time.time()
O.run(P["steps"], True)
wall = time.time() - t0
st.write_json(P["out"], dict(law=P["law"], n=n, steps=P["steps"], seconds=wall,
                             particle_steps_per_s=n * P["steps"] / wall, contacts=len([i for i in O.interactions if i.isReal]),
                             dt=O.dt, e=P["e"], f_adh=P["f_adh"]))
