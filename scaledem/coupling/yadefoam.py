"""Glue between a YADE scene and our OpenFOAM solver: fill a case template from foam_cases/,
write the mesh from the scene's geometry, decompose it, and start/stop the solver through
YADE's FoamCoupling engine (which spawns it with MPI_Comm_spawn).

Used inside YADE (bin/yade); the case functions also work from plain python3.
"""
import math
import os
import re
import shutil
import subprocess
import sys

import numpy as np

from scaledem import REPO
from scaledem.foamio.case import foam_run, foam_value, latest_time, time_folders, vector_field
from scaledem.coupling.models import DISPERSION_DRIFTS, DISPERSION_MODELS, FLOW_MODELS

CASES = os.path.join(REPO, "foam_cases")


# the U (and k, epsilon) linear solver: "smooth" for the conduits (PBiCGStab breaks down on an
# exactly-zero component, a straight pipe's cross-flow), "krylov" where the symGaussSeidel smoother
# diverges: across a rotational cyclic pair (the valve's sector seams: residual 1e23 at the second
# step, where PBiCGStab/DILU converges in 4 iterations)
U_SOLVERS = {"smooth": "solver smoothSolver; smoother symGaussSeidel;",
             "krylov": "solver PBiCGStab; preconditioner DILU;"}


def drag_coeffs(voidage="none", wall_correction="none", min_gap=0.1):
    """The coefficients of a drag model entry (solver names): dense-regime closure, wall
    correction and its floor (coupling/scalePimpleFoam/forceModels/drag.H)."""
    return {"voidage": voidage, "wallCorrection": wall_correction, "minGap": float(min_gap)}


def force_models_block(models):
    """{'MorsiAlexanderDrag': {}, ...} -> the forceModels entries of couplingProperties."""
    return "\n".join(f"    {name} {foam_value(coeffs or {})}" for name, coeffs in models.items())


def _velocity(v):
    """A velocity for a template: a 3-vector (uniform) or an (N,3) array (nonuniform)."""
    a = np.asarray(v, float)
    if a.shape == (3,):
        return "uniform (%r %r %r)" % tuple(float(x) for x in a)
    return vector_field(a)


def inlet_turbulence(U, intensity, length):
    """k and epsilon of an inlet with turbulence intensity I and mixing length l:
    k = 1.5 (I U)^2, epsilon = C_mu^0.75 k^1.5 / l (C_mu = 0.09)."""
    k = 1.5 * (intensity * U) ** 2
    return dict(K_IN=k, EPSILON_IN=0.09 ** 0.75 * k ** 1.5 / length)


