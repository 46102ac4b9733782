"""Glue between a YADE scene and our OpenFOAM solver: fill a case template from foam_cases/,
write the mesh from the scene's geometry, decompose it, and start/stop the solver through
YADE's FoamCoupling engine (which spawns it with MPI_Comm_spawn).

Used inside YADE (bin/yade); the case functions also work from plain python3.
"""
import os
import re
import shutil
import subprocess
import sys

REPO = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
CASES = os.path.join(REPO, "foam_cases")


def _foam_value(v):
    """Python value -> OpenFOAM dictionary text."""
    if isinstance(v, dict):
        return "{ " + " ".join(f"{k} {_foam_value(x)};" for k, x in v.items()) + " }"
    if isinstance(v, (list, tuple)):
        return "(" + " ".join(_foam_value(x) for x in v) + ")"
    if isinstance(v, float):
        return repr(v)
    return str(v)


def vector_field(values):
    """An OpenFOAM nonuniform List<vector> from an (N,3) array."""
    rows = "\n".join("(%.12g %.12g %.12g)" % tuple(v) for v in values)
    return "nonuniform List<vector> %d\n(\n%s\n)" % (len(values), rows)


def force_models_block(models):
    """{'MorsiAlexanderDrag': {}, ...} -> the forceModels entries of couplingProperties."""
    return "\n".join(f"    {name} {_foam_value(coeffs or {})}" for name, coeffs in models.items())


# Template values a scene may leave out (written into the case, so a run shows what it used).
TEMPLATE_DEFAULTS = {
    "VOID_FRACTION": {"model": "diffusionKernel", "widthFactor": 1.0},
    "WALL_U": "noSlip",
    "DISPLACEMENT": "true",
    "K_IN": 1e-8, "EPSILON_IN": 1e-10,   # inlet turbulence; read only with simulationType RAS
}


def inlet_turbulence(U, intensity, length):
    """k and epsilon of an inlet with turbulence intensity I and mixing length l:
    k = 1.5 (I U)^2, epsilon = C_mu^0.75 k^1.5 / l (C_mu = 0.09)."""
    k = 1.5 * (intensity * U) ** 2
    return dict(K_IN=k, EPSILON_IN=0.09 ** 0.75 * k ** 1.5 / length)


def prepare_case(template, case_dir, mesh, values, n_procs=1):
    """Copies foam_cases/<template> to case_dir, substitutes every @NAME@ from values or
    TEMPLATE_DEFAULTS (a missing one is an error that names it), writes the mesh (any geometry
    with write_polymesh: geometry.tube.Tube, geometry.box.Box) and decomposes it."""
    src = os.path.join(CASES, template)
    if not os.path.isdir(src):
        raise FileNotFoundError(f"case template foam_cases/{template} does not exist")
    if n_procs < 1:
        raise ValueError(f"n_procs must be >= 1, got {n_procs}")
    values = dict(TEMPLATE_DEFAULTS, **values, N_PROCS=n_procs)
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
                return _foam_value(values[key])

            new = re.sub(r"@([A-Z0-9_]+)@", sub, text)
            if new != text:
                open(path, "w").write(new)
    if n_procs > 1:
        foam_run(["decomposePar", "-force"], case_dir)
    return case_dir


def set_control(case_dir, **entries):
    """Sets entries of system/controlDict (endTime, writeInterval, ...)."""
    path = os.path.join(case_dir, "system", "controlDict")
    text = open(path).read()
    for k, v in entries.items():
        text, n = re.subn(rf"^{k}\s+[^;]*;", f"{k} {_foam_value(v)};", text, flags=re.M)
        if n != 1:
            raise KeyError(f"controlDict of {case_dir} has no single entry {k}")
    open(path, "w").write(text)


def develop_clean_flow(case_dir):
    """Runs our solver alone (no particles) to the case's endTime and makes its last state the
    initial one (0/U, 0/p, 0/phi); its outputs are removed, so the study starts at t = 0."""
    exe = solver_path()
    log = os.path.join(case_dir, "log.precursor")
    with open(log, "w") as fh:
        rc = subprocess.call([exe, "-case", case_dir], stdout=fh, stderr=subprocess.STDOUT)
    if rc != 0:
        raise RuntimeError(f"precursor flow run failed (exit {rc}); log: {log}")
    from postproc.foam_fields import latest_time
    last = os.path.join(case_dir, latest_time(case_dir))
    if os.path.basename(last) == "0":
        raise RuntimeError(f"precursor flow run wrote no time folder; log: {log}")
    times = [d for d in os.listdir(case_dir) if re.fullmatch(r"[0-9.eE+-]+", d) and d != "0"]
    for field in ("U", "p", "phi"):
        src = os.path.join(last, field)
        if os.path.exists(src):
            text = open(src).read().replace(f'location    "{os.path.basename(last)}";', 'location    "0";')
            open(os.path.join(case_dir, "0", field), "w").write(text)
    for t in times:
        shutil.rmtree(os.path.join(case_dir, t))
    shutil.rmtree(os.path.join(case_dir, "postProcessing"), ignore_errors=True)


def foam_run(cmd, case_dir):
    """Runs a Debian OpenFOAM utility in case_dir; a failure raises with its log."""
    log = os.path.join(case_dir, "log." + cmd[0])
    env = dict(os.environ, WM_PROJECT_DIR="/usr/share/openfoam", WM_PROJECT_VERSION="v1912")
    with open(log, "w") as fh:
        rc = subprocess.call(cmd + ["-case", case_dir], stdout=fh, stderr=subprocess.STDOUT, env=env)
    if rc != 0:
        raise RuntimeError(f"{' '.join(cmd)} failed in {case_dir} (exit {rc}); log: {log}")


def solver_path():
    path = os.environ.get("SCALEDEM_SOLVER", "")
    if not (path and os.access(path, os.X_OK)):
        raise RuntimeError(f"our OpenFOAM solver is not built ({path or 'SCALEDEM_SOLVER unset'}); run 'make setup' and start YADE with bin/yade")
    return path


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


def stop_fluid(fc):
    """Clean stop: the solver writes its fields and exits (patched killMPI, toolchain/patches)."""
    _watched["armed"] = False
    fc.killMPI()
