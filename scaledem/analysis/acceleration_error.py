"""The error of an acceleration, defined once (issue 14): the largest relative difference over
{adhered mass, mass per wall region, dp rise} between the accelerated runs and the direct
reference at the same deposit time t_dep, on the window both reach. Quantities are the means over
seeds; a difference counts only where the reference's signal exceeds SIGNAL_OVER_SPREAD times its
seed spread (standard deviation over seeds), and the result says which did not count."""

import numpy as np

from scaledem.analysis import records
from scaledem.foamio.foam_fields import region_names

SIGNAL_OVER_SPREAD = 5.0


def interval_mean_dp(t_out, pressure_drop):
    """dp averaged over each output interval (0 to t_out[0], t_out[0] to t_out[1], ...) from the
    solver's every-step record (postProcessing/pressureDrop.csv as read_csv gives it): crystals'
    impacts make the instantaneous dp of a step swing by tens of Pa, and its value at an output step
    depends on the fluid step."""
    t, dp = pressure_drop["time"], pressure_drop["dp_Pa"]
    edges = np.concatenate([[0.0], t_out])
    return [float(np.mean(dp[(t > a + 1e-12) & (t <= b + 1e-12)])) for a, b in zip(edges[:-1], edges[1:])]


def quantities(series, regions):
    """t_dep and {name: values} of one run (series.csv and regions.csv as read_csv gives them; dp
    from "dp_avg_Pa" where given: the mean over each output interval)."""
    dp = series["dp_avg_Pa"] if "dp_avg_Pa" in series else series["dp_Pa"]
    q = {"adhered mass": series["adhered_mass_kg"], "dp rise": dp - dp[0]}
    for n in region_names(regions):
        if n != "unassigned":
            q["mass " + n] = regions[n]
    return series["t_dep"], q


def error(reference, runs, n_points=10, t_from=0.0, skip=(), quantum=None):
    """reference, runs: lists over seeds of (series, regions). Compared at n_points deposit times
    evenly over the window both reach (after t_from, if given: where the runs differ); skip: names
    of quantities left out (e.g. "dp rise", for the masses alone). Returns {error, where,
    window_s, counted, not_counted, resolution}: resolution is, where the error is largest, two
    standard errors of the difference of the two seed means over the reference's mean (an error
    below it is not distinguished from the seeds' scatter). quantum: one crystal's mass [kg], if
    given: a mass's spread is then at least its counting noise, quantum sqrt(mass / quantum) (two
    seeds that each put one crystal in a region agree exactly, and their spread of 0 would count
    any difference there)."""
    if len(reference) < 2:
        raise ValueError("acceleration_error: the reference needs at least 2 seeds (its spread decides what counts)")
    ref = [quantities(*r) for r in reference]
    acc = [quantities(*r) for r in runs]
    t_end = min(min(t[-1] for t, _ in ref), min(t[-1] for t, _ in acc))
    t0 = t_from if t_from > 0 else t_end / n_points
    ts = np.linspace(t0, t_end, n_points)
    worst, where, counted, not_counted, resolution = 0.0, None, [], [], None
    for name in (n for n in ref[0][1] if n not in skip):
        R = np.array([np.interp(ts, t, q[name]) for t, q in ref])
        A = np.array([np.interp(ts, t, q.get(name, np.zeros_like(t))) for t, q in acc])
        mean, spread = R.mean(axis=0), R.std(axis=0, ddof=1)
        if quantum and name != "dp rise":
            spread = np.maximum(spread, quantum * np.sqrt(np.maximum(np.abs(mean) / quantum, 1.0)))
        ok = np.abs(mean) > SIGNAL_OVER_SPREAD * spread
        (counted if ok.any() else not_counted).append(name)
        if not ok.any():
            continue
        rel = np.abs(A.mean(axis=0)[ok] - mean[ok]) / np.abs(mean[ok])
        k = int(np.argmax(rel))
        if rel[k] > worst:
            worst, where = float(rel[k]), dict(quantity=name, t_dep_s=float(ts[ok][k]))
            sd_a = A.std(axis=0, ddof=1)[ok][k] if len(acc) > 1 else 0.0
            resolution = float(2 * np.sqrt(spread[ok][k] ** 2 / len(ref) + sd_a ** 2 / len(acc)) / abs(mean[ok][k]))
    return dict(error=worst, where=where, window_s=float(t_end), counted=counted, not_counted=not_counted,
                resolution=resolution)


# The measured ladder (bench/acceleration_ladder.py): a study report lists the rungs its run used
# with their error from here.
LADDER = records.LADDER.path