def case_values(*, rho, mu, fluid_dt, end_time, initial_U, inlet_U, gravity=(0.0, 0.0, 0.0), flow="laminar",
                U_ref=None, turbulence_intensity=None, turbulence_length=None, force_models=None,
                void_fraction=None, alpha_min=0.3, tol=1e-8, write_interval=10 ** 9, trace_particles=0,
                displacement=True, wall_U="noSlip", two_way=True, velocity_interpolation="cell", deposit=None,
                flow_hold=0.0, flow_hold_settle=1e-4, drag_relaxation=False, u_solver="smooth", dispersion=None,
                sector_images=None, ddt_corr=-1.0):
    """The one builder of the values of the conduit template (foam_cases/conduit), for scenes,
    tests and benches alike.
    initial_U: a vector or (cells,3) array at the cell centres; inlet_U: a vector, or a callable
    mesh -> (faces,3) array at the inlet face centres (called once the mesh is written).
    flow: 'laminar' or 'realizableKE' (then U_ref, turbulence_intensity and turbulence_length
    give the inlet k and epsilon). force_models: {name: coeffs} of the solver's forceModels.
    void_fraction: {'model': ..., coeffs}, default diffusionKernel with widthFactor 1.
    tol: absolute tolerance of the p and U linear solvers. two_way False: one-way coupling, the
    fluid does not feel the particles. velocity_interpolation: the fluid velocity the force
    models see at a particle, 'cell' (its cell's centre value) or 'cellPoint' (interpolated to
    its centre, walls at zero). deposit: how the fluid feels constant/depositCrystals,
    {'model': 'particles'} (the default) or {'model': 'wallLayer', 'porosity': eps}. flow_hold: the
    flow held until the deposit's drag changes by this fraction of dp x A, then solved until dp
    changes by less than flow_hold_settle per step (0: solved every step; flowHold/flowHold.H).
    drag_relaxation: YADE applies the drag at every DEM step from the exchange's drag coefficient
    and fluid velocity and the fluid feels its mean (start_fluid and dem_engines follow the case).
    u_solver: a key of U_SOLVERS (the geometry's `u_solver`, where it has one). dispersion: the
    turbulent fluctuation the particles see, {'model': 'none'} (the default) or {'model':
    'LangevinRAS', 'Sct': 0.9, 'seed': 1, 'drift': 'wellMixed' | 'none'} (a RAS flow only;
    scalePimpleFoam/dispersion/dispersionModel.H). sector_images: a sector mesh's seams (a geometry's
    `seams`: axisPoint, axis, angle [rad]): a particle found in no cell is coupled at its image
    rotated by +-angle (an agglomerate member beyond a seam). ddt_corr: the coefficient of the face
    flux's time-derivative correction (-1: OpenFOAM's fvc::ddtCorr; 1: full, the steady flow
    independent of the step; scene_file.DDT_CORRECTIONS)."""
    if not (ddt_corr == -1 or 0 <= ddt_corr <= 1):
        raise ValueError(f"ddt_corr must be -1 (OpenFOAM's) or in [0, 1], got {ddt_corr!r}")
    if u_solver not in U_SOLVERS:
        raise ValueError(f"u_solver must be one of {', '.join(U_SOLVERS)}, got {u_solver!r}")
    deposit = dict(deposit or {"model": "particles"})
    if deposit.get("model") not in ("particles", "wallLayer"):
        raise ValueError(f"deposit model must be 'particles' or 'wallLayer', got {deposit.get('model')!r}")
    if deposit["model"] == "wallLayer" and not 0 < deposit.get("porosity", -1) < 1:
        raise ValueError(f"deposit wallLayer needs a porosity in (0, 1), got {deposit.get('porosity')!r}")
    if not (flow_hold >= 0 and flow_hold_settle > 0):
        raise ValueError(f"flow_hold must be >= 0 and flow_hold_settle > 0, got {flow_hold!r}, {flow_hold_settle!r}")
    if velocity_interpolation not in ("cell", "cellPoint"):
        raise ValueError(f"velocity_interpolation must be 'cell' or 'cellPoint', got {velocity_interpolation!r}")
    if flow not in FLOW_MODELS:
        raise ValueError(f"flow model {flow!r} is not one of {', '.join(FLOW_MODELS)}")
    dispersion = dict(dispersion or {"model": "none"})
    if dispersion.get("model") not in DISPERSION_MODELS:
        raise ValueError(f"dispersion model must be one of {', '.join(DISPERSION_MODELS)}, got {dispersion.get('model')!r}")
    if dispersion["model"] != "none" and flow == "laminar":
        raise ValueError(f"dispersion model {dispersion['model']} needs a RAS flow (k and nu_t), not flow laminar")
    if not dispersion.get("Sct", 1.0) > 0:
        raise ValueError(f"dispersion Sct (turbulent Schmidt number) must be > 0, got {dispersion['Sct']!r}")
    if dispersion.get("drift", "wellMixed") not in DISPERSION_DRIFTS:
        raise ValueError(f"dispersion drift must be one of {', '.join(DISPERSION_DRIFTS)}, got {dispersion['drift']!r}")
    values = dict(
        RHO_F=float(rho), NU_F=float(mu) / float(rho), FLUID_DT=float(fluid_dt), END_TIME=float(end_time),
        WRITE_INTERVAL=int(write_interval), GRAVITY="(%r %r %r)" % tuple(float(g) for g in gravity),
        U_INIT=_velocity(initial_U),
        INLET_U=(lambda m: _velocity(inlet_U(m))) if callable(inlet_U) else _velocity(inlet_U),
        U_SOLVER=U_SOLVERS[u_solver], P_TOL=float(tol), U_TOL=float(tol), ALPHA_MIN=float(alpha_min), TRACE_PARTICLES=int(trace_particles),
        DISPLACEMENT="true" if displacement else "false", WALL_U=wall_U, TWO_WAY="true" if two_way else "false",
        VELOCITY_INTERPOLATION=velocity_interpolation, DEPOSIT=deposit,
        FLOW_HOLD=dict(dpChange=float(flow_hold), settle=float(flow_hold_settle)),
        DRAG_RELAXATION="true" if drag_relaxation else "false", DISPERSION=dispersion, DDT_CORR=float(ddt_corr),
        SECTOR_IMAGES="" if not sector_images else "sectorImages " + foam_value(dict(
            origin=tuple(float(x) for x in sector_images["axisPoint"]), axis=tuple(float(x) for x in sector_images["axis"]),
            angle=math.degrees(sector_images["angle"]))) + ";",
        VOID_FRACTION=dict(void_fraction or {"model": "diffusionKernel", "widthFactor": 1.0}),
        FORCE_MODELS=force_models_block(force_models or {}),
        SIMULATION_TYPE="laminar" if flow == "laminar" else "RAS",
        K_IN=1e-8, EPSILON_IN=1e-10)   # inlet turbulence; read only with simulationType RAS
    if flow == "realizableKE":
        missing = [k for k, v in (("U_ref", U_ref), ("turbulence_intensity", turbulence_intensity),
                                  ("turbulence_length", turbulence_length)) if not (v is not None and v > 0)]
        if missing:
            raise ValueError(f"flow realizableKE needs {', '.join(missing)} > 0")
        values.update(inlet_turbulence(U_ref, turbulence_intensity, turbulence_length))
    return values


