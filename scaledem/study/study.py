"""The study machinery shared by every scene (DTB, pipe, valve): a scene runner configures a
Study with its scene file and geometry (scaledem/geometry/interface.py); the Study does the rest.

    study = Study("dtb")                     # command line: scene=, scale=, out=, resume=, ...
    geo = coil(...)                          # the scene's geometry, at study.scale["length"]
    study.run(geo, info={...})               # extra run.json entries of the scene

What it does: materials and the DEM step (softening, critical step of crystals and walls), the
fluid case (one builder, scaledem.coupling.yadefoam.case_values), the particle-free precursor, the fluid
on n_procs ranks, the parked body that keeps FoamCoupling's id list non-empty, injection,
removal, deposit regions, the run loop, time-series rows (series.csv, regions.csv), particle VTK,
checkpoints (crystals, frozen flags, contact state, ledger; the fluid's time folder with its
turbulence fields) and resume, run.json and the progress line.

Lower level: StudyOutputs (CSV rows that survive interruption, VTK, atomic checkpoints) and
Progress (bar, simulated time, wall time, ETA).
"""
import csv
import errno
import json
import math
import os
import shutil
import signal
import sys
import time
import uuid
import zipfile

import numpy as np

from scaledem.coupling import wall_shear, yadefoam
from scaledem.foamio import case as foam_case
from scaledem.geometry.triangles import triangle_areas
from scaledem.physics import relaxation_time
from scaledem.study import capture_roll, capture_validity, limits, scene_file
from scaledem.study.captured_deposit import CapturedDeposit
from scaledem.study.rested_deposit import RestedDeposit
from scaledem.study import scene_tools as st


class CheckpointError(ValueError):
    """A checkpoint that cannot be read back (missing, cut short, corrupted, or its two files of
    different writes)."""


class WriteFaults:
    """Test hooks for the fault tests (tests/test_faults.py), from $SCALEDEM_FAULTS, e.g.
    "enospc_after=20000" (every write of the outputs fails with ENOSPC once that many bytes have been
    written: a full disk), "checkpoint_kill=2:3" (SIGKILL of this process at the 2nd checkpoint,
    after step 3 of its 4: see StudyOutputs.save_checkpoint) or "fluid_kill=2:1" (SIGKILL of the fluid
    solver there). Unset: no fault."""

    def __init__(self, spec=None):
        spec = os.environ.get("SCALEDEM_FAULTS", "") if spec is None else spec
        f = dict(kv.split("=", 1) for kv in spec.split(",") if "=" in kv)
        self.budget = float(f["enospc_after"]) if "enospc_after" in f else math.inf
        self.kill, self.fluid_kill = (tuple(int(x) for x in f[k].split(":")) if k in f else None
                                      for k in ("checkpoint_kill", "fluid_kill"))
        self.written, self.checkpoints = 0, 0

    def wrote(self, n, path):
        """n more bytes written to path: past the budget, the disk is full."""
        self.written += n
        if self.written > self.budget:
            raise OSError(errno.ENOSPC, "No space left on device (SCALEDEM_FAULTS)", path)

    def step(self, k):
        """Step k of the current checkpoint write is done: the kill point, if it is this one."""
        if self.fluid_kill == (self.checkpoints, k):
            for pid in yadefoam.fluid_pids():
                os.kill(pid, signal.SIGKILL)
        if self.kill == (self.checkpoints, k):
            os.kill(os.getpid(), signal.SIGKILL)


class StudyOutputs:
    def __init__(self, folder, resume=False):
        self.folder = os.path.abspath(folder)
        self.ckpt = os.path.join(self.folder, "checkpoint")
        os.makedirs(os.path.join(self.folder, "vtk"), exist_ok=True)
        self.resume = bool(resume)
        self._fields = {}
        self.faults = WriteFaults()

    def _append(self, path, text, mode="a"):
        with open(path, mode) as fh:
            fh.write(text)
        self.faults.wrote(len(text), path)

    # --- time series --------------------------------------------------------------------------
    def csv_path(self, name):
        return os.path.join(self.folder, name + ".csv")

    def row(self, name, values):
        """Appends one row to <name>.csv and flushes it (an interrupted run keeps every row)."""
        path = self.csv_path(name)
        fields = self._fields.get(name)
        if fields is None:
            if os.path.exists(path) and os.path.getsize(path) > 0:
                with open(path) as fh:
                    fields = next(csv.reader(fh))
            else:
                fields = list(values)
                self._append(path, ",".join(fields) + "\n", "w")
            self._fields[name] = fields
        if set(values) != set(fields):
            raise ValueError(f"{name}.csv: columns {sorted(values)} differ from the file's {sorted(fields)}")
        self._append(path, ",".join(repr(float(values[k])) if not isinstance(values[k], str) else values[k]
                                    for k in fields) + "\n")

    def truncate_after(self, t, names, time_key="t"):
        """Drops rows later than t (written after the checkpoint a resumed run restarts from)."""
        for path in [self.csv_path(n) if not os.path.isabs(n) else n for n in names]:
            if not os.path.exists(path):
                continue
            with open(path) as fh:
                rows = list(csv.reader(fh))
            if not rows:
                continue
            k, n = rows[0].index(time_key), len(rows[0])
            # rows after t go; so does a row cut short by the interruption
            keep = [rows[0]] + [r for r in rows[1:] if len(r) == n and float(r[k]) <= t * (1 + 1e-12) + 1e-15]
            tmp = path + ".tmp"
            with open(tmp, "w") as fh:
                fh.writelines(",".join(r) + "\n" for r in keep)
            os.replace(tmp, path)

    # --- particles for ParaView ---------------------------------------------------------------
    def vtk(self, index, points, point_data):
        """vtk/particles_<index>.vtu: points with their data (radius, velocity, region...)."""
        import meshio
        pts = np.asarray(points, float).reshape(-1, 3)
        cells = [("vertex", np.arange(len(pts)).reshape(-1, 1))] if len(pts) else []
        path = os.path.join(self.folder, "vtk", f"particles_{index:06d}.vtu")
        meshio.write(path, meshio.Mesh(pts, cells, point_data={k: np.asarray(v, float) for k, v in point_data.items()}))
        self.faults.wrote(os.path.getsize(path), path)

    # --- checkpoints --------------------------------------------------------------------------
    def save_checkpoint(self, t, arrays, meta):
        """checkpoint.npz (arrays) + checkpoint.json (meta, with t), as one write: both carry the
        write's token, and checkpoint.json is replaced last, so a process killed anywhere leaves a
        pair that load_checkpoint reads back (the new one, or the previous one kept as
        checkpoint.prev.npz while the new arrays replace it). Steps: 1 both written to temporary
        files; 2 the arrays moved to .prev.npz; 3 the new arrays in place; 4 the json in place."""
        self.faults.checkpoints += 1
        token = uuid.uuid4().hex
        npz, prev, js = self.ckpt + ".npz", self.ckpt + ".prev.npz", self.ckpt + ".json"
        with open(npz + ".tmp", "wb") as fh:
            np.savez(fh, token=np.array(token), **arrays)
        self.faults.wrote(os.path.getsize(npz + ".tmp"), npz)
        text = json.dumps(dict(meta, t=t, token=token), indent=1)
        self._append(js + ".tmp", text, "w")
        self.faults.step(1)
        if os.path.exists(npz):
            os.replace(npz, prev)
        self.faults.step(2)
        os.replace(npz + ".tmp", npz)
        self.faults.step(3)
        os.replace(js + ".tmp", js)
        self.faults.step(4)

    def load_checkpoint(self):
        """(meta, arrays) of the last complete checkpoint; CheckpointError if there is none to read."""
        js, npz, prev = self.ckpt + ".json", self.ckpt + ".npz", self.ckpt + ".prev.npz"
        if not os.path.exists(js):
            raise CheckpointError(f"RESUME: no checkpoint in {self.folder} (checkpoint.json); run without RESUME first")
        try:
            with open(js) as fh:
                meta = json.load(fh)
            if not isinstance(meta, dict) or "t" not in meta:
                raise ValueError("no checkpoint time t")
            for path in (npz, prev):
                if os.path.exists(path):
                    arr = dict(np.load(path))
                    if "token" not in meta or str(arr.pop("token", "")) == meta["token"]:
                        return meta, arr
            raise ValueError(f"no arrays of its write ({os.path.basename(npz)} and {os.path.basename(prev)} are of "
                             "other writes, or missing)")
        except (ValueError, KeyError, OSError, EOFError, zipfile.BadZipFile) as e:
            raise CheckpointError(f"RESUME: the checkpoint in {self.folder} cannot be read ({type(e).__name__}: {e}); "
                                  "restore it from a copy, or run again without RESUME") from None


