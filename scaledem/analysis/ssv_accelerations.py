"""The valve's accelerations in a report: each faster setting a run used, with its error as
measured on the valve by its bench (or where it was measured, or that it was not)."""
import os

import numpy as np

from scaledem import REPO
from scaledem.analysis import acceleration_error, records
from scaledem.study import limits
from scaledem.study.scene_file import flow_rate

# the valve's own measurements of its accelerations (bench/*.py write them): scaledem/analysis/records.py
VALVE_EXCHANGE, VALVE_CLEAN_FLOW, VALVE_PARCELS = (r.path for r in (records.VALVE_EXCHANGE, records.VALVE_CLEAN_FLOW,
                                                                      records.VALVE_PARCELS))


def _exchange_variants(ex, held=True):
    """[(fluid_dt, flight_safety, entry)] of bench/valve_exchange.json's runs: the held ones
    ("fluid_dt:flight_safety"), or with held=False those that solved the flow ("...:flow_hold")."""
    return [(float(k.split(":")[0]), float(k.split(":")[1]), v) for k, v in (ex or {}).get("runs", {}).items()
            if (k.count(":") == 1) == held]


def flow_solves(folder):
    """(steps held, steps solved) of the coupled run's flowHold (the solver log's last count), or None."""
    path = os.path.join(folder, "case", "log.scalePimpleFoam")
    if not os.path.exists(path):
        return None
    last = None
    with open(path, errors="replace") as fh:
        for line in fh:
            if line.startswith("flowHold:") and "steps held" in line:
                last = line
    if last is None:
        return None
    w = last.split()
    return int(w[1]), int(w[4])


