"""Walking skeleton of the coupled toolchain: a short straight pipe (DTB case I fluid, developed
laminar inflow), a handful of 25 um crystals, our solver spawned by FoamCoupling (serial or
-parallel), a few hundred DEM steps per fluid step with the fluid force sent back to YADE.

    bin/yade -n -x yade_scripts/pipe_skeleton.py n_procs=2 out=runs/skeleton

Writes <out>/result.json (velocity history of every particle, timings) and the fluid case in
<out>/case (postProcessing/pressureDrop.csv, particles.0.csv trace of particle 0).
The flow starts developed (Poiseuille). Gravity is off and only drag is selected (force_models=...), so particle 0 (released at rest on
the axis) obeys m du/dt = F_drag(u_f - u): the test checks exactly that. With U_mean=0,
spin=W and force_models=rotationalDrag it spins down in quiescent fluid instead. Two particles start within the
adhesive range of each other and form a doublet through our contact law. With leave=K every
particle leaves the coupling's list at fluid step K and comes back at K + 5 (FoamCoupling then
exchanges with no particle in the fluid's box: YADE patch 0005).
"""
import os
import time

from scaledem.coupling import yadefoam
from scaledem.geometry.tube import Straight, Tube
from scaledem.study import scene_tools as st

P = st.parse_args(dict(
    out="runs/skeleton", n_procs=1,
    length=4e-3, diameter=0.5e-3, n_core=3, n_ring=2, cell_length=0.2e-3,
    rho_f=934.8, mu_f=2.13e-4, U_mean=0.849,          # seed table 1, case I
    rho_p=2795.0, d_p=25e-6,
    E=1e7, e=0.3, mu=0.7, f_adh=1e4, range_pp=5e-6, range_pw=5e-6,
    dem_dt=4e-8, fluid_dt=2e-6, fluid_steps=250,
    tol=1e-12, spin=0.0, force_models="MorsiAlexanderDrag", outside=0, leave=-1,
))
out = os.path.abspath(P["out"])
case = os.path.join(out, "case")

from yade import O

tube = Tube(Straight(P["length"]), P["diameter"] / 2, n_core=P["n_core"], n_ring=P["n_ring"],
            cell_length=P["cell_length"], core_fraction=0.6)
yadefoam.prepare_case("conduit", case, tube, yadefoam.case_values(
    rho=P["rho_f"], mu=P["mu_f"], initial_U=tube.poiseuille(tube.cell_centres(), P["U_mean"]),
    inlet_U=lambda t: t.inlet_profile(P["U_mean"]), end_time=1e9, fluid_dt=P["fluid_dt"], tol=P["tol"],
    trace_particles=1, force_models={m: {} for m in P["force_models"].split(",")}), n_procs=P["n_procs"])

mat = st.adhesive_material(P["E"], P["e"], P["mu"], P["mu"], P["f_adh"], P["range_pp"], P["range_pw"], P["rho_p"])
O.materials.append(mat)
st.add_walls(tube.wall_triangles()[0], mat)
r = P["d_p"] / 2
gap = 2e-6
centres = [(0.4e-3, 0, 0), (0.4e-3, 0.08e-3, 0), (0.4e-3, 0, -0.08e-3),
           (1.0e-3, 0, 0.08e-3), (1.0e-3 + 2 * r + gap, 0, 0.08e-3)]
# outside=N: N extra crystals held still in a corner of the mesh's bounding box but outside the
# tube, to check that the solver counts them as lost instead of failing
n_inside = len(centres)
centres += [(0.5e-3 + 3 * r * k, 0.24e-3, 0.24e-3) for k in range(P["outside"])]
ids = st.add_spheres(centres, r, mat)
for i in ids[n_inside:]:
    O.bodies[i].dynamic = False
O.bodies[ids[0]].state.angVel = (0, 0, P["spin"])  # for the rotational-drag test

O.dt = P["dem_dt"]
fc = yadefoam.start_fluid(case, ids, P["n_procs"])
O.engines = st.dem_engines(fc, gravity=(0, 0, 0), range_factor=1 + P["range_pp"] / P["d_p"], wall_range=P["range_pw"])

hist = {"t": [], "vel": [], "pos": [], "angvel": []}


def record():
    hist["t"].append(O.time)
    hist["vel"].append([list(O.bodies[i].state.vel) for i in ids])
    hist["angvel"].append([list(O.bodies[i].state.angVel) for i in ids])
    hist["pos"].append([list(O.bodies[i].state.pos) for i in ids])


n_sub = int(round(P["fluid_dt"] / P["dem_dt"]))
t0 = time.time()
record()
for k in range(P["fluid_steps"]):
    if k == P["leave"]:
        for i in ids:
            fc.eraseId(i)
    if k == P["leave"] + 5:
        for i in ids:
            fc.insertBodyId(i)
    O.run(n_sub, True)
    record()
wall = time.time() - t0
yadefoam.stop_fluid(fc)

contacts = sum(1 for i in O.interactions if i.isReal and i.id1 in ids and i.id2 in ids)
st.write_json(os.path.join(out, "result.json"), dict(
    params=P, ids=list(ids), dem_steps=O.iter, wall_seconds=wall, sub_steps=n_sub,
    exchange_interval=fc.dataExchangeInterval, particle_contacts=contacts, **hist))
print(f"skeleton: {O.iter} DEM steps, {P['fluid_steps']} fluid steps on {P['n_procs']} rank(s) in {wall:.1f} s")