class Progress:
    """One line on stderr: bar, simulated time, wall time, ETA (from the rate since start)."""

    def __init__(self, t0, t_end, width=30):
        self.t0, self.t_end, self.width, self.wall0 = t0, t_end, width, time.time()

    def show(self, t, extra=""):
        f = min(1.0, max(0.0, (t - self.t0) / max(self.t_end - self.t0, 1e-300)))
        wall = time.time() - self.wall0
        eta = wall * (1 - f) / f if f > 0 else float("nan")
        bar = "#" * int(f * self.width) + "." * (self.width - int(f * self.width))
        sys.stderr.write(f"\r[{bar}] t = {t:.5g}/{self.t_end:.5g} s  wall {_hms(wall)}  ETA {_hms(eta)}  {extra}   ")
        sys.stderr.flush()

    def done(self):
        sys.stderr.write("\n")


def _hms(s):
    if not np.isfinite(s):
        return "--:--"
    s = int(s)
    return f"{s // 3600}:{s // 60 % 60:02d}:{s % 60:02d}" if s >= 3600 else f"{s // 60:02d}:{s % 60:02d}"


# command-line keys of every study runner (0 for an override: keep the scale's value)
ARGS = dict(scene="", scale="default", out="", resume=False, t_end=0.0, soften=0.0, injection=0.0, morph=0.0, fluid_dt=0.0, n_procs=1,
            seed=1, safety=0.0, morph_spinup=-1.0, beyond_limits=False, timing=False, parcel_weight=0.0, dry_run=0)
# dry_run=N: the scene built (limits, materials, walls, DEM step, injection, removal, capture engine)
# and N DEM steps without the fluid, checked (finite states, the ledger closed); writes dry_run.json
OVERRIDES = ("t_end", "soften", "injection", "morph", "fluid_dt", "parcel_weight")   # of the run scale; t_end is flow time


class StudyError(SystemExit):
    pass


DRY_RUN_CRYSTALS = 20
# groupMasks: crystals in flight keep the injector's 1; walls (and the capture model's deposit
# crystals) get DEPOSIT_MASK, which shares a bit with the collider's avoidSelfInteractionMask, so the
# collider pairs crystals with walls and deposit but never wall with wall (the full law's 62k facets
# of the 0.26 m coil made 1.7e6 such pairs, 0.13 s per DEM step of the interaction loop) nor, in the
# capture model, deposit with deposit or wall (SPEC.md §4)
DEPOSIT_MASK, DEPOSIT_SELF_MASK = 3, 2