def prepare_case(template, case_dir, mesh, values, n_procs=1):
    """Copies foam_cases/<template> to case_dir, substitutes every @NAME@ from values
    (case_values(); a missing one is an error that names it), writes the mesh (any geometry
    with write_polymesh) and, for n_procs > 1, decomposes it."""
    src = os.path.join(CASES, template)
    if not os.path.isdir(src):
        raise FileNotFoundError(f"case template foam_cases/{template} does not exist")
    if n_procs < 1:
        raise ValueError(f"n_procs must be >= 1, got {n_procs}")
    values = dict(values)
    values.setdefault("N_PROCS", n_procs)
    # OpenFOAM's 'simple' decomposition, cut along the mesh's longest extent
    n = [1, 1, 1]
    n[int(np.argmax(np.ptp(np.asarray(mesh.points), axis=0)))] = values["N_PROCS"]
    values.setdefault("DECOMPOSE_N", tuple(n))
    if os.path.exists(case_dir):
        shutil.rmtree(case_dir)
    shutil.copytree(src, case_dir)
    mesh.write_polymesh(os.path.join(case_dir, "constant", "polyMesh"))
    if "INLET_U" in values and callable(values["INLET_U"]):
        values["INLET_U"] = values["INLET_U"](mesh)
    for root, _, files in os.walk(case_dir):
        if "polyMesh" in root:
            continue
        for f in files:
            path = os.path.join(root, f)
            text = open(path).read()

            def sub(m):
                key = m.group(1)
                if key not in values:
                    raise KeyError(f"case template {template}: no value given for @{key}@ in {os.path.relpath(path, case_dir)}")
                return foam_value(values[key])

            new = re.sub(r"@([A-Z0-9_]+)@", sub, text)
            if new != text:
                open(path, "w").write(new)
    if n_procs > 1:
        decompose(case_dir)
    return case_dir


def decompose(case_dir):
    """Splits the case (its 0/ folder) over the ranks of system/decomposeParDict."""
    foam_run(["decomposePar", "-force"], case_dir)


def set_flow_hold(case_dir, flow_hold, flow_hold_settle):
    """Sets constant/couplingProperties' flowHold entry (case_values' flow_hold, flow_hold_settle)."""
    path = os.path.join(case_dir, "constant", "couplingProperties")
    text, n = re.subn(r"^flowHold\s+\{[^}]*\};", f"flowHold        {{ dpChange {float(flow_hold)!r}; settle {float(flow_hold_settle)!r}; }};",
                      open(path).read(), flags=re.M)
    if n != 1:
        raise KeyError(f"{path} has no single flowHold entry")
    open(path, "w").write(text)


def set_control(case_dir, **entries):
    """Sets entries of system/controlDict (endTime, writeInterval, ...)."""
    path = os.path.join(case_dir, "system", "controlDict")
    text = open(path).read()
    for k, v in entries.items():
        text, n = re.subn(rf"^{k}\s+[^;]*;", f"{k} {foam_value(v)};", text, flags=re.M)
        if n != 1:
            raise KeyError(f"controlDict of {case_dir} has no single entry {k}")
    open(path, "w").write(text)


def flow_state(flow):
    """The fields of a time folder that hold the flow state of flow model `flow`."""
    return ("U", "p", "phi") + (("k", "epsilon", "nut") if flow != "laminar" else ())


