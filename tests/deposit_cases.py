"""How the fluid feels a deposit: fixed crystals on the wall of a straight tube (geometry.tube,
the O-grid of the DTB), our solver spawned by FoamCoupling; run inside bin/yade:
    bin/yade -n -x tests/deposit_cases.py <case> out=<dir> key=value ...
Cases:
  lined   `layers` shells of crystals lining the wall (simple-cubic: shells one diameter apart
          from the wall inwards, crystals one diameter apart around and along each shell, packing
          about pi/6); layers=0 is the clean tube. Writes the axial pressure gradient fitted in the
          core over the middle third of the tube (no inlet/outlet effects).
  sparse  isolated crystals resting on the wall, covering `coverage` of it; writes the mean
          axial force and torque on them and the wall shear rate of the clean tube's flow.
Each case writes <out>/result.json; the fluid case is <out>/case."""
import math
import os
import re
import sys

import numpy as np

sys.path.insert(0, os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
from scaledem.coupling import yadefoam  # noqa: E402
from scaledem.foamio import case as foam_case  # noqa: E402
from scaledem.coupling import deposit_file  # noqa: E402
from scaledem import REPO  # noqa: E402  (under bin/yade __file__ is YADE's own launcher)
sys.path.insert(0, os.path.join(REPO, "tests"))
from linings import shell_lining  # noqa: E402
from scaledem.geometry.tube import Straight, SweptConduit  # noqa: E402
from scaledem.foamio import foam_fields  # noqa: E402
from scaledem.study import scene_tools as st  # noqa: E402
from yade import O, utils  # noqa: E402

case_name = sys.argv[1]
P = st.parse_args(dict(
    out="runs/deposit_case", R=250e-6, L=3e-3, d=25e-6, layers=2, coverage=0.05, seed=1,
    n_core=3, n_ring=2, cell_length=0.1e-3, rho_f=1000.0, mu_f=0.01, U=1e-3,
    fluid_dt=1e-4, fluid_steps=75, voidage="Gidaspow", void_fraction="diffusionKernel", width=1.0, min_width=0.0,
    alpha_min=0.3, wall_correction="none", min_gap=0.1, interpolation="cell", two_way=1,
    # 1: the crystals go to the fluid as deposit crystals (constant/depositCrystals), not as YADE bodies
    deposit_file=0,
    # how the fluid feels deposit crystals: particles, or wallLayer (a porous wall layer of that
    # porosity; 0: the lining's own, 1 - packing); wallLayer implies deposit_file=1
    deposit_model="particles", porosity=0.0, n_procs=1,
    # sparse: the crystals' centres this far further in from the circle R - a (inside the O-grid's
    # polygon, whose edges lie inside the circle, for crystals much smaller than its faces)
    inset=0.0), sys.argv[2:])
if case_name not in ("lined", "sparse"):
    raise SystemExit(f"unknown case '{case_name}'; known: lined, sparse")
out = os.path.abspath(P["out"])
case = os.path.join(out, "case")
R, L, d = P["R"], P["L"], P["d"]
a = d / 2
Q = P["U"] * math.pi * R * R
tube = SweptConduit(Straight(L), 2 * R, Q, P["n_core"], P["n_ring"], P["cell_length"], 1)
rng = np.random.default_rng(P["seed"])
centres = []
if case_name == "lined":
    centres = shell_lining(R, L, d, P["layers"])
else:
    # random sequential addition on the wall, no two closer than 2 d, over the middle third
    n = int(P["coverage"] * 2 * math.pi * R * (L / 3) / (math.pi * a * a))
    pts = []
    while len(pts) < n:
        x, th = L / 3 + rng.random() * L / 3, rng.random() * 2 * math.pi
        p = np.array([x, (R - a - P["inset"]) * math.cos(th), (R - a - P["inset"]) * math.sin(th)])
        if all(np.linalg.norm(p - q) >= 2 * d for q in pts):
            pts.append(p)
    centres = [tuple(p) for p in pts]

packing = (len(centres) * math.pi / 6 * d ** 3 / (math.pi * (R ** 2 - (R - P["layers"] * d) ** 2) * L)
           if case_name == "lined" and P["layers"] > 0 else 0.0)
deposit = {"model": P["deposit_model"]}
if P["deposit_model"] == "wallLayer":
    P["deposit_file"] = 1
    deposit["porosity"] = P["porosity"] or (1 - packing if packing else 0.5)
models = {"MorsiAlexanderDrag": yadefoam.drag_coeffs(P["voidage"], P["wall_correction"], P["min_gap"]),
          "rotationalDrag": {}}
vf = {"model": P["void_fraction"]}
if P["void_fraction"] == "diffusionKernel":
    vf.update(widthFactor=P["width"], width=P["min_width"])
yadefoam.prepare_case("conduit", case, tube, yadefoam.case_values(
    rho=P["rho_f"], mu=P["mu_f"], initial_U=tube.initial_velocity(tube.cell_centres()),
    inlet_U=lambda m: m.inlet_velocity(), end_time=1e9, fluid_dt=P["fluid_dt"], tol=1e-12,
    alpha_min=P["alpha_min"], void_fraction=vf, force_models=models, velocity_interpolation=P["interpolation"],
    displacement=False, two_way=bool(P["two_way"]), deposit=deposit), n_procs=int(P["n_procs"]))   # a fixed deposit displaces nothing; alpha_f jumps once, at the first exchange

mat = st.adhesive_material(1e7, 0.5, 0.0, 0.0, 0.0, 0.0, 0.0, 2795.0)
O.materials.append(mat)
# one parked sphere outside the mesh keeps FoamCoupling's id list non-empty for the clean tube
ids = [O.bodies.append(utils.sphere((-10 * L, 0, 0), a, material=mat))]
if P["deposit_file"]:
    # the same crystals, with the ids YADE would have given them, as the fluid's deposit list
    deposit_file.write_deposit_crystals(case, range(1, len(centres) + 1), centres, [d] * len(centres))
else:
    ids += [O.bodies.append(utils.sphere(c, a, material=mat)) for c in centres]
for i in ids:
    O.bodies[i].dynamic = False
O.dt = P["fluid_dt"]
fc = yadefoam.start_fluid(case, ids, int(P["n_procs"]))
O.engines = st.dem_engines(fc)
O.run(P["fluid_steps"], True)
F = np.array([O.forces.f(i) for i in ids[1:]]).reshape(-1, 3)   # (none with deposit_file)
T = np.array([O.forces.t(i) for i in ids[1:]]).reshape(-1, 3)
yadefoam.stop_fluid(fc)

# the solver's inlet-outlet drop at its last step (any number of ranks)
dp_end = float(foam_fields.read_csv(os.path.join(case, "postProcessing", "pressureDrop.csv"))["dp_Pa"][-1])
c = tube.cell_centres()
grad, last = float("nan"), None
if int(P["n_procs"]) == 1:   # axial pressure gradient in the core (r < R/2) over the middle third (serial fields)
    p_path = foam_case.written_field(case, "p")
    last = os.path.basename(os.path.dirname(p_path))
    p = foam_fields.read_internal_field(p_path)
    sel = (np.hypot(c[:, 1], c[:, 2]) < R / 2) & (c[:, 0] > L / 3) & (c[:, 0] < 2 * L / 3)
    grad = float(np.polyfit(c[sel, 0], p[sel] * P["rho_f"], 1)[0])   # p is kinematic
res = dict(params=P, n=len(centres), dpdx=grad, dp_end=dp_end, time=last, U=P["U"],
           wall_shear_rate=4 * P["U"] / R, dpdx_poiseuille=-8 * P["mu_f"] * P["U"] / R ** 2,
           packing=packing)
if P["deposit_model"] == "wallLayer":
    # the layer the solver built: the crystal volume it holds (its log) and the thickness of the
    # cells' wall faces over the middle third
    vols = re.findall(r"deposit wallLayer: crystal volume (\S+) m3", open(os.path.join(case, "log.scalePimpleFoam")).read())
    h = foam_fields.read_internal_field(foam_case.written_field(case, "depositThickness"))
    mid = (c[:, 0] > L / 3) & (c[:, 0] < 2 * L / 3)
    res.update(layer_volume=float(vols[-1]), crystal_volume=len(centres) * math.pi / 6 * d ** 3,
               layer_thickness=float(h[mid].mean()), porosity=deposit["porosity"])
if case_name == "sparse":
    # the undisturbed flow at the crystals: Poiseuille at r = R - a, and its shear rate at the wall
    res.update(F_mean=F.mean(0).tolist(), F_std=F.std(0).tolist(), T=T.tolist(), centres=np.array(centres).tolist(),
               u_centre=2 * P["U"] * (1 - ((R - a) / R) ** 2))
st.write_json(os.path.join(out, "result.json"), res)
print(f"{case_name}: {len(centres)} crystals, dp/dx {grad:.6g} Pa/m (Poiseuille {res['dpdx_poiseuille']:.6g})")