def valve_rungs(run, folder, parcels_adhered):
    """The accelerations a valve run used, each with its error as measured on the valve (or where
    it was measured, or that it was not): rows (acceleration, setting, error [fraction or None],
    what the error is, where it comes from)."""
    repo = REPO
    S, N = run["scene_data"], run["numerics"]
    rows = []
    clean = records.read(records.VALVE_CLEAN_FLOW, repo)
    # both benches ran the scene at its printed rate (the clean-flow bench records it)
    other = clean and abs(flow_rate(S) / clean["flow_rate_m3_s"] - 1) > 1e-6
    at = f" (measured at {clean['flow_rate_m3_s']:.3g} m3/s, not this run's rate)" if other else ""
    if run["sector_deg"] < 360:
        err = clean and clean.get("sector_45_vs_90") if run["sector_deg"] == 45 else None
        rows.append(("sector (8-fold symmetry)", f"{run['sector_deg']:g} deg", err and abs(err),
                     "clean dp against the 90 deg sector's after 40 s" + at if err is not None else "not measured at this angle",
                     VALVE_CLEAN_FLOW))
    f = run["mesh_factor"]
    err = clean and clean.get("resolution_1_vs_2") if f == 2 else (0.0 if f == 1 else None)
    rows.append(("mesh", f"mesh factor {f:g}", None if err is None else abs(err),
                 "clean dp against mesh factor 1 (the paper mesh)" + at if f == 2 else "the finest mesh measured" if f == 1
                 else "not measured at this factor", VALVE_CLEAN_FLOW))
    ex = records.read(records.VALVE_EXCHANGE, repo)
    # the exchange bench's variant at this run's fluid step and flight step (both measured together)
    here = next((v for dt, fs, v in _exchange_variants(ex) if abs(dt / run["fluid_dt"] - 1) < 1e-6
                 and fs == N["flight_safety"]), None) if ex else None
    if run["contact_model"] == "capture" and ex:
        r = here
        rows.append(("flight step", f"flight_safety {N['flight_safety']:g} (DEM step {run['dem_dt']:.3g} s)",
                     r and r["error_p95_over_range_pw"],
                     "p95 position error after 1.5 s over the wall range, against flight_safety 0.3" + at if r else
                     "not measured at this fluid step and flight step", VALVE_EXCHANGE))
    if S["forces"]["drag_coupling"] == "relaxed":
        ref = ex and ex.get("reference", "").split(":")[0]
        at_ref = ref and abs(float(ref) / run["fluid_dt"] - 1) < 1e-6
        # the next longer step the bench measured
        longer = sorted(((dt, v) for dt, _, v in _exchange_variants(ex)
                         if dt > run["fluid_dt"] and "error_p95_over_range_pw" in v), key=lambda x: x[0])
        limit = limits.relaxed_interval_limit("ssv", S)
        nxt = (f" (at {longer[0][0]:.3g} s crystals move by {longer[0][1]['error_p95_over_range_pw']:.2g} wall ranges, p95; "
               f"scaledem/study/limits.py keeps the step below {limit:g} relaxation times)") if longer else ""
        if at_ref:
            rows.append(("exchange interval (relaxed drag)", f"fluid_dt {run['fluid_dt']:.4g} s", None,
                         "the exchange bench's reference step, not measured against a shorter one" + nxt, VALVE_EXCHANGE))
        else:
            rows.append(("exchange interval (relaxed drag)", f"fluid_dt {run['fluid_dt']:.4g} s",
                         here and here["error_p95_over_range_pw"],
                         "with the flight step, measured together: the p95 position error after 1.5 s over the wall range "
                         f"against {ex['reference'].replace(':', ' s, flight_safety ')}" if here else "not measured at this step",
                         VALVE_EXCHANGE))
    if run["contact_model"] == "capture":
        rows.append(("capture events", "capture model", None,
                     "not measured on the valve against the full law (its springs need ~1e-8 s steps here); a-priori "
                     "margins in run.json capture.validity", "scaledem/study/capture_validity.py"))
    if S["deposit"]["model"] == "wallLayer":
        dtb = acceleration_error.ladder_errors([("deposits out", "")], os.path.join(repo, acceleration_error.LADDER))
        e, how = dtb["deposits out"]
        rows.append(("deposits out", f"wall layer, surface {S['deposit'].get('surface', 'bodies')}", None,
                     "not measured on the valve; on the DTB " + (f"{100 * e:.3g}% ({how}: a sparse deposit's dp)" if e is not None
                                                                 else how), acceleration_error.LADDER))
    if N["flow_hold"] > 0:
        fs = flow_solves(folder)
        spread = clean and clean["runs"].get("45x2", {})
        unsteady = spread and spread["dp_last_quarter_spread_Pa"] / spread["dp_last_quarter_mean_Pa"]
        # the exchange bench's run that solved the flow at every step, at this run's steps
        solved_all = [(dt, v) for dt, fs_, v in _exchange_variants(ex, held=False)
                      if fs_ == N["flight_safety"] and v.get("flow_hold") == 0 and "held_flow_error_p95_over_range_pw" in v]
        solved = next((v for dt, v in solved_all if abs(dt / run["fluid_dt"] - 1) < 1e-6 and not other), None)
        setting = f"flow_hold {N['flow_hold']:g}" + (f" ({fs[1]} of {fs[0] + fs[1]} steps solved" + (
            f" since the resume at {run['resumed_from']:g} s)" if run.get("resumed_from") else ")") if fs else "")
        if solved:
            rows.append(("held flow", setting, solved["held_flow_error_p95_over_range_pw"],
                         "p95 distance after 1.5 s over the wall range between the held flow's crystals and those of the "
                         "flow solved at every step (same steps)", VALVE_EXCHANGE))
        elif solved_all:
            dt, v = solved_all[0]
            rows.append(("held flow", setting, None, f"not measured at this run's {'rate' if other else 'step'}; at the "
                         f"printed rate with fluid_dt {dt:g} s the held crystals are {v['held_flow_error_p95_over_range_pw']:.2g} "
                         "wall ranges (p95) off those of the flow solved at every step", VALVE_EXCHANGE))
        else:
            rows.append(("held flow", setting, None, "not measured on the valve; the held flow is the precursor's, whose "
                         f"clean dp still moved by {100 * unsteady:.2g}% (range) over its last 10 s" + at if unsteady
                         else "not measured on the valve", VALVE_CLEAN_FLOW))
    W = run.get("parcel_weight", 1.0)
    if W > 1:
        # a parcel is one sphere: the fluid and later crystals meet 1/W of the deposit's volume
        pb = records.read(records.VALVE_PARCELS, repo)
        summary = (pb or {}).get("summary", {})
        measured = summary.get(f"{W:g}", {})
        tail = (f"; the fluid and later crystals meet 1/{W:g} of the deposit's volume (its dp rise and the "
                "capture on deposit are not scaled up)")
        noise = (f"counting noise of the deposit: 1/sqrt({parcels_adhered}) = {100 / np.sqrt(parcels_adhered):.2g}%"
                 if parcels_adhered else "no parcel adhered")
        if "error" in measured:
            unit = next((a.split("=", 1)[1] for a in pb["reading"] if a.startswith("fluid.flow_rate_unit=")), None)
            at = "" if unit == S["fluid"]["flow_rate_unit"] else f" at the {unit} reading, not this run's rate"
            rows.append(("parcels", f"{W:g} crystals each", measured["error"],
                         f"adhered mass and mass per region against parcels of {pb['reference_weight']:g} over "
                         f"{measured['window_s']:.3g} s ({measured['completed']} seeds each{at}); below the resolution "
                         f"{100 * measured['resolution']:.2g}% it is not told from the seeds' scatter" + tail, VALVE_PARCELS))
        else:
            weights = ", ".join(k for k, v in summary.items() if "error" in v)
            rows.append(("parcels", f"{W:g} crystals each", None,
                         "not measured at this weight" + (f" ({VALVE_PARCELS} measured {weights})" if weights else "")
                         + f"; {noise}" + tail, VALVE_PARCELS if weights else "-"))
    return [dict(acceleration=a, setting=s, error=e, what=w, source=src) for a, s, e, w, src in rows]

