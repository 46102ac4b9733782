"""The capture model's study side: its validity margins measured as the run goes (a run that
leaves them stops), the engine's counters for run.json, and each adhered crystal's travel since
it was first seen adhered (the full law's)."""
import numpy as np

from scaledem.study import capture_validity
from scaledem.study.config import StudyError


class CaptureSide:
    """The capture model's part of a Study (scaledem/study/study.py)."""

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
