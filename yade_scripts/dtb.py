"""Dynamic Tube Blocking study: crystals injected at the solid rate into the helical capillary
of a scene file, laminar coupled flow, deposits per wall region, pressure drop over time.

    bin/yade -n -x yade_scripts/dtb.py scene=yade_scripts/scenes/dtb_case_I.toml scale=default out=runs/dtb_I
    ... resume=1        continues from the last checkpoint (outputs written so far are kept)
    ... t_end=, soften=, injection=   override the scale's values (bench/dtb_accelerations.py)

Writes in <out>: series.csv (t, dp, adhered mass/count, ledger, frozen, wall time), regions.csv
(adhered mass per region), vtk/particles_*.vtu, case/ (the fluid case: pressureDrop.csv,
coupling.csv, fields), checkpoint.{json,npz}, run.json (parameters, accelerations, timings).
"""
import math
import os
import shutil
import sys
import time

import numpy as np

sys.path.insert(0, os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
from coupling import yadefoam  # noqa: E402
from geometry import coil  # noqa: E402
from yade_scripts import scene_file  # noqa: E402
from yade_scripts import scene_tools as st  # noqa: E402
from yade_scripts.study import Progress, StudyOutputs  # noqa: E402

P = st.parse_args(dict(scene="yade_scripts/scenes/dtb_case_I.toml", scale="default", out="", resume=False,
                       t_end=0.0, soften=0.0, injection=0.0, n_procs=1, seed=1, safety=0.3))
try:
    S = scene_file.load(P["scene"])
    R = dict(scene_file.scale(S, P["scale"]))
except scene_file.SceneFileError as e:
    raise SystemExit(f"dtb: {e}")
for key in ("t_end", "soften", "injection"):   # command-line overrides of the scale (0: keep)
    if P[key] < 0 or (key == "soften" and 0 < P[key] < 1):
        raise SystemExit(f"dtb: {key} = {P[key]} is invalid ({'>= 1' if key == 'soften' else '> 0'}, or 0 for the scale's value)")
    if P[key] > 0:
        R[key] = P[key]
if not 0 < P["safety"] <= 1:
    raise SystemExit(f"dtb: safety = {P['safety']} must be in (0, 1] (fraction of the critical DEM step)")
if P["n_procs"] != 1:
    raise SystemExit(f"dtb: n_procs = {P['n_procs']}: the study runs its fluid on one rank (the precursor, "
                     "checkpoints and resume use the serial case layout)")
name = os.path.splitext(os.path.basename(P["scene"]))[0]
out_dir = os.path.abspath(P["out"] or os.path.join("runs", f"{name}_{P['scale']}"))
out = StudyOutputs(out_dir, P["resume"])
case = os.path.join(out_dir, "case")

from yade import O, AdhesiveTimeStep, CrystalInjector, DepositTracker, MassLedger, OutletRemover  # noqa: E402

f, c, k, g = S["fluid"], S["crystals"], S["contact"], S["geometry"]
tube = coil.coil(S, length=R["length"])
U = coil.mean_velocity(S)
R_tube, d = g["inner_diameter"] / 2, c["d"]
gravity = (0.0, 0.0, -9.81)
fluid_dt = R["fluid_dt"]
steps = {"output": R["output_dt"], "vtk": R["vtk_dt"], "checkpoint": R["checkpoint_dt"]}
n_of = {key: max(1, int(round(v / fluid_dt))) for key, v in steps.items()}   # in fluid steps
write_every = n_of["checkpoint"]   # the fluid writes its fields at every checkpoint
PRECURSOR = 10e-3   # s of particle-free flow before the crystals (tests/test_postproc: developed by then)
FLUID_STATE = ("U", "p", "phi", "alphaf")   # what a fluid time folder needs for a restart

# --- materials and the DEM step (softer contacts are one of the named accelerations) ----------
# Constant adhesion pulls a crystal over the whole wall range: it arrives at
# v = sqrt(2 F_adh delta_pw / m) and stops within delta = sqrt(2 F_adh delta_pw / K1), K1 = E r.
# Beyond half a radius a softened contact lets crystals tunnel through the wall.
m_p = c["rho"] * math.pi / 6 * d ** 3
F_adh = c["f_adh"] * 9.81 * m_p
overlap = math.sqrt(2 * F_adh * k["range_pw"] / (k["E"] / R["soften"] * d / 2))
if overlap > 0.25 * d:
    raise SystemExit(f"dtb: [scales.{P['scale']}] soften = {R['soften']:g} is too soft: a crystal pulled over the wall "
                     f"range hits the wall with an overlap of {overlap / (d / 2):.2f} radii (limit 0.5); use soften <= "
                     f"{R['soften'] * (0.25 * d / overlap) ** 2:.3g}")
mat = st.adhesive_material(k["E"] / R["soften"], k["e_pp"], k["mu_s"], k["mu_d"], c["f_adh"], k["range_pp"],
                           k["range_pw"], c["rho"])
O.materials.append(mat)
probe = st.add_spheres([(0, 0, 10.0)], d / 2, mat)
dt_crit = AdhesiveTimeStep(automatic=False).critical()
for i in probe:
    O.bodies.erase(i)
sub = max(1, math.ceil(fluid_dt / (P["safety"] * dt_crit)))
O.dt = fluid_dt / sub          # the fluid step is an exact multiple of the DEM step

# --- walls, regions ---------------------------------------------------------------------------
tris, region_of, regions = coil.wall_regions(tube, int(g["segments"]))
restDuration = 5 * fluid_dt
wall_ids = st.add_walls(tris, mat)
tracker = DepositTracker(freeze=bool(R["freeze"]), iterPeriod=2 * sub, restDuration=restDuration, label="deposits")   # freezing checked every 2 fluid steps
for r in regions:
    ids = [wid for wid, rn in zip(wall_ids, region_of) if rn == r]
    if ids:
        tracker.setRegion(r, ids)

# --- the fluid case ---------------------------------------------------------------------------
ledger = MassLedger()
t0 = 0.0
if P["resume"]:
    meta, arr = out.load_checkpoint()
    if meta["scene"] != os.path.abspath(P["scene"]) or meta["scale"] != P["scale"]:
        raise SystemExit(f"dtb: RESUME with scene/scale {P['scene']}/{P['scale']}, but the checkpoint in {out_dir} "
                         f"is {meta['scene']}/{meta['scale']}")
    t0 = meta["t"]
    tname = None
    for tdir in os.listdir(case):
        try:
            tv = float(tdir)
        except ValueError:
            continue
        if tv > t0 * (1 + 1e-9):
            shutil.rmtree(os.path.join(case, tdir))   # fluid states later than the checkpoint
        elif abs(tv - t0) <= 1e-9 * max(t0, 1e-30):
            tname = tdir
    if tname is None or not all(os.path.exists(os.path.join(case, tname, fld)) for fld in FLUID_STATE):
        raise SystemExit(f"dtb: RESUME: the fluid case has no complete time folder at the checkpoint t = {t0}")
    out.truncate_after(t0, ["series", "regions"])
    out.truncate_after(t0, [os.path.join(case, "postProcessing", n) for n in ("pressureDrop.csv", "coupling.csv")], "time")
    centres, radii = arr["pos"], arr["radius"]
else:
    if os.path.exists(out.ckpt + ".json"):
        os.remove(out.ckpt + ".json")
    for n in ("series", "regions"):
        if os.path.exists(out.csv_path(n)):
            os.remove(out.csv_path(n))
    values = dict(
        RHO_F=f["rho"], NU_F=f["mu"] / f["rho"], SIMULATION_TYPE="laminar",
        U_INIT=yadefoam.vector_field(tube.poiseuille(tube.cell_centres(), U)),
        INLET_U=lambda t: yadefoam.vector_field(t.inlet_profile(U)), GRAVITY="(%r %r %r)" % gravity,
        END_TIME=PRECURSOR, FLUID_DT=fluid_dt, WRITE_INTERVAL=int(round(PRECURSOR / fluid_dt)), P_TOL=1e-8, U_TOL=1e-8,
        ALPHA_MIN=0.3, TRACE_PARTICLES=0, DISPLACEMENT="false",
        FORCE_MODELS=yadefoam.force_models_block(scene_file.force_models(S)))
    # precursor: the clean coil's Dean flow takes ~10 ms to develop from the Poiseuille start;
    # run it alone first, so the pressure rise of the study is fouling, not flow development
    yadefoam.prepare_case("conduit", case, tube, values)
    yadefoam.develop_clean_flow(case)
    yadefoam.set_control(case, endTime=1e9, writeInterval=write_every)
    centres, radii = np.zeros((0, 3)), np.zeros(0)

# particles of a checkpoint come back; one parked sphere far away keeps FoamCoupling's id list
# non-empty before the first injection (it overlaps no fluid box, so it is never sent)
park = st.add_spheres([tube.points.max(0) + 1.0], d / 2, mat)[0]
O.bodies[park].dynamic = False
restored = [O.bodies.append(__import__("yade").utils.sphere(tuple(x), float(r), material=mat)) for x, r in zip(centres, radii)]
if P["resume"]:
    for i, b in enumerate(restored):
        O.bodies[b].state.vel = tuple(arr["vel"][i])
        O.bodies[b].state.angVel = tuple(arr["angVel"][i])
    ledger.restore(meta["ledger"], restored)
# YADE time restarts at 0 on resume (O.time is read-only); our outputs count fluid steps instead

pos0, tan0, _, _ = tube.centreline.frame(np.array([0.0, tube.centreline.length]))
rate = scene_file.solid_mass_rate(S) * R["injection"]
fc = yadefoam.start_fluid(case, [park] + restored, P["n_procs"])
injector = CrystalInjector(massRate=rate, diameter=d, centre=tuple(pos0[0]), normal=tuple(tan0[0]),
                           outerRadius=0.8 * R_tube, depth=2 * d, velocity=tuple(U * tan0[0]), material=mat,
                           ledger=ledger, coupling=fc, seed=P["seed"] + int(round(t0 / fluid_dt)), label="injector")
lo, hi = tube.points.min(0) - 2 * R_tube, tube.points.max(0) + 2 * R_tube
remover = OutletRemover(point=tuple(pos0[1]), normal=tuple(tan0[1]), outletRadius=2 * R_tube, domainMin=tuple(lo),
                        domainMax=tuple(hi), ledger=ledger, coupling=fc, label="remover")
O.engines = st.dem_engines(fc, gravity=gravity, range_factor=1 + k["range_pp"] / d, wall_range=k["range_pw"],
                           extra=[injector, remover, tracker, AdhesiveTimeStep(automatic=False, interval=10000)],
                           verlet_dist=0.2 * d)

# --- the run ----------------------------------------------------------------------------------
def ledger_state():
    return dict(injectedCount=ledger.injectedCount, injectedMass=ledger.injectedMass, removedCount=ledger.removedCount,
                removedMass=ledger.removedMass, lostReasons=list(ledger.lostReasons), lostCounts=list(ledger.lostCounts),
                lostMasses=list(ledger.lostMasses))


def crystals():
    return [b for b in O.bodies if b and b.id != park and b.shape.__class__.__name__ == "Sphere"]


def last_dp():
    path = os.path.join(case, "postProcessing", "pressureDrop.csv")
    with open(path, "rb") as fh:
        fh.seek(0, 2)
        fh.seek(max(0, fh.tell() - 400))
        line = fh.read().decode().strip().splitlines()[-1]
    try:
        return float(line.split(",")[1])
    except (IndexError, ValueError):
        return float("nan")


n_total = int(round(R["t_end"] / fluid_dt))
n_done = int(round(t0 / fluid_dt))
progress = Progress(t0, R["t_end"])
wall0 = time.time()
def fluid_written(t, timeout=60.0):
    """Waits for the fluid's time folder at t (the solver writes it while YADE goes on)."""
    t1 = time.time() + timeout
    while time.time() < t1:
        for tdir in os.listdir(case):
            try:
                tv = float(tdir)
            except ValueError:
                continue
            if abs(tv - t) <= 1e-9 * t and all(os.path.exists(os.path.join(case, tdir, x)) for x in FLUID_STATE):
                time.sleep(0.2)   # the last field may still be being written
                return
        time.sleep(0.1)
    raise SystemExit(f"dtb: the fluid did not write its state at t = {t} within {timeout} s (see {case}/log.scalePimpleFoam)")


while n_done < n_total:
    n_next = min([n_total] + [(n_done // n + 1) * n for n in n_of.values()])   # next output of any kind
    O.run((n_next - n_done) * sub, True)
    n_done = n_next
    t = n_done * fluid_dt
    tracker.update()
    if n_done % n_of["output"] == 0 or n_done == n_total:
        out.row("series", dict(t=t, dp_Pa=last_dp(), adhered_mass_kg=tracker.adheredMass,
                               adhered_count=tracker.adheredCount, injected_mass_kg=ledger.injectedMass,
                               present_mass_kg=ledger.presentMass(), removed_mass_kg=ledger.removedMass,
                               lost_mass_kg=sum(ledger.lostMasses), n_frozen=tracker.nFrozen,
                               n_particles=ledger.presentCount(), wall_s=time.time() - wall0))
        out.row("regions", dict(t=t, **{rn: m for rn, m in zip(tracker.regionNames, tracker.regionMass)}))
    if n_done % n_of["vtk"] == 0 or n_done == n_total:
        bs = crystals()
        out.vtk(n_done, [b.state.pos for b in bs], dict(
            radius=[b.shape.radius for b in bs], velocity=[tuple(b.state.vel) for b in bs],
            region=[tracker.bodyRegion(b.id) for b in bs]))
    if n_done % n_of["checkpoint"] == 0 or n_done == n_total:
        if n_done % n_of["checkpoint"] == 0:
            fluid_written(t)   # a checkpoint never gets ahead of the fluid state it resumes with
        bs = crystals()
        out.save_checkpoint(t, dict(pos=np.array([b.state.pos for b in bs]).reshape(-1, 3),
                                    vel=np.array([b.state.vel for b in bs]).reshape(-1, 3),
                                    angVel=np.array([b.state.angVel for b in bs]).reshape(-1, 3),
                                    radius=np.array([b.shape.radius for b in bs])),
                            dict(scene=os.path.abspath(P["scene"]), scale=P["scale"], ledger=ledger_state()))
    progress.show(t, f"crystals {ledger.presentCount()}  adhered {tracker.adheredCount}")
progress.done()
wall = time.time() - wall0
yadefoam.stop_fluid(fc)
st.write_json(os.path.join(out_dir, "run.json"), dict(
    scene=os.path.abspath(P["scene"]), scale_name=P["scale"], scale=R, params=P, title=S["title"],
    accelerations={"softer contacts (E divided by)": R["soften"], "injection rate multiplied by": R["injection"],
                   "coil length simulated / full length": R["length"] / g["length"],
                   "frozen deposits": bool(R["freeze"]),
                   "fluid displaced by crystals in continuity (displacementContinuity)": "off (spikes otherwise)"},
    dem_dt=O.dt, dem_dt_crit=dt_crit, dem_steps_per_fluid_step=sub, fluid_dt=fluid_dt, mass_rate_kg_s=rate,
    mean_velocity=U, dean_number=coil.dean_number(S), cells=tube.n_cells, regions=regions,
    resumed_from=t0, wall_seconds_this_run=wall, ledger=ledger_state(), present_mass_kg=ledger.presentMass()))
print(f"dtb: {name} scale {P['scale']}: t = {n_done * fluid_dt:.4g} s in {wall:.0f} s; outputs in {out_dir}")
