"""Small coupled scenes for the fluid-solver tests (a Box duct from geometry.box, our solver
spawned by FoamCoupling), run inside bin/yade:
    bin/yade -n -x tests/fluid_cases.py <case> out=<dir> key=value ...
Each case writes <out>/result.json; the fluid case is <out>/case."""
import os
import re
import sys
import time

import numpy as np

sys.path.insert(0, os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
from scaledem.coupling import yadefoam  # noqa: E402
from scaledem.coupling import deposit_file  # noqa: E402
from scaledem.geometry.box import Box  # noqa: E402
from scaledem.foamio.foam_fields import read_csv  # noqa: E402
from scaledem.study import scene_tools as st  # noqa: E402
from scaledem.physics import STANDARD_GRAVITY  # noqa: E402
from yade import O  # noqa: E402

case_name = sys.argv[1]
P = st.parse_args(dict(
    out="runs/fluid_case", n_procs=1, rho_f=1000.0, mu_f=1e-3, rho_p=2000.0, d_p=1e-3,
    # geometry: box size and cells (flow/gravity axis is x)
    lx=60e-3, ly=30e-3, lz=30e-3, nx=6, ny=3, nz=3,
    fluid_dt=1e-3, fluid_steps=100, dem_sub=10, tol=1e-12,
    forces="MorsiAlexanderDrag,pressureGradient,virtualMass", voidage="none",
    void_fraction="diffusionKernel", width=1.0, U_in=0.0, shear=0.0, wall="noSlip", gravity=-STANDARD_GRAVITY,
    # packed bed: FCC lattice constant in particle diameters; kernel: particle positions
    fcc=1.561, x0=0.5, y0=0.5, z0=0.5, n_clump=0,
    # probe: held particles of these diameters [m], one per cell along the duct's middle row
    diameters="",
    # probe: centre heights above the y = 0 wall [m] (default: the middle row) and the velocity
    # "vx,vy,vz" the held particles are moved at [m/s]
    heights="", v_p="0,0,0",
    # drag coefficients: wallCorrection (none | FaxenBrenner) and its minGap (gap over radius)
    wall_correction="none", min_gap=0.1,
    # fluid velocity at a particle: cell | cellPoint
    interpolation="cell",
    # fixed: 1 lets particle 0 spin (translations held)
    spin_free=0,
    # 0: one-way coupling (the fluid does not feel the particles)
    two_way=1,
    # inflow ramp dU_x/dt [m/s^2]: the inlet velocity is U_in + accel t (one rank, shear = 0)
    accel=0.0,
    # held | relaxed (the drag applied every DEM step: YADE patch 0006, yade_plugin/RelaxedDrag)
    drag_coupling="held",
    # packed bed: the crystals in this downstream fraction of the duct are deposit crystals of the
    # fluid (constant/depositCrystals), not YADE bodies
    deposit_part=0.0,
    # dispersion: an n_side^3 lattice of free tracers (spacing 2 d, no contacts) at the box centre
    # in a fluid at rest whose turbulence is frozen at k, epsilon (fvOptions constraints, RAS flow);
    # the walk (none | LangevinRAS) with this Schmidt number
    n_side=4, k=1e-4, epsilon=1e-3, dispersion="none", sct=0.9,
    # dispersion, inhomogeneous: k = k (1 + k_wave sin(2 pi x / k_period)) with epsilon uniform,
    # frozen by switching the turbulence model off (nu_t from k and epsilon once, at the start);
    # n_long x n_side^2 tracers spread evenly over x in [0.1, 0.9] lx (y, z: the middle half);
    # drift: the walk's drift (wellMixed | none)
    k_wave=0.0, k_period=0.02, n_long=16, drift="wellMixed", walk_seed=1,
), sys.argv[2:])
out = os.path.abspath(P["out"])
case = os.path.join(out, "case")
box = Box((P["lx"], P["ly"], P["lz"]), (P["nx"], P["ny"], P["nz"]))
models = {}
for m in P["forces"].split(","):
    models[m] = (yadefoam.drag_coeffs(P["voidage"], P["wall_correction"], P["min_gap"])
                 if m.endswith("Drag") and m != "rotationalDrag" else {})
vf = {"model": P["void_fraction"]}
if P["void_fraction"] == "diffusionKernel":
    vf["widthFactor"] = P["width"]
g = (P["gravity"], 0.0, 0.0)


def flow(x):
    """Inflow and initial field: u_x = U_in + shear (y - ly/2) (uniform when shear = 0)."""
    u = np.zeros((len(x), 3))
    u[:, 0] = P["U_in"] + P["shear"] * (x[:, 1] - P["ly"] / 2)
    return u


turb = {}
if case_name == "dispersion":
    # inlet values that give k and epsilon (yadefoam.inlet_turbulence with U_ref = 1 m/s)
    turb = dict(flow="realizableKE", U_ref=1.0, turbulence_intensity=float(np.sqrt(P["k"] / 1.5)),
                turbulence_length=0.09 ** 0.75 * P["k"] ** 1.5 / P["epsilon"],
                dispersion={"model": P["dispersion"], "Sct": P["sct"], "drift": P["drift"],
                            "seed": int(P["walk_seed"])})
yadefoam.prepare_case("conduit", case, box, yadefoam.case_values(**turb,
    rho=P["rho_f"], mu=P["mu_f"], initial_U=flow(box.cell_centres()), inlet_U=lambda m: flow(m.inlet_face_centres),
    wall_U=P["wall"], gravity=g, end_time=1e9, fluid_dt=P["fluid_dt"], tol=P["tol"], alpha_min=0.2,
    trace_particles=1, void_fraction=vf, force_models=models, two_way=bool(P["two_way"]),
    velocity_interpolation=P["interpolation"], drag_relaxation=P["drag_coupling"] == "relaxed"), n_procs=P["n_procs"])
if case_name == "dispersion" and P["k_wave"]:
    if not 0 < P["k_wave"] < 1 or P["n_procs"] != 1:
        raise SystemExit("k_wave must be in (0, 1), with n_procs=1")
    kx = P["k"] * (1 + P["k_wave"] * np.sin(2 * np.pi * box.cell_centres()[:, 0] / P["k_period"]))
    for name, vals in (("k", kx), ("epsilon", np.full(len(kx), P["epsilon"]))):
        path = os.path.join(case, "0", name)
        text = open(path).read()
        field = "nonuniform List<scalar> %d\n(\n%s\n)" % (len(vals), "\n".join(repr(float(v)) for v in vals))
        text, n = re.subn(r"internalField\s+uniform\s+[^;]+;", lambda _: f"internalField {field};", text, count=1)
        assert n == 1, f"no uniform internalField in 0/{name}"
        open(path, "w").write(text)
    path = os.path.join(case, "constant", "turbulenceProperties")
    text, n = re.subn(r"turbulence\s+on;", "turbulence off;", open(path).read())
    assert n == 1, "no 'turbulence on' in turbulenceProperties"
    open(path, "w").write(text)
elif case_name == "dispersion":
    # frozen turbulence: OpenFOAM's fixed-value constraints hold k and epsilon in every cell
    with open(os.path.join(case, "system", "fvOptions"), "w") as fh:
        fh.write("FoamFile { version 2.0; format ascii; class dictionary; object fvOptions; }\n"
                 f"frozenTurbulence {{ type scalarFixedValueConstraint; active yes; selectionMode all; "
                 f"fieldValues {{ k {P['k']!r}; epsilon {P['epsilon']!r}; }} }}\n")
if P["drag_coupling"] not in ("held", "relaxed"):
    raise SystemExit(f"drag_coupling must be held or relaxed, got {P['drag_coupling']!r}")
if P["accel"]:
    if P["n_procs"] != 1 or P["shear"]:
        raise SystemExit("accel needs n_procs=1 and shear=0")
    # a linear table in time (OpenFOAM's uniformFixedValue): the whole plug flow accelerates
    u_path = os.path.join(case, "0", "U")
    with open(u_path) as fh:
        text = fh.read()
    T = 1e3
    ramp = f"inlet {{ type uniformFixedValue; uniformValue table ((0 ({P['U_in']!r} 0 0)) ({T!r} ({P['U_in'] + P['accel'] * T!r} 0 0))); }}"
    text, n = re.subn(r"inlet\s*\{[^}]*\}", ramp, text, count=1)
    assert n == 1, "no inlet patch in 0/U"
    with open(u_path, "w") as fh:
        fh.write(text)

mat = st.adhesive_material(1e7, 0.5, 0.0, 0.0, 0.0, 0.0, 0.0, P["rho_p"])
O.materials.append(mat)
r = P["d_p"] / 2
L = np.array([P["lx"], P["ly"], P["lz"]])

if case_name == "settling":
    # one sphere released at rest on the column axis, high up; it settles along -x
    centres = [(0.8 * P["lx"], P["ly"] / 2, P["lz"] / 2)]
elif case_name == "packed_bed":
    # FCC lattice (constant a = fcc * d) filling the whole duct: alpha_p = 4 V_p / a^3 in every
    # cell when the cell size is a multiple of a; offset a/4 keeps centres off the cell faces
    a = P["fcc"] * P["d_p"]
    basis = np.array([[0, 0, 0], [0.5, 0.5, 0], [0.5, 0, 0.5], [0, 0.5, 0.5]]) * a
    n = np.round(L / a).astype(int)
    grid = np.stack(np.meshgrid(*[np.arange(k) for k in n], indexing="ij"), -1).reshape(-1, 3) * a
    centres = (grid[:, None, :] + basis[None] + a / 4).reshape(-1, 3)
elif case_name == "fixed":
    # particles held still at (x0, y0, z0) (fractions of the box); n_clump > 0 stacks that many
    # at the same spot to over-pack its cell
    c = np.array([P["x0"], P["y0"], P["z0"]]) * L
    centres = [tuple(c)] * max(1, P["n_clump"])
elif case_name == "probe":
    # cell i of the middle row (y, z) holds particle i at its centre: one particle per cell, so
    # with centreCell alpha_f = 1 - V_p / V_cell exactly
    h = L / np.array([P["nx"], P["ny"], P["nz"]])
    n_probe = len(P["diameters"].split(","))
    ys = [float(y) for y in P["heights"].split(",")] if P["heights"] else [(P["ny"] // 2 + 0.5) * h[1]] * n_probe
    if len(ys) != n_probe:
        raise SystemExit(f"probe: {len(ys)} heights for {n_probe} diameters")
    centres = [((i + 0.5) * h[0], ys[i], (P["nz"] // 2 + 0.5) * h[2]) for i in range(n_probe)]
elif case_name == "dispersion" and P["k_wave"]:
    n, nl = int(P["n_side"]), int(P["n_long"])
    axes = [(np.arange(nl) + 0.5) / nl * 0.8 + 0.1] + [(np.arange(n) + 0.5) / n * 0.5 + 0.25] * 2
    centres = np.stack(np.meshgrid(*axes, indexing="ij"), -1).reshape(-1, 3) * L
elif case_name == "dispersion":
    n = int(P["n_side"])
    grid = np.stack(np.meshgrid(*[np.arange(n)] * 3, indexing="ij"), -1).reshape(-1, 3)
    centres = L / 2 + (grid - (n - 1) / 2) * 2 * P["d_p"]
else:
    raise SystemExit(f"unknown case '{case_name}'; known: settling, packed_bed, fixed, probe, dispersion")

if case_name == "probe":
    from yade import utils
    ds = [float(x) for x in P["diameters"].split(",")]
    if len(ds) > P["nx"]:
        raise SystemExit(f"probe: {len(ds)} diameters need nx >= {len(ds)}, got nx = {P['nx']}")
    ids = [O.bodies.append(utils.sphere(c, dd / 2, material=mat)) for c, dd in zip(centres, ds)]
else:
    centres = np.asarray(centres, float).reshape(-1, 3)
    dep = centres[:, 0] > (1 - P["deposit_part"]) * P["lx"] if case_name == "packed_bed" else np.zeros(len(centres), bool)
    if dep.any():
        deposit_file.write_deposit_crystals(case, np.arange(dep.sum()) + len(centres) + 10, centres[dep], [P["d_p"]] * int(dep.sum()))
    ids = st.add_spheres([tuple(c) for c in centres[~dep]], r, mat)
if case_name == "dispersion":
    for i in ids:   # tracers: the collider pairs them with the fluid's domain (mask 1), never with each other
        O.bodies[i].groupMask = 3
elif case_name != "settling":
    for i in ids:
        O.bodies[i].dynamic = False
        if case_name == "probe":
            O.bodies[i].state.vel = tuple(float(v) for v in P["v_p"].split(","))
    if case_name == "fixed" and P["spin_free"]:
        O.bodies[ids[0]].dynamic = True
        O.bodies[ids[0]].state.blockedDOFs = "xyz"
O.dt = P["fluid_dt"] / P["dem_sub"]
fc = yadefoam.start_fluid(case, ids, P["n_procs"])
O.engines = st.dem_engines(fc, gravity=g)
if case_name == "dispersion":
    next(e for e in O.engines if e.label == "collider").avoidSelfInteractionMask = 2

hist = {"t": [], "vel": [], "pos": [], "angVel": [], "F": [], "F_each": []}
t0 = time.time()
for k in range(P["fluid_steps"]):
    O.run(P["dem_sub"], True)
    hist["t"].append(O.time)
    b = O.bodies[ids[0]]
    hist["vel"].append(list(b.state.vel))
    hist["pos"].append(list(b.state.pos))
    hist["angVel"].append(list(b.state.angVel))
    # hydrodynamic force on all particles (the only force on non-dynamic bodies)
    hist["F"].append(list(np.sum([np.array(O.forces.f(i)) for i in ids], axis=0)))
    if case_name == "probe":
        hist["F_each"].append([list(O.forces.f(i)) for i in ids])
    if case_name == "dispersion":   # mean squared displacement per component from the start
        x = np.array([O.bodies[i].state.pos for i in ids]) - centres
        hist.setdefault("msd", []).append(list(np.mean(x ** 2, axis=0)))
wall = time.time() - t0
yadefoam.stop_fluid(fc)
if case_name == "dispersion":
    hist["pos_all"] = [list(O.bodies[i].state.pos) for i in ids]
cpl = read_csv(os.path.join(case, "postProcessing", "coupling.csv"))
st.write_json(os.path.join(out, "result.json"), dict(
    F_deposit=[float(cpl[f"F_deposit_{c}"][-1]) for c in "xyz"], n_deposit=int(dep.sum()) if case_name != "probe" else 0,
    params=P, n_particles=len(ids), V_p=float(np.pi / 6 * P["d_p"] ** 3), cell_size=list(box.cell_size),
    cell_centres=box.cell_centres().tolist(), centres=np.asarray(centres).tolist(), wall_seconds=wall, **hist))
print(f"{case_name}: {len(ids)} particles, {P['fluid_steps']} fluid steps in {wall:.1f} s")
