"""Every limit the studies enforce, in one place, each with the measurement it comes from
(issue 14, item 4). `check(study)` runs before a run starts (scaledem/study/study.py) and refuses a
setting beyond a limit with a message naming the setting, its value, the limit and its source.
Limits measured one factor at a time do not bound combinations: COMBINATIONS lists the ones that
were measured together.

Checked elsewhere, listed here so this is the one table of them (`table()`):
- the capture model's validity (scaledem/study/capture_validity.py: a priori and during the run);
- CaptureEngine's swept step (a crystal may move at most sweptFraction x the smallest adhesive
  range per DEM step, relative to a capture surface: checked every step, yade_plugin/Capture.hpp)."""
import math

from scaledem import physics
from scaledem.geometry.interface import MAX_CELLS

# held drag: the fluid's force of an exchange is held until the next; the settling sphere stays
# within 0.5% at 1 relaxation time m/beta per exchange and diverges at 2 (bench/drag_relaxation.json)
HELD_INTERVAL_OVER_TAU = 1.0
# relaxed drag: within 0.7% up to 10 m/beta; at 30 the mean holds but the velocity fluctuates by
# 1% (particle Courant number 0.8): bench/drag_relaxation.json, largest_interval_relaxed_over_tau
RELAXED_INTERVAL_OVER_TAU = 10.0
# ... per (scene kind, flow model), where the kind's own bench measured a longer interval within
# its criterion. The laminar valve: fluid_dt 1e-3 s = 26.7 relaxation times (flight_safety 3, the full ddt correction) kept
# crystal positions after 1.5 s within 4.47 um (p95) of the reference's, 0.94 of the 4.77 um
# allowed (bench/valve_exchange.json; one seed, 331 parcels): the laminar flow is slow and smooth
# enough that the crystals' lag behind it does not grow; the next measured, 3.125e-3 s = 83 relaxation
# times, is 13.1 um off (2.7x the allowed), so the edge lies between the two
RELAXED_INTERVAL_MAX = {("ssv", "laminar"): 26.7}
# held drag, per scene kind, where the kind's deposit set-up measured the interval's error: the DTB
# (case I, capture model, wall layer, 4 ms, 3 seeds, against 1e-5 s): 2e-5 s differs by 12% +- 28%
# (not told from the seeds' scatter), 4e-5 s by 49% +- 27% in the dp rise (bench/stability_map.json)
HELD_INTERVAL_MAX_S = {"dtb": 2e-5}


def relaxed_interval_limit(kind, S):
    """The relaxed drag's largest exchange interval [relaxation times] for scene S of this kind."""
    return RELAXED_INTERVAL_MAX.get((kind, S["flow"]["model"]), RELAXED_INTERVAL_OVER_TAU)
# relaxed drag: the fluid velocity a crystal is driven by goes stale as it crosses cells; measured
# up to a particle Courant number of 0.8 (bench/drag_relaxation.json, relaxed 30)
RELAXED_PARTICLE_COURANT = 0.8
# the fluid step: laminar PIMPLE with one outer corrector on the conduits' O-grid stays within 0.4% of
# the smallest step's clean dp up to a fluid Courant number 2 U dt / cell (cell = (volume/cells)^(1/3))
# of 3.2 and dies of a floating-point exception in the U solve from 4.0 (bench/fluid_courant.json; the
# pipe, one seed: the DTB coil has the same O-grid; the valve's steps are far below it)
FLUID_COURANT_MAX = 3.2
# held flow: re-solved once the deposit's drag changed by this fraction of dp x A; 0.01 stays
# within 1.32% of the transient solve, 0.02 and 0.04 miss a jump by 14.6% (bench/flow_hold.json)
FLOW_HOLD_MAX = 0.01
# the capture model's DEM step in relaxation times with the relaxed drag ([numerics] flight_safety),
# per scene kind: the largest measured within the criterion of bench/valve_exchange.py (crystal
# positions after 1.5 s within 0.05 (r + delta_pw) of the reference's at p95: about 10% of an
# interception capture); a kind not measured keeps flight_safety = safety. Valve: 3 (the swept
# limit caps the step at 7.8e-5 s; p95 1.15 um against 4.8 um allowed; 2.2x faster); the exchange
# interval there stays under 10 relaxation times (26.7 gave 60 um with OpenFOAM's ddt correction,
# 4.47 um, 0.94 of the criterion, with the full one: bench/valve_exchange.json)
FLIGHT_SAFETY_MAX = {"ssv": 3.0}
# the morphological factor, per scene kind: the largest M measured within the error budget on the
# scene's deposit set-up (bench/morph_factor.json); a kind not measured takes none (M = 1 only)
MORPH_MAX = {}
# the turbulent walk's well-mixed drift is exact to first order in the gradients at any fluid step
# over T_L; what breaks it is a walk step comparable with the length over which k varies. Limit: the
# rms step over one fluid step, sigma dt sqrt(V(a)) (V the OU interval mean's variance, a = dt/T_L),
# over the cell size (the shortest variation a mesh resolves), the largest cell by cell. Uniform
# tracers stayed uniform at 0.10 and 0.22 of k's length lambda/(2 pi) (a 0.07-0.26 and 0.65-2.6;
# tests/test_fluid.py); at 0.84 the drift over-corrects (low-k/high-k count 0.84). Valve: 0.02.
WALK_STEP_OVER_CELL_MAX = 0.22

