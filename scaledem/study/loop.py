"""The run loop: DEM steps between fluid exchanges until the next output of any kind, then the
deposit's update, the time-series rows, particle VTK files and checkpoints, and the progress line."""
import time

import numpy as np

from scaledem.study import scene_file
from scaledem.study import scene_tools as st
from scaledem.study.outputs import Progress
from scaledem.study.rested_deposit import RestedDeposit


class RunLoop:
    """The run loop of a Study (scaledem/study/study.py)."""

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
                out.save_checkpoint(t, *self.state())
                self.last_checkpoint = t
            progress.show(t, f"crystals {L.presentCount()}  adhered {tr.adheredCount}")
            outputs_s += time.time() - t_out
        progress.done()
        self.t_end = n_done * dt