class Study:
    """One study run of scene kind `kind` (the scene file's `scene`); see the module doc."""

    def __init__(self, kind, default_scene, argv=None):
        self.kind = kind
        argv = sys.argv[1:] if argv is None else argv
        # section.key=value replaces a scene-file entry (validated like the file)
        dotted = {a.split("=", 1)[0]: a.split("=", 1)[1] for a in argv if "=" in a and "." in a.split("=", 1)[0]}
        P = st.parse_args(dict(ARGS, scene=default_scene), [a for a in argv if a.split("=", 1)[0] not in dotted])
        P["scene_overrides"] = dotted
        self.params = P
        try:
            self.scene = S = scene_file.load(P["scene"], dotted)
            R = dict(scene_file.scale(S, P["scale"]))
        except scene_file.SceneFileError as e:
            raise self._in_file(StudyError(f"{kind}: {e}")) from None
        if S["scene"] != kind:
            raise StudyError(f"{kind}: {P['scene']} is a '{S['scene']}' scene, not '{kind}'")
        for key in OVERRIDES:
            at_least_1 = key in ("soften", "morph", "parcel_weight")
            if P[key] < 0 or (at_least_1 and 0 < P[key] < 1):
                raise StudyError(f"{kind}: {key} = {P[key]} is invalid ({'>= 1' if at_least_1 else '> 0'}, "
                                 "or 0 for the scale's value)")
            if P[key] > 0:
                R[key] = P[key]
        if P["morph_spinup"] != ARGS["morph_spinup"]:   # -1: the scale's value
            if P["morph_spinup"] < 0:
                raise StudyError(f"{kind}: morph_spinup = {P['morph_spinup']} is invalid (>= 0 s of flow time)")
            R["morph_spinup"] = P["morph_spinup"]
        self.scale = R
        self.numerics = N = dict(S["numerics"])
        if P["safety"] != 0:
            if not 0 < P["safety"] <= 1:
                raise StudyError(f"{kind}: safety = {P['safety']} must be in (0, 1] (fraction of the critical DEM step)")
            N["safety"] = P["safety"]
        if P["n_procs"] < 1:
            raise StudyError(f"{kind}: n_procs = {P['n_procs']} must be >= 1 (fluid ranks)")
        self.name = os.path.splitext(os.path.basename(P["scene"]))[0]
        self.out_dir = os.path.abspath(P["out"] or os.path.join("runs", f"{self.name}_{P['scale']}"))
        self.case = os.path.join(self.out_dir, "case")
        self.flow_rate = scene_file.flow_rate(S)
        self.gravity = scene_file.gravity(S)
        self.fluid_dt = R["fluid_dt"]
        self.fluid_state = yadefoam.flow_state(S["flow"]["model"]) + ("alphaf",)   # what a restart needs
        self.contact_model = scene_file.contact_model(S)
        self.layer = S["deposit"]["model"] == "wallLayer"
        if R["morph"] > 1 and self.contact_model != "capture" and not self.layer:
            raise StudyError(f"{kind}: morph = {R['morph']:g} needs [contact] model = \"capture\" or [deposit] model = "
                             "\"wallLayer\" (the factor's copies land where a capture puts a crystal, or join the wall "
                             "layer where a full-law crystal comes to rest; as particles the full law has neither)")
        if self.contact_model == "full" and self.layer and not R["freeze"]:
            raise StudyError(f"{kind}: [deposit] model = \"wallLayer\" with the full law needs [scales.{P['scale']}] "
                             "freeze = 1 (a crystal joins the layer when the tracker freezes it at rest)")

    # --- set-up ---------------------------------------------------------------------------------
    def _materials(self):
        """Crystal and wall materials (contacts softened by the scale's factor); a softening at
        which a crystal pulled over the wall range would overlap the wall by more than
        overlap_limit d is refused (beyond about half a radius crystals tunnel through)."""
        from yade import O
        S, R, N = self.scene, self.scale, self.numerics
        c, k = S["crystals"], S["contact"]
        overlap, soften_max = limits.soften_limit(S, R, N["overlap_limit"])
        if self.contact_model == "full" and overlap > N["overlap_limit"]:
            raise StudyError(f"{self.kind}: [scales.{self.params['scale']}] soften = {R['soften']:g} is too soft: a crystal "
                             f"pulled over the wall range hits the wall with an overlap of {overlap:.2f} d (limit "
                             f"[numerics] overlap_limit = {N['overlap_limit']:g} d); use soften <= {soften_max:.3g}")

        def material(e):
            return st.adhesive_material(k["E"] / R["soften"], e, k["mu_s"], k["mu_d"], c["f_adh"], k["range_pp"],
                                        k["range_pw"], c["rho"], mu_r=k["mu_r"])
        self.mat, self.wall_mat = material(k["e_pp"]), material(k["e_pw"])
        # the entrance's wall: the same contact, no adhesion ([numerics] entrance_length)
        self.entrance_mat = st.adhesive_material(k["E"] / R["soften"], k["e_pw"], k["mu_s"], k["mu_d"], 0.0, 0.0, 0.0,
                                                 c["rho"], mu_r=k["mu_r"])
        for m in (self.mat, self.wall_mat, self.entrance_mat):
            O.materials.append(m)

    def _walls_and_step(self, geo):
        """Wall facets with their regions, then the DEM step: the critical step of a crystal
        against crystals and walls, the fluid step an exact multiple of it."""
        from yade import O, AdhesiveTimeStep, DepositTracker
        d = self.scene["crystals"]["d"]
        probe = st.add_spheres([(0, 0, 10.0)], d / 2, self.mat)
        tris, region_of, self.regions = geo.wall_regions()
        self.wall_ids = st.add_walls(tris, self.wall_mat)
        # the wall within the entrance and the wall range beyond it is not adhesive: a crystal in the
        # entrance (not captured) must not be pulled by a wall it may not stick to (the whole mesh layers
        # that begin within it)
        entrance, self.entrance_m = geo.entrance_walls(scene_file.entrance_wall_length(self.scene))
        for i in np.asarray(self.wall_ids)[entrance]:
            O.bodies[int(i)].mat = self.entrance_mat
        self.wall_tris = t = np.asarray(tris, float)
        area = triangle_areas(t)
        self.region_area = {r: float(area[[rn == r for rn in region_of]].sum()) for r in self.regions}   # m2
        # the wall facets with their regions, for a report's picture of where deposits sit
        np.savez_compressed(os.path.join(self.out_dir, "walls.npz"), triangles=t, regions=np.array(self.regions),
                            region=np.array([self.regions.index(rn) for rn in region_of], int))
        self.dt_crit = AdhesiveTimeStep(automatic=False).critical()
        for i in probe:
            O.bodies.erase(i)
        self.sub = max(1, math.ceil(self.fluid_dt / (self.numerics["safety"] * self.dt_crit)))
        if self.contact_model == "capture":
            # no springs: the step only has to resolve the flight (safety x the relaxation time;
            # with the relaxed drag, implicit, flight_safety x it: a crystal far lighter than its
            # drag moves at its terminal velocity) and keep every crystal from crossing a capture
            # surface within one step, at twice the peak Poiseuille velocity (CaptureEngine checks
            # the real speeds each step)
            S, k, N = self.scene, self.scene["contact"], self.numerics
            ranges = [x for x in (k["range_pp"], k["range_pw"]) if x > 0]
            if not ranges:
                raise StudyError(f"{self.kind}: [contact] model = \"capture\" needs range_pp or range_pw > 0")
            flight = N.get("flight_safety", N["safety"])
            if flight != N["safety"] and S["forces"]["drag_coupling"] != "relaxed":
                raise StudyError(f"{self.kind}: [numerics] flight_safety = {flight:g} needs [forces] drag_coupling = "
                                 "\"relaxed\" (the held drag is explicit: its step must resolve the relaxation time)")
            tau = relaxation_time(S["crystals"]["rho"], d, S["fluid"]["mu"])
            self.flight_speed = 4 * geo.mean_velocity
            from yade import CaptureEngine
            swept = CaptureEngine().sweptFraction   # the engine's own default: no copy of it here
            self._dt_flight = (flight * tau, swept * min(ranges) / 2)   # (relaxation, swept length)
            self.dt_capture = min(self._dt_flight[0], self._dt_flight[1] / self.flight_speed)
            self.sub = max(1, math.ceil(self.fluid_dt / self.dt_capture))
        O.dt = self.fluid_dt / self.sub
        for i in self.wall_ids:
            O.bodies[i].groupMask = DEPOSIT_MASK
        if self.contact_model == "capture":
            # captured crystals are deposit for good: counted from the captures; the walls share
            # the deposit's groupMask, so the collider makes no deposit-deposit or deposit-wall pair
            self.tracker = CapturedDeposit(tris, self.scene["contact"]["range_pp"],
                                           layer=self.scene["deposit"]["model"] == "wallLayer",
                                           held=self.scene["deposit"]["surface"] == "held")
        else:
            self.tracker = DepositTracker(freeze=bool(self.scale["freeze"]), iterPeriod=int(self.numerics["freeze_check"]) * self.sub,
                                          restDuration=self.numerics["rest_window"] * self.fluid_dt, label="deposits")
            if self.layer:   # at rest is deposit for good, in the fluid's wall layer (scaledem/study/rested_deposit.py)
                self.tracker = RestedDeposit(self.tracker, tris, region_of, self.params["seed"])
        for r in self.regions:
            ids = [wid for wid, rn in zip(self.wall_ids, region_of) if rn == r]
            if ids:
                self.tracker.setRegion(r, ids)

    def _case_values(self, geo, end_time, write_interval, dt):
        S, N, fl = self.scene, self.numerics, self.scene["flow"]
        disp = scene_file.dispersion(S)
        if disp["model"] != "none":
            disp["seed"] = int(self.params["seed"])   # the run's seed: repetitions differ in their walks too
        return yadefoam.case_values(
            rho=S["fluid"]["rho"], mu=S["fluid"]["mu"], fluid_dt=dt, end_time=end_time,
            write_interval=write_interval, initial_U=geo.initial_velocity(geo.cell_centres()),
            inlet_U=lambda m: m.inlet_velocity(), gravity=self.gravity, flow=fl["model"], U_ref=geo.mean_velocity,
            turbulence_intensity=fl.get("turbulence_intensity"), turbulence_length=fl.get("turbulence_length"),
            force_models=scene_file.force_models(S), alpha_min=N["alpha_min"], tol=N["solver_tol"],
            displacement=N["displacement_continuity"], velocity_interpolation=S["forces"]["fluid_velocity"],
            deposit={"model": "particles"} if S["deposit"]["model"] == "particles" else dict(
                model="wallLayer", porosity=S["deposit"]["porosity"]),
            flow_hold=N["flow_hold"], flow_hold_settle=N["flow_hold_settle"],
            drag_relaxation=S["forces"]["drag_coupling"] == "relaxed", u_solver=getattr(geo, "u_solver", "smooth"),
            dispersion=disp, sector_images=getattr(geo, "seams", None),
            ddt_corr=scene_file.DDT_CORRECTIONS[N.get("ddt_correction", "openfoam")])

    def _new_case(self, geo):
        """The fluid case: the precursor (particle-free flow from the initial velocity, so the
        pressure rise of the study is fouling, not flow development), then the decomposition."""
        NP, pre = self.params["n_procs"], self.numerics["precursor"]
        pre_dt = self.numerics.get("precursor_dt", self.fluid_dt)   # a flow that develops over many fluid steps
        n_pre = int(round(pre / pre_dt))
        values = dict(self._case_values(geo, n_pre * pre_dt, max(1, n_pre), pre_dt), N_PROCS=NP)
        yadefoam.prepare_case("conduit", self.case, geo, values)
        if n_pre > 0:
            # the precursor develops the flow: solved at every step (a held flow would stop it
            # developing as soon as dp changes little in one step)
            yadefoam.set_flow_hold(self.case, 0.0, self.numerics["flow_hold_settle"])
            n_settle = int(round(self.numerics.get("precursor_settle", 0.0) / self.fluid_dt))
            yadefoam.develop_clean_flow(self.case, settle=(self.fluid_dt, n_settle))
            yadefoam.set_flow_hold(self.case, self.numerics["flow_hold"], self.numerics["flow_hold_settle"])
        yadefoam.set_control(self.case, endTime=1e9, writeInterval=self.n_of["checkpoint"], deltaT=self.fluid_dt)
        if NP > 1:
            yadefoam.decompose(self.case)

    def _walk_flight_step(self):
        """With a turbulent walk crystals move at the flow's speed plus its fluctuation, which the
        solver clips at WALK_SIGMAS sigma: the flight step's speed bound becomes 1.1 (max |U| +
        WALK_SIGMAS sigma_max) (sigma^2 = 2k/3) of the flow the run starts from (10% for the flow's
        own changes), if that exceeds 4 U_mean."""
        from yade import O
        from scaledem.foamio.foam_fields import read_internal_field
        if self.contact_model != "capture" or scene_file.dispersion(self.scene)["model"] == "none":
            return
        folder = os.path.join(self.case, foam_case.latest_time(self.case))
        U, k = (read_internal_field(os.path.join(folder, f)) for f in ("U", "k"))
        u_max = float(np.max(np.linalg.norm(np.atleast_2d(U), axis=1)))
        v = 1.1 * (u_max + scene_file.WALK_SIGMAS * math.sqrt(2 * float(np.max(k)) / 3))
        if v > self.flight_speed:
            self.flight_speed = v
            self.dt_capture = min(self._dt_flight[0], self._dt_flight[1] / v)
            self.sub = max(1, math.ceil(self.fluid_dt / self.dt_capture))
            O.dt = self.fluid_dt / self.sub
            print(f"{self.kind}: turbulent walk: flight speed bound {v:.3g} m/s (1.1 (max |U| {u_max:.3g} m/s + "
                  f"{scene_file.WALK_SIGMAS:g} sigma)): "
                  f"{self.sub} DEM steps per fluid step")

    def _beyond_limit(self, e):
        """A setting beyond a measured limit: refused, or run with a warning (beyond_limits=1, run.json)."""
        if not self.allow_beyond:
            raise StudyError(f"{self.kind}: {e} (beyond_limits=1 runs it anyway, for a bench that measures the limit)")
        print(f"{self.kind}: WARNING: beyond a measured limit: {e}", file=sys.stderr)
        self.beyond_limits = str(e)

    def _check_walk_step(self):
        """The well-mixed drift's limit (limits.WALK_STEP_OVER_CELL_MAX), from the flow the run starts
        from: the walk's rms step per fluid step over the cell size, cell by cell."""
        from scaledem.foamio.foam_fields import read_internal_field
        from scaledem.foamio.polymesh import cell_centres_and_volumes, read_polymesh
        disp = scene_file.dispersion(self.scene)
        if disp["model"] == "none" or disp.get("drift") != "wellMixed":
            return
        folder = os.path.join(self.case, foam_case.latest_time(self.case))
        k, nut = (np.asarray(read_internal_field(os.path.join(folder, f)), float) for f in ("k", "nut"))
        vol = cell_centres_and_volumes(*read_polymesh(os.path.join(self.case, "constant", "polyMesh"))[:4])[1]
        sig2 = 2 * np.maximum(k, 0) / 3
        a = self.fluid_dt * sig2 / np.maximum(nut / disp["Sct"], 1e-300)
        V = np.where(a > 1e-6, 2 * (a - 1 + np.exp(-a)) / np.maximum(a, 1e-6) ** 2, 1.0)   # OU interval mean's variance
        ratio = float(np.max(np.sqrt(sig2 * V) * self.fluid_dt / np.cbrt(vol)))
        if ratio > limits.WALK_STEP_OVER_CELL_MAX:
            self._beyond_limit(f"fluid_dt = {self.fluid_dt:g} s: the turbulent walk's rms step is {ratio:.3g} of a cell "
                               f"(limit {limits.WALK_STEP_OVER_CELL_MAX:g}: beyond it the well-mixed drift is not "
                               f"validated; scaledem/study/limits.py)")

    def _set_wall_shear(self, cap, resume, flow=True):
        """[contact] sticking = "edges": the walls' shear rates (scaledem/coupling/wall_shear.py) from the flow
        the run starts from, written to wall_shear.npz (a resumed run reads them back: its case's
        latest fields are no longer that flow), go to the capture model's rolling state. flow False
        (a dry run): no flow, no shear."""
        from yade import O, Vector3
        f = self.scene["fluid"]
        path = os.path.join(self.out_dir, "wall_shear.npz")
        if not flow:
            G = np.zeros((len(self.wall_ids), 3))
        elif resume and os.path.exists(path):
            G = np.load(path)["shear"]
        else:
            G = wall_shear.element_shear(self.case, foam_case.latest_time(self.case), f["mu"] / f["rho"], self.wall_tris)
            np.savez_compressed(path, shear=G)
        if len(G) != len(self.wall_ids):
            raise StudyError(f"{self.kind}: {path} holds {len(G)} wall shear rates for {len(self.wall_ids)} wall elements")
        cap.fluidViscosity = f["mu"]
        cap.setWallShear(list(self.wall_ids), [Vector3(*g) for g in G])
        adhesive = [k for k, i in enumerate(self.wall_ids) if O.bodies[i].material.id == self.wall_mat.id]
        Gc = cap.criticalShear(self.park, self.wall_ids[adhesive[0]]) if adhesive else float("inf")
        t = self.wall_tris[adhesive]
        area = triangle_areas(t)
        g = np.linalg.norm(G[adhesive], axis=1)
        self.sticking = dict(model="edges", critical_shear_1_s=Gc, moment_factor=cap.momentFactor,
                             wall_shear_1_s={"min": float(g.min()), "median": float(np.median(g)), "max": float(g.max())},
                             rolling_wall_area_fraction=float(area[g > Gc].sum() / area.sum()))
        print(f"{self.kind}: sticking = edges: critical shear {Gc:.4g} 1/s, wall shear {np.median(g):.4g} 1/s (median), "
              f"{g.max():.4g} 1/s (largest), {100 * self.sticking['rolling_wall_area_fraction']:.1f}% of the adhesive wall "
              "rolls crystals on")

    def _resume_case(self, meta):
        """Back to the checkpoint's fluid state: later time folders go, the one at t must be whole."""
        t0 = meta["t"]
        if meta.get("n_procs", 1) != self.params["n_procs"]:
            raise StudyError(f"{self.kind}: RESUME with n_procs = {self.params['n_procs']}, but the run in {self.out_dir} "
                             f"was started with n_procs = {meta.get('n_procs', 1)}: resume with that value")
        for folder in foam_case.rank_folders(self.case):
            whole = False
            for name, tv in foam_case.time_folders(folder).items():
                if tv > t0 * (1 + 1e-9):
                    shutil.rmtree(os.path.join(folder, name))   # fluid states later than the checkpoint
                elif abs(tv - t0) <= 1e-9 * max(t0, 1e-30):
                    whole = all(foam_case.field_complete(os.path.join(folder, name, f)) for f in self.fluid_state)
            if not whole:
                raise StudyError(f"{self.kind}: RESUME: {folder} has no complete time folder at the checkpoint "
                                 f"t = {t0} (needs {', '.join(self.fluid_state)})")
        self.out.truncate_after(t0, ["series", "regions", "engines"])
        self.out.truncate_after(t0, [os.path.join(self.case, "postProcessing", n)
                                     for n in ("pressureDrop.csv", "coupling.csv")], "time")

    def _fluid_written(self, t, timeout=60.0):
        """Waits for the fluid's state at t on every rank (the solver writes it while YADE goes on)."""
        t1 = time.time() + timeout
        folders = foam_case.rank_folders(self.case)
        while time.time() < t1:
            ready = 0
            for folder in folders:
                for name, tv in foam_case.time_folders(folder).items():
                    if abs(tv - t) <= 1e-9 * t and all(foam_case.field_complete(os.path.join(folder, name, x))
                                                       for x in self.fluid_state):
                        ready += 1
                        break
            if ready == len(folders):
                return
            time.sleep(0.02)
        raise StudyError(f"{self.kind}: the fluid did not write its state at t = {t} within {timeout} s "
                         f"(see {self.case}/log.scalePimpleFoam)")

    # --- crystals and their state ----------------------------------------------------------------
    def crystals(self):
        """The crystals' ids, positions, velocities, spins, radii and dynamic flags, in one pass over
        the bodies (a pass per quantity made checkpoints and VTK files the largest per-output cost
        after the deposit's: bench/deposit_cost.py). Vectors are read by component (numpy reads a
        Vector3 ten times slower), and a capture deposit's rows once (it never moves)."""
        from yade import O, Sphere
        keep = self._static_rows if self.contact_model == "capture" else None
        rows = []
        for b in O.bodies:
            if not b or b.id == self.park or not isinstance(b.shape, Sphere):
                continue
            row = keep.get(b.id) if keep is not None else None
            if row is None:
                x, v, w = b.state.pos, b.state.vel, b.state.angVel
                row = (b.id, x[0], x[1], x[2], v[0], v[1], v[2], w[0], w[1], w[2], b.shape.radius, b.dynamic)
                if keep is not None and not b.dynamic:
                    keep[b.id] = row
            rows.append(row)
        a = np.array(rows, float).reshape(-1, 12)
        return dict(ids=a[:, 0].astype(int), pos=a[:, 1:4], vel=a[:, 4:7], angVel=a[:, 7:10], radius=a[:, 10],
                    dynamic=a[:, 11].astype(bool))

    def _state(self):
        """Checkpoint arrays: crystals (position, velocity, spin, radius, frozen flag, rest window),
        the contacts among them and with walls (pair, shear force, largest overlap, sliding) and
        the injector's random state and mass due, so that a resumed run continues the same run."""
        from yade import O
        bs = self.crystals()
        index = {int(i): k for k, i in enumerate(bs["ids"])}
        walls = set(self.wall_ids)
        pairs, shear, extra, roll = [], [], [], []
        for I in O.interactions:
            if not I.isReal:
                continue
            a = [index.get(j, -1 - j if j in walls else None) for j in (I.id1, I.id2)]
            if None in a:
                continue
            pairs.append(a)
            shear.append(tuple(I.phys.shearForce))
            extra.append((I.phys.maxOverlap, float(I.phys.sliding)))
            roll.append(tuple(I.phys.rollMoment))
        frozen_ids, frozen_force = self.tracker.frozenState()
        cap = self._capture_engine()
        groups = [(index[i], g) for g, members in enumerate(cap.groups() if cap else []) for i in members if i in index]
        rest_ids, rest_t, rest_x, since_check = self.tracker.restState()
        rest = [(index[i], t, x) for i, t, x in zip(rest_ids, rest_t, rest_x) if i in index]
        anchors = cap.anchors() if cap else {}
        deposit = self.tracker.state() if isinstance(self.tracker, (CapturedDeposit, RestedDeposit)) else {}
        return dict(
            anchor_index=np.array([index[i] for i in anchors if i in index], int),
            anchor_wall=np.array([w for i, w in anchors.items() if i in index], int), **deposit,
            capture_index=np.array([index[i] for i in self.capture if i in index], int),
            capture_pos=np.array([self.capture[i] for i in self.capture if i in index]).reshape(-1, 3),
            rest_index=np.array([k for k, _, _ in rest], int), rest_time=np.array([t for _, t, _ in rest], float),
            rest_pos=np.array([x for _, _, x in rest]).reshape(-1, 3), since_check=np.array(since_check),
            injector_rng=np.array(self.injector.rngState()), injector_debt=np.array(self.injector.massDebt),
            ids=bs["ids"], pos=bs["pos"], vel=bs["vel"], angVel=bs["angVel"], radius=bs["radius"],
            frozen=np.array([index[i] for i in frozen_ids if i in index], int),
            frozen_force=np.array([f for i, f in zip(frozen_ids, frozen_force) if i in index]).reshape(-1, 3),
            static=np.flatnonzero(~bs["dynamic"]).astype(int),
            group_index=np.array([k for k, _ in groups], int), group_number=np.array([g for _, g in groups], int),
            contact_pairs=np.array(pairs, int).reshape(-1, 2), contact_shear=np.array(shear).reshape(-1, 3),
            contact_state=np.array(extra).reshape(-1, 2), contact_roll=np.array(roll).reshape(-1, 3))

    def _restore_contacts(self, arr, ids):
        """Contacts of a checkpoint back, with their shear force, rolling moment and loading history."""
        from yade import utils
        for (a, b), fs, (u_max, sliding), mr in zip(arr["contact_pairs"], arr["contact_shear"], arr["contact_state"],
                                                   arr["contact_roll"]):
            i1, i2 = [int(ids[k]) if k >= 0 else int(-1 - k) for k in (a, b)]
            I = utils.createInteraction(i1, i2)
            I.phys.shearForce = tuple(fs)
            I.phys.maxOverlap = float(u_max)
            I.phys.sliding = bool(sliding)
            I.phys.rollMoment = tuple(mr)

    def ledger_state(self):
        L = self.ledger
        return dict(injectedCount=L.injectedCount, injectedMass=L.injectedMass, addedCount=L.addedCount,
                    addedMass=L.addedMass, removedCount=L.removedCount,
                    removedMass=L.removedMass, lostReasons=list(L.lostReasons), lostCounts=list(L.lostCounts),
                    lostMasses=list(L.lostMasses))

    def last_dp(self):
        path = os.path.join(self.case, "postProcessing", "pressureDrop.csv")
        with open(path, "rb") as fh:
            fh.seek(0, 2)
            fh.seek(max(0, fh.tell() - 400))
            line = fh.read().decode().strip().splitlines()[-1]
        try:
            return float(line.split(",")[1])
        except (IndexError, ValueError):
            return float("nan")

    # --- the run --------------------------------------------------------------------------------
    def build(self, geometry):
        """geometry(study) -> (geo, info): the scene runner's geometry; one its generator refuses (a
        mesh beyond geometry.interface.MAX_CELLS, a dimension out of range) is a StudyError naming
        the scene file and the sections its values come from."""
        try:
            return geometry(self)
        except StudyError as e:   # the runner's own refusal (a laminar valve above transition)
            raise self._in_file(e) from None
        except ValueError as e:
            raise StudyError(f"{self.kind}: {self.params['scene']}: [geometry.{scene_file.geometry_kind(self.scene)}] "
                             f"at [scales.{self.params['scale']}]: {e}") from None

    def _in_file(self, e):
        """StudyError e naming the scene file (its message names the section and key)."""
        return e if self.params["scene"] in str(e.code) else StudyError(f"{e.code} (scene file {self.params['scene']})")

    def run(self, geo, info=None):
        """Sets up and runs the study on geometry geo; writes run.json with info added. A refusal
        names the scene file (its messages name the section and key)."""
        try:
            self._run(geo, info)
        except StudyError as e:
            raise self._in_file(e) from None

    def _run(self, geo, info):
        from yade import O, MassLedger, utils
        S, R, N, P = self.scene, self.scale, self.numerics, self.params
        k = S["contact"]
        dt = self.fluid_dt
        self.out = out = StudyOutputs(self.out_dir, P["resume"])
        self.n_of = {key: max(1, int(round(R[key + "_dt"] / dt))) for key in ("output", "vtk", "checkpoint")}
        self.beyond_limits = None
        self.allow_beyond = bool(P["beyond_limits"])
        try:   # every measured limit (scaledem/study/limits.py), before anything is built
            limits.check(self.kind, S, R, N, geo.mean_velocity, (geo.volume / geo.n_cells) ** (1.0 / 3.0), P["scale"])
        except limits.LimitError as e:
            self._beyond_limit(e)
        self._materials()
        self._walls_and_step(geo)
        self.validity = {}
        if self.contact_model == "capture":
            m = capture_validity.a_priori(S, geo.mean_velocity, geo.hydraulic_diameter)
            self.validity = {"a_priori": m}
            try:
                capture_validity.check(S, m, "for this scene (a priori)")
                # before MPI starts: the roll after landing, measured with the full law (cached; a dry
                # run checks the set-up, not the roll, and takes none)
                self.roll_time, self.roll_measurement = (0.0, {"linearity": None}) if P["dry_run"] else \
                    capture_roll.roll_time(S)
            except (ValueError, RuntimeError) as e:
                raise StudyError(f"{self.kind}: {e}")
        self.ledger = MassLedger()
        t0, arr = 0.0, None
        self.capture = {}   # body id -> position where it was first seen adhered
        self._static_rows = {}   # body id -> crystals() row of a capture deposit's body (it never moves)
        self.resumed_groups = []
        if P["dry_run"]:
            return self._dry_run(geo, int(P["dry_run"]))
        if P["resume"]:
            try:
                meta, arr = out.load_checkpoint()
            except CheckpointError as e:
                raise StudyError(f"{self.kind}: {e}")
            if meta["scene_data"] != S or meta["scale"] != P["scale"]:
                raise StudyError(f"{self.kind}: RESUME with scene {P['scene']} / scale {P['scale']}, but the checkpoint "
                                 f"in {self.out_dir} was written for {meta['scene']} / {meta['scale']} with other values")
            missing = [k for k in ("ids", "rest_index", "injector_rng", "injector_debt", "contact_roll", "capture_index",
                                   "static", "group_index", "anchor_index") if k not in arr]
            if missing:
                raise StudyError(f"{self.kind}: RESUME: the checkpoint in {self.out_dir} was written by an older version "
                                 f"(no {', '.join(missing)}); start the run again without resume")
            t0 = meta["t"]
            self._resume_case(meta)
            self._check_walk_step()
            self._walk_flight_step()
        else:
            for f in [out.ckpt + ".json"] + [out.csv_path(n) for n in ("series", "regions", "engines")]:
                if os.path.exists(f):
                    os.remove(f)
            self._new_case(geo)
            self._check_walk_step()
            self._walk_flight_step()
        self._park(geo)
        # crystals come back with their ids: the fluid's per-id history (virtual mass), the
        # contact order and the deposit ledger then continue as in an uninterrupted run
        restored = [] if arr is None else [
            O.bodies.insertAtId(utils.sphere(tuple(x), float(r), material=self.mat), int(i))
            for x, r, i in zip(arr["pos"], arr["radius"], arr["ids"])]
        for i, b in enumerate(restored):
            O.bodies[b].state.vel = tuple(arr["vel"][i])
            O.bodies[b].state.angVel = tuple(arr["angVel"][i])
        if arr is not None:
            self.ledger.restore(meta["ledger"], restored)
        # YADE time restarts at 0 on resume (O.time is read-only); the outputs count fluid steps
        fc = yadefoam.start_fluid(self.case, [self.park] + restored, P["n_procs"])
        rate = self._engines(geo, fc)
        if self._seams() and arr is not None:
            self._seams().nCrossed, self._seams().massCrossed = meta["seams"]["nCrossed"], meta["seams"]["massCrossed"]
        if arr is not None:
            self._restore_contacts(arr, restored)
            self.tracker.restoreFrozen([restored[i] for i in arr["frozen"]], [tuple(f) for f in arr["frozen_force"]])
            self.tracker.restoreRest([restored[i] for i in arr["rest_index"]], [float(t) for t in arr["rest_time"]],
                                     [tuple(x) for x in arr["rest_pos"]], int(arr["since_check"]))
            if isinstance(self.tracker, RestedDeposit):
                self.tracker.restore(arr)   # out of the coupling again, and the layer's file
            # the injector keeps, by its own rule, those still in its slab as recent insertions
            self.injector.restoreState(str(arr["injector_rng"]), restored)
            self.injector.massDebt = float(arr["injector_debt"])
            self.capture = {restored[k]: np.array(x) for k, x in zip(arr["capture_index"], arr["capture_pos"])}
            if self.contact_model == "capture":
                for k in arr["static"]:
                    O.bodies[restored[k]].dynamic = False
                    O.bodies[restored[k]].groupMask = DEPOSIT_MASK
                self._capture_engine().setAnchors({restored[k]: int(w) for k, w in zip(arr["anchor_index"], arr["anchor_wall"])})
                self.tracker.restore(arr, material=self.mat)
                members = {}
                for k, g in zip(arr["group_index"], arr["group_number"]):
                    members.setdefault(int(g), []).append(restored[k])
                self.resumed_groups = list(members.values())
                cap = self._capture_engine()
                cap.setGroups(self.resumed_groups)
                for key, v in meta.get("capture", {}).items():
                    if key == "sizes":
                        cap.setCapturedSizes({int(n): int(c) for n, c in v.items()})
                    elif key == "rng":
                        cap.restoreRng(v)
                    else:
                        setattr(cap, key, v)
            back = set(restored)
            n_contacts = sum(1 for I in O.interactions if I.isReal and (I.id1 in back or I.id2 in back))
            print(f"{self.kind}: resumed at t = {t0:.6g} s: restored {len(restored)} crystals, {self.tracker.nFrozen} frozen, "
                  f"{n_contacts} contacts")
        if self.contact_model == "capture":
            self.tracker.update()   # a resumed deposit goes back to the fluid's layer before the first exchange
            if self.tracker.layer:
                self.tracker.write_layer()
        self.last_checkpoint = t0 if P["resume"] else None
        try:
            self._loop(t0, fc)
            self._finish(geo, fc, t0, rate, info or {})
        except OSError as e:   # a full disk, a folder gone: stop, with what was written kept
            kept = ("no checkpoint yet" if self.last_checkpoint is None else
                    f"the last complete checkpoint is at t = {self.last_checkpoint:.6g} s: resume=1 continues from it")
            raise StudyError(f"{self.kind}: writing the outputs in {self.out_dir} failed ({e}); the rows written so far "
                             f"stay, and {kept}") from None

    def _park(self, geo):
        """One parked sphere far away: it keeps FoamCoupling's id list non-empty before the first
        injection (it overlaps no fluid box, so it is never sent), and is the capture model's probe."""
        from yade import O
        self.park = st.add_spheres([geo.bounds()[1] + 1.0], self.scene["crystals"]["d"] / 2, self.mat)[0]
        O.bodies[self.park].dynamic = False

    def _dry_run(self, geo, n):
        """dry_run=n: n DEM steps of the scene as built, without the fluid (no case, no MPI),
        DRY_RUN_CRYSTALS crystals injected in the first step, checked: every crystal's state finite, the ledger closed (present + removed + lost +
        archived = injected + added). Writes dry_run.json; a failed check is a StudyError."""
        from yade import O
        self._park(geo)
        self._engines(geo, None)
        if self.contact_model == "capture" or self.layer:   # a wall layer's file goes beside, not into a fluid case
            self.tracker.case_dir = os.path.join(self.out_dir, "dry_run_case")
            os.makedirs(os.path.join(self.tracker.case_dir, "constant"), exist_ok=True)
        # crystals owed from the start: the injector places them in the first step (a dry run's few
        # steps would otherwise see none at a real rate)
        self.injector.massDebt = DRY_RUN_CRYSTALS * scene_file.crystal_mass(self.scene) * 1.000001
        try:
            st.run_steps(n)
        except RuntimeError as e:
            raise StudyError(f"{self.kind}: dry run: {e}")
        if self.contact_model == "capture" or self.layer:
            self.tracker.update()
        bs, L = self.crystals(), self.ledger
        archived = getattr(self.tracker, "archivedMass", 0.0)
        added = L.addedMass + getattr(self.tracker, "copiesMass", 0.0)
        balance = L.injectedMass + added - (L.presentMass() + L.removedMass + sum(L.lostMasses) + archived)
        checks = {"finite states": bool(all(np.isfinite(bs[c]).all() for c in ("pos", "vel", "angVel"))),
                  "ledger closed": abs(balance) <= 1e-9 * max(L.injectedMass + L.addedMass, 1e-30)}
        st.write_json(os.path.join(self.out_dir, "dry_run.json"), dict(
            steps=n, dem_dt=O.dt, dem_dt_crit=self.dt_crit, dem_steps_per_fluid_step=self.sub, crystals=len(bs["ids"]),
            injected=L.injectedCount, checks=checks, ledger=self.ledger_state()))
        failed = [c for c, ok in checks.items() if not ok]
        if failed:
            raise StudyError(f"{self.kind}: dry run of {self.params['scene']} failed its checks: {', '.join(failed)} "
                             f"(after {n} DEM steps of {O.dt:.3g} s; {self.out_dir}/dry_run.json)")
        print(f"{self.kind}: dry run: {n} DEM steps of {O.dt:.3g} s, {L.injectedCount} crystals injected, checks passed")

    def _engines(self, geo, fc):
        """Injection, removal, a sector's seams, the DEM engines and the capture engine's settings,
        the same for a run and a dry run (fc None: no fluid). Returns the crystal mass rate."""
        from yade import O, AdhesiveTimeStep, CrystalInjector, OutletRemover, SectorSeams
        S, R, N, P = self.scene, self.scale, self.numerics, self.params
        k, d = S["contact"], S["crystals"]["d"]
        lo, hi = geo.bounds()
        rate = scene_file.solid_mass_rate(S, geo.volume) * R["injection"]
        inj = geo.injection(d, N["injection_radius"], N["injection_profile"] == "flux")
        # parcels: 1/W of the zone's share of the rate, each simulated crystal standing for W
        self.injector = injector = CrystalInjector(massRate=rate * inj.share / R["parcel_weight"], diameter=d,
                                   centre=tuple(inj.centre), normal=tuple(inj.normal), innerRadius=inj.inner,
                                   outerRadius=inj.outer, depth=inj.depth, velocity=tuple(geo.mean_velocity * inj.normal),
                                   material=self.mat, ledger=self.ledger, fluxRadius=inj.flux_outer,
                                   fluxInnerRadius=inj.flux_inner, arcStart=tuple(inj.arc_start), arcAngle=inj.arc_angle,
                                   coupling=fc, seed=P["seed"], label="injector")
        self.share = inj.share
        # a sector's seams (the geometry's rotational periodicity) first in the loop: a body the last
        # step took across a seam is back in the sector before the collider, the fluid's exchange
        # (else the solver does not find it and it gets no force for an interval) and the remover (to
        # which the rest of the ring is outside) see it
        seams = [] if geo.seams is None else [SectorSeams(coupling=fc, label="seams", **geo.seams)]
        margin = N["outlet_radius"] * geo.outlet.radius   # crystals farther than this outside the fluid's box are lost
        remover = OutletRemover(point=tuple(geo.outlet.point), normal=tuple(geo.outlet.normal), outletRadius=margin,
                                domainMin=tuple(lo - margin), domainMax=tuple(hi + margin), ledger=self.ledger,
                                coupling=fc, label="remover")
        O.engines = st.dem_engines(fc, gravity=self.gravity, range_factor=1 + k["range_pp"] / d, wall_range=k["range_pw"],
                                   first=seams, extra=[injector, remover] + (
                                       [getattr(self.tracker, "engine", self.tracker), AdhesiveTimeStep(automatic=False, interval=10000)]
                                       if self.contact_model == "full" else []),
                                   verlet_dist=N["verlet_dist"] * d, contact_model=self.contact_model)
        next(e for e in O.engines if e.label == "collider").avoidSelfInteractionMask = DEPOSIT_SELF_MASK
        if self.contact_model == "capture":
            cap = self._capture_engine()
            cap.rollTime, cap.depositMask = self.roll_time, DEPOSIT_MASK
            cap.entrancePoint, cap.entranceNormal = tuple(inj.centre), tuple(inj.normal)
            for s in seams:
                s.capture = cap   # agglomerates cross a seam as a whole
                cap.seams = s     # held deposit near a seam has images beyond the other
            cap.entranceLength = self.numerics["entrance_length"] * d
            # the morphological factor's copies join the ledger and, like captured crystals, the coupling
            # (the factor itself is set by the run loop: 1 during the spin-up)
            cap.ledger, cap.coupling, cap.seed = self.ledger, fc, P["seed"]
            self.sticking = None
            if scene_file.sticking(S) == "edges":
                cap.bounce = True
                self._set_wall_shear(cap, P["resume"], flow=fc is not None)
        if self.contact_model == "capture" or self.layer:
            self.tracker.attach(fc)
            self.tracker.case_dir = self.case
        return rate

    def _loop(self, t0, fc):
        out, dt, L, tr = self.out, self.fluid_dt, self.ledger, self.tracker
        from yade import O
        n_total = int(round(self.scale["t_end"] / dt))
        n_done = int(round(t0 / dt))
        progress = Progress(t0, self.scale["t_end"])
        self.wall0 = time.time()
        cap = self._capture_engine()
        # timing=1: engines.csv, per output interval, the wall time of each YADE engine (the fluid's
        # turn is inside FoamCoupling's) and of the study's own work between DEM runs (outputs)
        O.timingEnabled = bool(self.params["timing"])
        morphed = ([cap] if cap is not None else []) + ([tr] if isinstance(tr, RestedDeposit) else [])   # who applies M
        engine_s = {(e.label or type(e).__name__): e.execTime for e in O.engines}
        outputs_s, wall_row = 0.0, time.time()
        while n_done < n_total:
            for e in morphed:   # the morphological factor after its spin-up (flow time)
                e.morphFactor = self.scale["morph"] if n_done * dt >= self.scale["morph_spinup"] - 1e-12 else 1.0
            n_next = min([n_total] + [(n_done // n + 1) * n for n in self.n_of.values()])   # next output of any kind
            st.run_steps((n_next - n_done) * self.sub)
            t_out = time.time()
            n_done = n_next
            t = n_done * dt
            tr.update()
            for i in getattr(tr, "just_archived", ()):
                self.capture.pop(i, None)   # out of YADE: its id may be a new crystal's (its landing is not kept)
                self._static_rows.pop(i, None)
            last = n_done == n_total
            if n_done % self.n_of["output"] == 0 or last:
                if self.contact_model == "capture":
                    self._check_capture(t)
                travel, speed = self._post_capture()
                W, seams = self.scale["parcel_weight"], self._seams()
                # masses: W x the simulated ones (parcels), of the simulated domain (a sector: its share)
                out.row("series", dict(t=t, t_dep=scene_file.deposit_time(self.scale, t), dp_Pa=self.last_dp(), adhered_mass_kg=W * tr.adheredMass,
                                       adhered_count=tr.adheredCount, injected_mass_kg=W * L.injectedMass,
                                       added_mass_kg=W * (L.addedMass + getattr(tr, "copiesMass", 0.0)),
                                       present_mass_kg=W * L.presentMass(), removed_mass_kg=W * L.removedMass,
                                       lost_mass_kg=W * sum(L.lostMasses), n_frozen=tr.nFrozen,
                                       archived_mass_kg=W * getattr(tr, "archivedMass", 0.0),
                                       seam_crossings=seams.nCrossed if seams else 0,
                                       n_bodies=len(O.bodies), injection_deferred=self.injector.deferred,
                                       n_particles=L.presentCount(),
                                       adhered_travel_median_m=np.median(travel) if travel else 0.0,
                                       adhered_travel_p90_m=np.percentile(travel, 90) if travel else 0.0,
                                       adhered_speed_median_m_s=np.median(speed) if speed else 0.0,
                                       wall_s=time.time() - self.wall0))
                out.row("regions", dict(t=t, t_dep=scene_file.deposit_time(self.scale, t), **{rn: W * m for rn, m in zip(tr.regionNames, tr.regionMass)}))
                if self.params["timing"]:
                    now = {(e.label or type(e).__name__): e.execTime for e in O.engines}
                    out.row("engines", dict(t=t, wall_s=time.time() - wall_row, outputs_s=outputs_s + time.time() - t_out,
                                            **{k + "_s": 1e-9 * (v - engine_s.get(k, 0)) for k, v in now.items()}))
                    engine_s, outputs_s, wall_row = now, -(time.time() - t_out), time.time()
            if n_done % self.n_of["vtk"] == 0 or last:
                bs = self.crystals()
                out.vtk(n_done, bs["pos"], dict(radius=bs["radius"], velocity=bs["vel"],
                                                region=[tr.bodyRegion(int(i)) for i in bs["ids"]]))
            if n_done % self.n_of["checkpoint"] == 0 or last:
                if n_done % self.n_of["checkpoint"] == 0:
                    self._fluid_written(t)   # a checkpoint never gets ahead of the fluid state it resumes with
                out.save_checkpoint(t, self._state(), dict(
                    scene=os.path.abspath(self.params["scene"]), scene_data=self.scene, scale=self.params["scale"],
                    n_procs=self.params["n_procs"], ledger=self.ledger_state(), capture=self._capture_counters(),
                    seams=self._seams_state()))
                self.last_checkpoint = t
            progress.show(t, f"crystals {L.presentCount()}  adhered {tr.adheredCount}")
            outputs_s += time.time() - t_out
        progress.done()
        self.t_end = n_done * dt

    def _post_capture(self):
        """Distance each adhered crystal has moved since it was first seen adhered (at an output),
        and its speed: "adhered" is not "at rest" without rolling resistance. A captured crystal is a
        static body (0 and 0, not measured: the per-output cost would grow with the deposit)."""
        from yade import O
        if self.contact_model == "capture":
            return [0.0], [0.0]
        ids = self.tracker.adheredIds()
        for i in ids:
            if i not in self.capture:
                self.capture[i] = np.array(O.bodies[i].state.pos)
        travel = [float(np.linalg.norm(np.array(O.bodies[i].state.pos) - self.capture[i])) for i in ids]
        speed = [float(O.bodies[i].state.vel.norm()) for i in ids]
        return travel, speed

    def _seams(self):
        """The SectorSeams engine of a sector's study, or None."""
        from yade import O
        return next((e for e in O.engines if e.label == "seams"), None)

    def _seams_state(self):
        s = self._seams()
        return dict(nCrossed=s.nCrossed, massCrossed=s.massCrossed) if s else {}

    def _capture_engine(self):
        """The CaptureEngine of the engine list (scene_tools.dem_engines labels it), or None."""
        from yade import O
        return next((e for e in O.engines if e.label == "capture"), None)

    def _check_capture(self, t):
        """The capture model's margins with what the run measured so far: the largest v_n sqrt(M)
        of its captures and joins, the largest fluid force and torque on a deposit crystal held by one contact (a
        crystal with more is held by its neighbours too). A run that leaves the model's validity
        stops (its outputs so far are kept)."""
        from yade import O
        c = self._capture_engine()
        drag = torque = 0.0
        if not self.tracker.layer:
            # deposit-deposit pairs are not interactions: contacts by geometry
            for i, n in self.tracker.contact_counts().items():
                if n <= 1:
                    drag = max(drag, O.forces.permF(i).norm())
                    torque = max(torque, O.forces.permT(i).norm())
        m = capture_validity.margins(self.scene, c.approachSqrtMassSeen, drag, torque)
        if self.tracker.layer:
            # the deposit is a wall layer, not particles: no per-crystal fluid force to measure
            m.update(force=self.validity["a_priori"]["force"], moment=self.validity["a_priori"]["moment"], held_forces="a priori")
            m["limiting"] = min(capture_validity.MARGINS, key=lambda n: m[n] / capture_validity.THRESHOLD[n])
        m.update(t=t, max_speed_m_s=c.maxSpeedSeen, largest_mass_kg=c.largestMassSeen, speed_sqrt_mass=c.speedSqrtMassSeen,
                 max_drag_N=drag, max_torque_Nm=torque, approach_sqrt_mass=c.approachSqrtMassSeen)
        self.validity["measured"] = m
        try:
            capture_validity.check(self.scene, m, f"at t = {t:.6g} s (measured)")
        except ValueError as e:
            raise StudyError(f"{self.kind}: {e}")

    def _capture_counters(self):
        """The capture engine's counters, for a checkpoint (empty for the full law)."""
        if self.contact_model != "capture":
            return {}
        c = self._capture_engine()
        return dict(nCaptured=c.nCaptured, nCaptureEvents=c.nCaptureEvents, nJoins=c.nJoins, maxSpeedSeen=c.maxSpeedSeen,
                    speedSqrtMassSeen=c.speedSqrtMassSeen, approachSqrtMassSeen=c.approachSqrtMassSeen,
                    largestMassSeen=c.largestMassSeen, nSettled=c.nSettled,
                    nSettleTruncated=c.nSettleTruncated, settleTravel=c.settleTravel,
                    sizes={str(k): v for k, v in c.capturedSizes().items()}, nClones=c.nClones,
                    cloneDebt=c.cloneDebt, nClonesNoStart=c.nClonesNoStart, nClonesNoLanding=c.nClonesNoLanding,
                    nBounces=c.nBounces, nRollStarts=c.nRollStarts, nRollStops=c.nRollStops, nRollReleased=c.nRollReleased,
                    rollTravel=c.rollTravel, rng=c.rngState())

    def _capture_summary(self):
        """The capture model's counters (empty for the full law)."""
        if self.contact_model != "capture":
            return {}
        c = self._capture_engine()
        return dict(captured=c.nCaptured, capture_events=c.nCaptureEvents, joins=c.nJoins,
                    captured_sizes={str(k): v for k, v in sorted(c.capturedSizes().items())},
                    morph_factor=c.morphFactor, morph_copies=c.nClones, morph_copies_owed=c.cloneDebt,
                    morph_deferred_no_start=c.nClonesNoStart, morph_deferred_no_landing=c.nClonesNoLanding,
                    agglomerates_in_flight=len(c.groups()), largest_in_flight=c.largestGroup,
                    max_speed_m_s=c.maxSpeedSeen, roll_time_s=c.rollTime,
                    roll_time_linearity=self.roll_measurement["linearity"], settled=c.nSettled, settle_truncated=c.nSettleTruncated,
                    settle_travel_mean_m=c.settleTravel / max(c.nSettled, 1), sticking=self.sticking or {"model": "always"},
                    bounces=c.nBounces, roll_starts=c.nRollStarts, roll_stops=c.nRollStops, roll_released=c.nRollReleased, rolling_now=c.nRolling,
                    roll_travel_mean_m=c.rollTravel / max(c.nRollStarts, 1), dem_dt_limit_s=self.dt_capture, flight_speed_bound_m_s=self.flight_speed, validity=self.validity,
                    resumed_groups=[list(g) for g in self.resumed_groups])

    def _finish(self, geo, fc, t0, rate, info):
        from yade import O
        wall = time.time() - self.wall0
        yadefoam.stop_fluid(fc)
        S, R, P = self.scene, self.scale, self.params
        full = scene_file.geometry_section(S).get("length")   # a conduit's length (a valve has none)
        st.write_json(os.path.join(self.out_dir, "run.json"), dict(
            scene=os.path.abspath(P["scene"]), scene_data=S, scale_name=P["scale"], scale=R, numerics=self.numerics,
            params=P, title=S["title"],
            accelerations={"contact model": self.contact_model,
                           "softer contacts (E divided by)": R["soften"] if self.contact_model == "full" else "none (no springs)",
                           "injection rate multiplied by": R["injection"],
                           "morphological factor (deposit growth multiplied by)": R["morph"],
                           "morphological factor from flow time [s]": R["morph_spinup"],
                           "deposit time over flow time at the end": scene_file.deposit_time(R, self.t_end) / self.t_end,
                           "length simulated / full length": R["length"] / full if full else 1.0,
                           "share of the scene simulated (a sector of a symmetric scene)": self.share,
                           "parcel weight (crystals per simulated crystal)": R["parcel_weight"],
                           "frozen deposits": bool(R["freeze"]),
                           "fluid displaced by crystals in continuity (displacementContinuity)":
                               "on" if self.numerics["displacement_continuity"] else "off (spikes otherwise)"},
            contact_model=self.contact_model, capture=self._capture_summary(),
            dem_dt=O.dt, dem_dt_crit=self.dt_crit, dem_steps_per_fluid_step=self.sub, fluid_dt=self.fluid_dt,
            mass_rate_kg_s=rate, mean_velocity=geo.mean_velocity, cells=geo.n_cells, regions=self.regions,
            region_area_m2=self.region_area, tube_volume_m3=geo.volume, simulated_length_m=R["length"],
            resumed_from=t0, wall_seconds_this_run=wall, ledger=self.ledger_state(), present_mass_kg=self.ledger.presentMass(),
            entrance_length_m=self.numerics["entrance_length"] * S["crystals"]["d"], entrance_wall_m=self.entrance_m,
            injection_deferred=self.injector.deferred, beyond_limits=self.beyond_limits,
            parcel_weight=R["parcel_weight"], share_of_scene=self.share, seams=self._seams_state(),
            **info))
        print(f"{self.kind}: {self.name} scale {P['scale']}: t = {self.t_end:.4g} s in {wall:.0f} s; outputs in {self.out_dir}")
        if self.injector.deferred:
            print(f"{self.kind}: WARNING: {self.injector.deferred} crystal insertions were deferred for lack of room in the "
                  f"injection slab (the mass stays due): the crystal rate fell short of the scene's", file=sys.stderr)