COMBINATIONS = ("capture model + wall layer + entrance (bench/deposit_cost.json, bench/morph_factor.json)",
                "capture model + held flow 0.005-0.04 (bench/flow_hold.json)",
                "relaxed drag alone (bench/drag_relaxation.json: settling sphere, no deposit)",
                "capture + wall layer + held flow 0.01 + relaxed drag + M 3 or 10, and each of them on capture + "
                "wall layer (bench/acceleration_ladder.json)")


class LimitError(ValueError):
    pass


def relaxation_time(S):
    """Stokes relaxation time of a crystal, rho_p d^2 / (18 mu) [s]: m/beta as Re_p -> 0 (at larger
    Re_p the drag is larger and m/beta shorter, so above Re_p ~ 1 this is not conservative)."""
    return physics.relaxation_time(S["crystals"]["rho"], S["crystals"]["d"], S["fluid"]["mu"])


def check(kind, S, R, numerics, mean_velocity, cell_size, scale="default"):
    """Refuses the run's settings beyond a measured limit. S: scene, R: run scale (named scale in the
    messages: fluid_dt and morph are its keys), numerics: the [numerics] in force, mean_velocity
    [m/s] and cell_size [m] (a typical fluid cell's edge) of the geometry."""
    at = f"[scales.{scale}] "
    tau = relaxation_time(S)
    relaxed = S["forces"]["drag_coupling"] == "relaxed"
    limit = relaxed_interval_limit(kind, S) if relaxed else HELD_INTERVAL_OVER_TAU
    ratio = R["fluid_dt"] / tau
    if not relaxed and R["fluid_dt"] > HELD_INTERVAL_MAX_S.get(kind, math.inf) * (1 + 1e-9):
        raise LimitError(at + f"fluid_dt = {R['fluid_dt']:.3g} s is beyond the {HELD_INTERVAL_MAX_S[kind]:.3g} s measured within the "
                         f"error budget for '{kind}' scenes with [forces] drag_coupling = \"held\" (bench/stability_map.json: "
                         "4e-5 s changed the dp rise by 49%)")
    if ratio > limit:
        source = ("bench/valve_exchange.json" if relaxed and (kind, S["flow"]["model"]) in RELAXED_INTERVAL_MAX
                  else "bench/drag_relaxation.json")
        raise LimitError(at + f"fluid_dt = {R['fluid_dt']:.3g} s is {ratio:.3g} crystal relaxation times (Stokes, {tau:.3g} s); "
                         f"the limit with [forces] drag_coupling = \"{S['forces']['drag_coupling']}\" for '{kind}' scenes is "
                         f"{limit:g} ({source})" + ("" if relaxed else "; \"relaxed\" allows 10"))
    courant = 2 * mean_velocity * R["fluid_dt"] / cell_size   # the fastest crystal (and flow): twice the mean velocity
    if relaxed and courant > RELAXED_PARTICLE_COURANT:
        raise LimitError(at + f"fluid_dt = {R['fluid_dt']:.3g} s gives a particle Courant number of {courant:.3g} (2 U dt / cell, "
                         f"U {mean_velocity:.3g} m/s from [fluid] flow_rate, cell {cell_size:.3g} m); the limit of the relaxed drag is {RELAXED_PARTICLE_COURANT:g} "
                         "(bench/drag_relaxation.json)")
    if courant > FLUID_COURANT_MAX:
        raise LimitError(at + f"fluid_dt = {R['fluid_dt']:.3g} s gives a fluid Courant number of {courant:.3g} (2 U dt / cell, "
                         f"U {mean_velocity:.3g} m/s from [fluid] flow_rate, cell {cell_size:.3g} m); the flow was measured stable up to {FLUID_COURANT_MAX:g} "
                         "(bench/fluid_courant.json: it diverged at 4.0)")
    flight = numerics.get("flight_safety", numerics["safety"])
    if flight > numerics["safety"] and flight > FLIGHT_SAFETY_MAX.get(kind, 0.0):
        raise LimitError(f"[numerics] flight_safety = {flight:g} is beyond the largest measured for '{kind}' scenes "
                         f"({FLIGHT_SAFETY_MAX.get(kind, numerics['safety']):g}; bench/valve_exchange.json)")
    if numerics["flow_hold"] > FLOW_HOLD_MAX:
        raise LimitError(f"[numerics] flow_hold = {numerics['flow_hold']:g} is beyond the measured {FLOW_HOLD_MAX:g} "
                         "(0.02 missed a dp jump by 14.6%: bench/flow_hold.json)")
    if R["morph"] > 1:
        m_max = MORPH_MAX.get(kind, 1.0)
        if R["morph"] > m_max:
            raise LimitError(at + f"morph = {R['morph']:g} is beyond the largest morphological factor measured within the error "
                             f"budget for '{kind}' scenes, {m_max:g} (bench/morph_factor.json)")