def rungs_used(run):
    """The ladder rungs a run used, [(rung, setting)], from its run.json (dict). Rung names are the
    ladder's; a setting the ladder did not measure keeps its own name."""
    S, R = run["scene_data"], dict(dict(morph=1.0, morph_spinup=0.0), **run["scale"])   # runs before issue 14: M 1
    out = []
    if run["contact_model"] == "full":
        k = R["soften"]
        if k != 1:
            both = (k, R["injection"]) == (10, 5)   # make dtb's default scale, measured as one rung
            out.append(("soften 4" if k == 4 else "soften 10 + injection 5" if both else f"soften {k:g}",
                        f"E / {k:g}" + (", crystal rate x 5" if both else "")))
    else:
        out.append(("capture", "capture events"))
    if S["deposit"]["model"] == "wallLayer":
        out.append(("deposits out", "wall layer"))
    if run["numerics"]["flow_hold"] > 0:
        out.append(("held flow" if run["numerics"]["flow_hold"] == 0.01 else
                    f"held flow {run['numerics']['flow_hold']:g}", f"flow_hold {run['numerics']['flow_hold']:g}"))
    if S["forces"]["drag_coupling"] == "relaxed":
        out.append(("relaxed drag", f"exchange every {run['fluid_dt']:g} s"))
    if R["morph"] > 1:
        out.append((f"M {R['morph']:g}", f"morph {R['morph']:g} after {R['morph_spinup']:g} s"))
    if R["injection"] != 1 and not (run["contact_model"] == "full" and (R["soften"], R["injection"]) == (10, 5)):
        out.append((f"injection {R['injection']:g}", f"crystal rate x {R['injection']:g}"))
    return out


def _ladder(path):
    """The ladder JSON's summary, or None if it was not measured here."""
    rec = records.read(records.Declared(path, records.LADDER.keys))
    return None if rec is None else rec.get("summary", {})


def ladder_errors(rungs, path):
    """{rung: (error, how)} for the rungs of rungs_used, from the ladder JSON at path (error None:
    not measured). The short window's error is against the direct reference; the long window's
    is bounded by its error against "deposits out" plus that rung's own."""
    summary = _ladder(path)
    if summary is None:
        return {r: (None, f"not measured ({path} missing)") for r, _ in rungs}
    short, long = (summary.get(w, {}).get("rungs", {}) for w in ("short", "long"))
    out = {}
    for r, _ in rungs:
        if "error_bound_vs_direct" in long.get(r, {}):
            out[r] = (long[r]["error_bound_vs_direct"], f"bound vs the direct reference, {1e3 * summary['long']['t_dep']:g} ms")
        elif "error" in short.get(r, {}):
            out[r] = (short[r]["error"], f"vs the direct reference, {1e3 * summary['short']['t_dep']:g} ms")
        else:
            out[r] = (None, "not measured by the ladder")
    return out


def combination_error(rungs, path):
    """(error, how) of the ladder row that combines exactly the rungs of rungs_used (the long
    window's bound first), or None if the ladder did not measure that combination."""
    summary = _ladder(path)
    if summary is None:
        return None
    names = sorted(r for r, _ in rungs)
    for window, key in (("long", "error_bound_vs_direct"), ("short", "error")):
        for name, row in summary.get(window, {}).get("rungs", {}).items():
            if sorted(row.get("parts", [None])) == names and row.get(key) is not None:
                return row[key], f"ladder row '{name}', {window} window ({1e3 * summary[window]['t_dep']:g} ms)"
    return None


def _pct(row, key="error"):
    if key not in row:
        return "-"
    if not row.get("counted", True):
        return "not resolved"
    if row[key] is None:
        return "-"
    res = row.get("error_resolution") if key == "error" else None
    return f"{100 * row[key]:.0f}%" + (f" (+-{100 * res:.0f}%)" if res is not None else "")


def ladder_table(summary):
    """The ladder as a markdown table (docs/speed-and-accuracy.md; bench/acceleration_ladder.py
    prints it): one row per rung and window."""
    lines = ["| window | rung | wall s per s of t_dep (after the spin-up) | speed-up vs its reference | error vs its reference "
             "(+- resolution) | masses alone | error bound vs direct | quantities counted |", "|---|---|---|---|---|---|---|---|"]
    for window, W in summary.items():
        for name, row in W["rungs"].items():
            w, wa, sp = row["wall_s_per_s_t_dep"], row["wall_s_per_s_t_dep_after_spinup"], row.get("speedup")
            spd = "reference" if sp is None else f"{sp['median']:.2f} ({sp['min']:.2f}-{sp['max']:.2f})"
            cnt = "-" if "counted" not in row else f"{len(row['counted'])} of {len(row['counted']) + len(row['not_counted'])}"
            lines.append(f"| {window} {W['t_dep'] * 1e3:g} ms | {name} | {w['median']:.3g} ({wa['median']:.3g}) | {spd} | "
                         f"{_pct(row)} | {_pct(row, 'error_masses')} | "
                         f"{_pct(row, 'error_bound_vs_direct') if window == 'long' else _pct(row)} | {cnt} |")
    return "\n".join(lines)
