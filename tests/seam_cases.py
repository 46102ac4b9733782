"""A held crystal beyond a seam of the valve's 45 deg sector (what an agglomerate member is when its
agglomerate's centre is still inside), coupled to our solver, run inside bin/yade:
    bin/yade -n -x tests/seam_cases.py out=<dir> [images=1]
Two held crystals moving at the same speed in a fluid at rest: B at theta = -0.2 deg (outside the
mesh), A at B's image (theta = 44.8 deg) moving at B's velocity rotated by the sector angle. Writes
<out>/result.json with their forces and the coupling's counts; the case keeps alpha_p (their
volume, spread by the void-fraction kernel) at the end."""
import math
import os
import sys

import numpy as np

sys.path.insert(0, os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
from scaledem.coupling import yadefoam  # noqa: E402
from scaledem.geometry.valve import Valve, coarsened  # noqa: E402
from scaledem.foamio.foam_fields import read_csv  # noqa: E402
from scaledem.study import scene_file, scene_tools as st  # noqa: E402
from yade import O  # noqa: E402

P = st.parse_args(dict(out="runs/seam_case", images=1, steps=3), sys.argv[1:])
out = os.path.abspath(P["out"])
S = scene_file.load(os.path.join(yadefoam.REPO, "yade_scripts", "scenes", "ssv.toml"))
v = Valve(coarsened(S["geometry"]["valve"], 3.0))
a = v.seams["angle"]
v.cell_centres()   # meshes and converts it (prepare_case reads its points)
case = os.path.join(out, "case")
yadefoam.prepare_case("conduit", case, v, yadefoam.case_values(
    rho=1000.0, mu=1e-3, fluid_dt=1e-3, end_time=1e9, initial_U=(0.0, 0.0, 0.0), inlet_U=(0.0, 0.0, 0.0),
    gravity=(0.0, 0.0, 0.0), force_models={"MorsiAlexanderDrag": {}}, u_solver=v.u_solver, two_way=True,
    sector_images=v.seams if P["images"] else None))
mat = st.adhesive_material(1e7, 0.5, 0.0, 0.0, 0.0, 0.0, 0.0, 2000.0)
O.materials.append(mat)
r, z, th = 0.1, 0.03, math.radians(-0.2)   # the annulus, below the injection band
rot = np.array([[math.cos(a), -math.sin(a), 0], [math.sin(a), math.cos(a), 0], [0, 0, 1]])
xB = np.array([r * math.cos(th), r * math.sin(th), z])
vB = np.array([0.01, 0.02, 0.005])   # radial, tangential and axial parts
ids = st.add_spheres([tuple(xB), tuple(rot @ xB)], 0.5e-3, mat)
for i, vel in zip(ids, (vB, rot @ vB)):
    O.bodies[i].dynamic = False
    O.bodies[i].state.vel = tuple(vel)
O.dt = 1e-4
fc = yadefoam.start_fluid(case, ids)
O.engines = st.dem_engines(fc)
forces = []
for _ in range(P["steps"]):
    O.run(10, True)
    forces.append([list(O.forces.f(i)) for i in ids])
yadefoam.stop_fluid(fc)
cpl = read_csv(os.path.join(case, "postProcessing", "coupling.csv"))
st.write_json(os.path.join(out, "result.json"), dict(
    F_B=forces[-1][0], F_A=forces[-1][1], v_B=vB.tolist(), rotation=rot.tolist(),
    n_lost=[int(x) for x in cpl["n_lost"]], n_imaged=[int(x) for x in cpl["n_imaged"]]))