def soften_limit(S, R, overlap_limit):
    """The largest contact softening at which a crystal pulled over the wall range overlaps the wall
    by at most overlap_limit d (beyond about half a radius crystals tunnel through: measured, see
    the scene files' [numerics] overlap_limit); returns (overlap over d at R's softening, the limit).
    Within it the softening hardly moves what a run gives where the adhesion is weak: at f_adh 10,
    E/100 and E/1000 gave E/10's crystal fates to 0.2 points (bench/dtb_deposition_sensitivity.json)."""
    from scaledem.study import scene_file
    d, k = S["crystals"]["d"], S["contact"]
    # constant adhesion pulls a crystal over the whole wall range: it arrives at
    # v = sqrt(2 F_adh delta_pw / m) and stops within sqrt(2 F_adh delta_pw / K1), K1 = E r
    overlap = math.sqrt(2 * scene_file.adhesion_force(S) * k["range_pw"] / (k["E"] / R["soften"] * d / 2))
    # no pull (no adhesion or no wall range): any softening keeps the overlap at 0
    return overlap / d, R["soften"] * (overlap_limit * d / overlap) ** 2 if overlap > 0 else math.inf


def table():
    """The limits as rows (what, limit, source) for the README and the reports."""
    return [("exchange interval, held drag", f"{HELD_INTERVAL_OVER_TAU:g} relaxation time", "bench/drag_relaxation.json"),
            ("exchange interval, relaxed drag", f"{RELAXED_INTERVAL_OVER_TAU:g} relaxation times; "
             + ", ".join(f"{k} {m}: {v:g}" for (k, m), v in RELAXED_INTERVAL_MAX.items()),
             "bench/drag_relaxation.json; bench/valve_exchange.json"),
            ("exchange interval, held drag, per scene kind", ", ".join(f"{k}: {v:g} s" for k, v in HELD_INTERVAL_MAX_S.items()),
             "bench/stability_map.json"),
            ("particle Courant number, relaxed drag", f"{RELAXED_PARTICLE_COURANT:g}", "bench/drag_relaxation.json"),
            ("fluid Courant number (2 U dt / cell, a priori)", f"{FLUID_COURANT_MAX:g}", "bench/fluid_courant.json"),
            ("[numerics] flow_hold", f"{FLOW_HOLD_MAX:g}", "bench/flow_hold.json"),
            ("[numerics] flight_safety (capture model, relaxed drag)",
             ", ".join(f"{k}: {v:g}" for k, v in FLIGHT_SAFETY_MAX.items()) + "; others: = safety", "bench/valve_exchange.json"),
            ("turbulent walk: rms step per fluid step / cell size (well-mixed drift)", f"{WALK_STEP_OVER_CELL_MAX:g} in every cell",
             "tests/test_fluid.py (well-mixed tracers), docs/fluid-solver.md"),
            ("mesh size", f"{MAX_CELLS:.0e} cells", "scaledem/geometry/interface.py (MAX_CELLS)"),
            ("morphological factor", ", ".join(f"{k}: {v:g}" for k, v in MORPH_MAX.items()) or "1 (none validated)",
             "bench/morph_factor.json"),
            ("contact softening", "crystal-wall overlap <= [numerics] overlap_limit d", "scene files, scaledem/study/limits.py"),
            ("DEM step", "safety <= 1 x the critical step", "scaledem/study/scene_file.py (FRACTION), scaledem/study/config.py (override)"),
            ("capture model", "energy, force and moment margins (energy and moment modelled, not refused, with [contact] "
             "sticking = \"edges\": tests/test_contact_law.py against the full law)", "scaledem/study/capture_validity.py"),
            ("capture swept step", "sweptFraction x smallest range per step", "yade_plugin/Capture.hpp")]