# every flow-state field any model has (the precursor copies those present)
FLOW_STATE = flow_state("realizableKE")


def develop_clean_flow(case_dir, settle=None):
    """Runs our solver alone (no particles, serial, on the undecomposed case) to the case's
    endTime and makes its last state the initial one (0/U, p, phi and the turbulence fields);
    its outputs are removed (its dp history kept as precursor_pressureDrop.csv), so the study
    starts at t = 0. Decompose after it. settle = (dt, n): then n more steps of dt (a precursor run
    at a longer step than the study's: the pressure's step-dependent flux correction relaxes over
    a time of its own after a change of step, which a held flow would otherwise freeze)."""
    exe = standalone_solver()
    log = os.path.join(case_dir, "log.precursor")
    with open(log, "w") as fh:
        rc = subprocess.call([exe, "-case", case_dir], stdout=fh, stderr=subprocess.STDOUT)
    if rc == 0 and settle is not None and settle[1] > 0:
        dt, n = settle
        end = time_folders(case_dir)[latest_time(case_dir)]
        set_control(case_dir, deltaT=dt, endTime=end + n * dt, writeInterval=n)
        with open(log, "a") as fh:
            rc = subprocess.call([exe, "-case", case_dir], stdout=fh, stderr=subprocess.STDOUT)
    if rc != 0:
        raise RuntimeError(f"precursor flow run failed (exit {rc}); log: {log}")
    last = os.path.join(case_dir, latest_time(case_dir))
    if os.path.basename(last) == "0":
        raise RuntimeError(f"precursor flow run wrote no time folder; log: {log}")
    times = [d for d in time_folders(case_dir) if d != "0"]
    for field in FLOW_STATE:
        src = os.path.join(last, field)
        if os.path.exists(src):
            text = open(src).read().replace(f'location    "{os.path.basename(last)}";', 'location    "0";')
            open(os.path.join(case_dir, "0", field), "w").write(text)
    for t in times:
        shutil.rmtree(os.path.join(case_dir, t))
    # the precursor's dp history stays, beside the case (the clean baseline of a report)
    dp = os.path.join(case_dir, "postProcessing", "pressureDrop.csv")
    if os.path.exists(dp):
        shutil.copy(dp, os.path.join(case_dir, "precursor_pressureDrop.csv"))
    shutil.rmtree(os.path.join(case_dir, "postProcessing"), ignore_errors=True)


def _clean_case(case_dir, geo, rho, mu, dt, steps, values):
    """A conduit case of geometry geo's particle-free flow from its initial velocity, `steps` steps
    of dt (values: further case_values entries; u_solver defaults to the geometry's)."""
    values.setdefault("u_solver", getattr(geo, "u_solver", "smooth"))
    prepare_case("conduit", case_dir, geo, case_values(
        rho=rho, mu=mu, fluid_dt=dt, end_time=steps * dt, write_interval=steps,
        initial_U=geo.initial_velocity(geo.cell_centres()), inlet_U=lambda m: m.inlet_velocity(), **values))


def _dp_series(path):
    """The dp column [Pa] of a pressureDrop.csv."""
    with open(path) as fh:
        return np.array([float(line.split(",")[1]) for line in fh.read().splitlines()[1:] if line.strip()])


def clean_flow_with_settle(case_dir, geo, rho, mu, dt, steps, settle, **values):
    """clean_flow, then settle = (dt2, n) n steps of dt2 (develop_clean_flow, a study's precursor):
    dp [Pa] after each step of both."""
    _clean_case(case_dir, geo, rho, mu, dt, steps, values)
    develop_clean_flow(case_dir, settle=settle)
    return _dp_series(os.path.join(case_dir, "precursor_pressureDrop.csv"))


def clean_flow(case_dir, geo, rho, mu, dt, steps, timeout=3600, **values):
    """The particle-free flow of geometry geo from its initial velocity, our solver alone, `steps`
    steps of dt: the pressure drop [Pa] after each step (postProcessing/pressureDrop.csv). values:
    further case_values entries (u_solver defaults to the geometry's)."""
    _clean_case(case_dir, geo, rho, mu, dt, steps, values)
    log = os.path.join(case_dir, "log.scalePimpleFoam")
    with open(log, "w") as fh:
        rc = subprocess.call([standalone_solver(), "-case", case_dir], stdout=fh, stderr=subprocess.STDOUT, timeout=timeout)
    if rc != 0:
        raise RuntimeError(f"clean flow in {case_dir} failed (exit {rc}); log: {log}")
    return _dp_series(os.path.join(case_dir, "postProcessing", "pressureDrop.csv"))


