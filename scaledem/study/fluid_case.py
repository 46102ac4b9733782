"""The fluid side of a study: the case's values from the scene, the new case with its particle-free
precursor, the turbulent walk's limits from the flow the run starts from, the walls' shear for
the capture model's rolling edge, and the case's state on resume and at a checkpoint."""
import math
import os
import shutil
import sys
import time

import numpy as np

from scaledem.coupling import wall_shear, yadefoam
from scaledem.foamio import case as foam_case
from scaledem.geometry.triangles import triangle_areas
from scaledem.study import limits, scene_file
from scaledem.study.config import StudyError


class FluidCase:
    """The fluid case of a Study (scaledem/study/study.py)."""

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

    def _beyond_limit(self, e):
        """A setting beyond a measured limit: refused, or run with a warning (beyond_limits=1, run.json)."""
        if not self.allow_beyond:
            raise StudyError(f"{self.kind}: {e} (beyond_limits=1 runs it anyway, for a bench that measures the limit)")
        print(f"{self.kind}: WARNING: beyond a measured limit: {e}", file=sys.stderr)
        self.beyond_limits = str(e)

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
