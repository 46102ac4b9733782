"""The DEM side of a study: materials (contacts softened by the scale), wall facets with their
regions, the DEM step (the contacts' critical step, or the capture model's flight step), the
deposit tracker, the parked body, and the engine list (injection, removal, a sector's seams, the
capture engine's settings). Runs inside YADE."""
import math
import os

import numpy as np

from scaledem.geometry.triangles import triangle_areas
from scaledem.physics import relaxation_time
from scaledem.study import limits, scene_file
from scaledem.study import scene_tools as st
from scaledem.study.captured_deposit import CapturedDeposit
from scaledem.study.config import StudyError
from scaledem.study.rested_deposit import RestedDeposit


# groupMasks: crystals in flight keep the injector's 1; walls (and the capture model's deposit
# crystals) get DEPOSIT_MASK, which shares a bit with the collider's avoidSelfInteractionMask, so the
# collider pairs crystals with walls and deposit but never wall with wall (the full law's 62k facets
# of the 0.26 m coil made 1.7e6 such pairs, 0.13 s per DEM step of the interaction loop) nor, in the
# capture model, deposit with deposit or wall (SPEC.md §4)
DEPOSIT_MASK, DEPOSIT_SELF_MASK = 3, 2


class DemSetup:
    """The DEM set-up of a Study (scaledem/study/study.py)."""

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

    def _park(self, geo):
        """One parked sphere far away: it keeps FoamCoupling's id list non-empty before the first
        injection (it overlaps no fluid box, so it is never sent), and is the capture model's probe."""
        from yade import O
        self.park = st.add_spheres([geo.bounds()[1] + 1.0], self.scene["crystals"]["d"] / 2, self.mat)[0]
        O.bodies[self.park].dynamic = False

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

    def _capture_engine(self):
        """The CaptureEngine of the engine list (scene_tools.dem_engines labels it), or None."""
        from yade import O
        return next((e for e in O.engines if e.label == "capture"), None)

    def _seams(self):
        """The SectorSeams engine of a sector's study, or None."""
        from yade import O
        return next((e for e in O.engines if e.label == "seams"), None)

    def _seams_state(self):
        s = self._seams()
        return dict(nCrossed=s.nCrossed, massCrossed=s.massCrossed) if s else {}