def solver_path():
    path = os.environ.get("SCALEDEM_SOLVER", "")
    if not (path and os.access(path, os.X_OK)):
        raise RuntimeError(f"our OpenFOAM solver is not built ({path or 'SCALEDEM_SOLVER unset'}); run 'make setup' and start YADE with bin/yade")
    return path


def standalone_solver():
    """Our solver for a run without YADE: the build's (inside bin/yade), else bin/scalePimpleFoam,
    which sets up OpenFOAM's environment itself."""
    path = os.environ.get("SCALEDEM_SOLVER", "")
    return path if path and os.access(path, os.X_OK) else os.path.join(REPO, "bin", "scalePimpleFoam")


def drag_relaxation_of(case_dir):
    """Whether the case's couplingProperties select drag relaxation (dragRelaxation true)."""
    text = open(os.path.join(case_dir, "constant", "couplingProperties")).read()
    m = re.search(r"^dragRelaxation\s+(\w+)\s*;", text, flags=re.M)
    return bool(m) and m.group(1) in ("true", "on", "yes", "1")


def start_fluid(case_dir, coupled_ids, n_procs=1):
    """Creates and starts the FoamCoupling engine for the bodies coupled_ids; returns it.
    Put the returned engine in O.engines after the time stepper and before NewtonIntegrator.
    The collider must carry Bo1_FluidDomainBbox_Aabb (see dem_engines in yade_scripts)."""
    import mpi4py
    # OpenMPI 4.1 can deadlock in MPI_Finalize of a singleton that spawned children (seen here,
    # intermittently, after a clean stop). The solver has finished by then, so skip it.
    mpi4py.rc.finalize = False
    from mpi4py import MPI  # initialises MPI (singleton) before the engine needs it
    from yade import FoamCoupling

    if not coupled_ids:
        raise ValueError("start_fluid: coupled_ids is empty")
    fc = FoamCoupling()
    fc.comm = MPI.COMM_WORLD
    fc.setIdList(list(coupled_ids))
    # the drag coupling of the case (YADE patch 0006): both sides must agree on the messages
    fc.relaxDrag = drag_relaxation_of(case_dir)
    fc.SetOpenFoamSolver(solver_path(), int(n_procs))
    for f in os.listdir(case_dir):
        if f.endswith(".pid"):
            os.remove(os.path.join(case_dir, f))
    with open(os.path.join(case_dir, ".yade.pid"), "w") as fh:
        fh.write(f"{os.getpid()}\n")  # the solver leaves when this process dies
    cwd = os.getcwd()
    os.chdir(case_dir)  # the spawned solver runs in our working directory
    try:
        fc.StartFoamSolver()
    finally:
        os.chdir(cwd)
    pids = []
    for r in range(n_procs):
        with open(os.path.join(case_dir, f".fluid.{r}.pid")) as fh:
            pids.append(int(fh.read()))
    _watch(pids, case_dir)
    return fc


_watched = {"pids": [], "armed": False}


def _watch(pids, case_dir):
    """YADE blocks in MPI receives if the solver dies: a thread exits YADE within a second
    instead of hanging (results already written stay on disk)."""
    import threading
    import time
    _watched.update(pids=pids, armed=True)

    def run():
        while _watched["armed"]:
            for pid in _watched["pids"]:
                try:
                    os.kill(pid, 0)
                    with open(f"/proc/{pid}/stat") as fh:
                        zombie = fh.read().split(")")[-1].split()[0] == "Z"
                except (ProcessLookupError, FileNotFoundError):
                    zombie = True
                if zombie and _watched["armed"]:
                    print(f"FATAL: the fluid solver (pid {pid}) died; see the log in {case_dir}", file=sys.stderr, flush=True)
                    os._exit(3)
            time.sleep(0.5)

    threading.Thread(target=run, daemon=True).start()


def fluid_pids():
    """The running fluid solver's process ids (one per rank), as start_fluid found them."""
    return list(_watched["pids"])


def stop_fluid(fc):
    """Clean stop: the solver writes its fields and exits (patched killMPI, toolchain/patches)."""
    _watched["armed"] = False
    fc.killMPI()


