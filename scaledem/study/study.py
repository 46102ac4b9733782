"""The study machinery shared by every scene (DTB, pipe, valve): a scene runner configures a
Study with its scene file and geometry (scaledem/geometry/interface.py); the Study does the rest.

    study = Study("dtb")                     # command line: scene=, scale=, out=, resume=, ...
    geo = coil(...)                          # the scene's geometry, at study.scale["length"]
    study.run(geo, info={...})               # extra run.json entries of the scene

A Study is its parts, one module each: configuration (config.py: arguments, scene, scale), the DEM
set-up (dem_setup.py), the fluid case (fluid_case.py), the checkpoint (checkpoint.py: a state()/
restore() part per component), the capture model's study side (capture_side.py), the run loop
(loop.py) and the outputs (outputs.py). This module runs them in order: limits, materials, walls
and step, the fluid case or the resumed one, the engines, the loop, run.json.
"""
import os
import sys
import time

import numpy as np

from scaledem.coupling import yadefoam
from scaledem.study import capture_roll, capture_validity, limits, scene_file
from scaledem.study import scene_tools as st
from scaledem.study.capture_side import CaptureSide
from scaledem.study.checkpoint import Checkpointing
from scaledem.study.config import StudyConfig, StudyError
from scaledem.study.dem_setup import DemSetup
from scaledem.study.fluid_case import FluidCase
from scaledem.study.loop import RunLoop
from scaledem.study.outputs import CheckpointError, StudyOutputs

__all__ = ["Study", "StudyError"]


DRY_RUN_CRYSTALS = 20


class Study(StudyConfig, DemSetup, FluidCase, Checkpointing, CaptureSide, RunLoop):
    """One study run of scene kind `kind` (the scene file's `scene`); see the module doc."""

    def run(self, geo, info=None):
        """Sets up and runs the study on geometry geo; writes run.json with info added. A refusal
        names the scene file (its messages name the section and key)."""
        try:
            self._run(geo, info)
        except StudyError as e:
            raise self._in_file(e) from None

    def _run(self, geo, info):
        from yade import O, MassLedger
        S, R, N, P = self.scene, self.scale, self.numerics, self.params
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
            missing = self.missing(arr)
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
        restored = [] if arr is None else self.restore_bodies(arr, meta)
        # YADE time restarts at 0 on resume (O.time is read-only); the outputs count fluid steps
        fc = yadefoam.start_fluid(self.case, [self.park] + restored, P["n_procs"])
        rate = self._engines(geo, fc)
        if arr is not None:
            self.restore(arr, meta, restored)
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

    def _finish(self, geo, fc, t0, rate, info):
        from yade import O
        wall = time.time() - self.wall0
        yadefoam.stop_fluid(fc)
        S, R, P = self.scene, self.scale, self.params
        full = scene_file.geometry_section(S).get("length")   # a conduit's length (a valve has none)
        length_fraction = R["length"] / full if full else 1.0
        st.write_json(os.path.join(self.out_dir, "run.json"), dict(
            scene=os.path.abspath(P["scene"]), scene_data=S, scale_name=P["scale"], scale=R, numerics=self.numerics,
            params=P, title=S["title"],
            accelerations={"contact model": self.contact_model,
                           "softer contacts (E divided by)": R["soften"] if self.contact_model == "full" else "none (no springs)",
                           "injection rate multiplied by": R["injection"],
                           "morphological factor (deposit growth multiplied by)": R["morph"],
                           "morphological factor from flow time [s]": R["morph_spinup"],
                           "deposit time over flow time at the end": scene_file.deposit_time(R, self.t_end) / self.t_end,
                           "length simulated / full length": length_fraction,
                           "share of the scene simulated (a sector of a symmetric scene)": self.share,
                           "parcel weight (crystals per simulated crystal)": R["parcel_weight"],
                           "frozen deposits": bool(R["freeze"]),
                           "fluid displaced by crystals in continuity (displacementContinuity)":
                               "on" if self.numerics["displacement_continuity"] else "off (spikes otherwise)"},
            contact_model=self.contact_model, capture=self._capture_summary(),
            dem_dt=O.dt, dem_dt_crit=self.dt_crit, dem_steps_per_fluid_step=self.sub, fluid_dt=self.fluid_dt,
            mass_rate_kg_s=rate, mean_velocity=geo.mean_velocity, cells=geo.n_cells, regions=self.regions,
            region_area_m2=self.region_area, tube_volume_m3=geo.volume, simulated_length_m=R["length"], simulated_length_fraction=length_fraction,
            resumed_from=t0, wall_seconds_this_run=wall, ledger=self.ledger_state(), present_mass_kg=self.ledger.presentMass(),
            entrance_length_m=self.numerics["entrance_length"] * S["crystals"]["d"], entrance_wall_m=self.entrance_m,
            injection_deferred=self.injector.deferred, beyond_limits=self.beyond_limits,
            parcel_weight=R["parcel_weight"], share_of_scene=self.share, seams=self._seams_state(),
            **info))
        print(f"{self.kind}: {self.name} scale {P['scale']}: t = {self.t_end:.4g} s in {wall:.0f} s; outputs in {self.out_dir}")
        if self.injector.deferred:
            print(f"{self.kind}: WARNING: {self.injector.deferred} crystal insertions were deferred for lack of room in the "
                  f"injection slab (the mass stays due): the crystal rate fell short of the scene's", file=sys.stderr)
