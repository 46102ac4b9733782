"""DTB report: fit of the pressure drop to f(t) = A t^(B t), extrapolation to the lab time,
plots (pressure, adhered mass, hotspots along the coil) and report.md, from a run folder.
    /usr/bin/python3 postproc/dtb_report.py runs/dtb_case_I_default"""
import os

import numpy as np

from scaledem import REPO
from scaledem.analysis import acceleration_error, landing, mass_budget, study_run
from scaledem.analysis.fit import fit_power_time, power_time
from scaledem.foamio.foam_fields import read_csv, region_names
from scaledem.study import scene_file


def load_run(folder):
    return study_run.load_run(folder, "dtb_report", "make dtb")


def clean_dp(S, run):
    """Laminar curved-pipe pressure drop of the simulated coil: Poiseuille x White (1929)."""
    from scaledem.geometry import coil
    D, mu = S["geometry"]["coil"]["inner_diameter"], S["fluid"]["mu"]
    return 32 * mu * run["mean_velocity"] / D ** 2 * run["scale"]["length"] * coil.white_factor(run["dean_number"])


def calibrated_text(res):
    """The scene entries a calibration set (inputs tuned to the seed's fit, not results), or, for a
    scene without any, that its growth is not a prediction."""
    if not res["calibrated"]:
        return ("\n**Not calibrated**: the seed gives no contact parameters for the DTB (SPEC.md §3); this scene's are "
                "its starting values, and no `make dtb-calibrate` has met the seed's B (README, Calibration), so the "
                "growth below is the model's at those values, not a prediction of the lab's.\n")
    rows = "\n".join(f"- `{k}`: {n}" for k, n in res["calibrated"].items())
    return f"\nCalibrated scene entries (tuned to the seed's fit: a calibration, not a result):\n{rows}\n"


def analyse(folder):
    run, series, regions = load_run(folder)
    S = run["scene_data"]   # the validated scene the run used (the file may have changed since)
    seed = S["seed_fit"]
    # the solver's dp at every fluid step (series.csv samples it at output_dt)
    pd = read_csv(os.path.join(folder, "case", "postProcessing", "pressureDrop.csv"))
    t, dp = pd["time"], pd["dp_Pa"]
    fit = fit_power_time(t, dp)
    # lab-time reading: the deposit clock t_dep = M k t (morphological factor M: each capture adds M
    # crystals; injection factor k: deposition is rate-limited, so k times the crystals run k times faster)
    R = dict(scene_file.SCALE_DEFAULTS, **run["scale"])
    t_dep = scene_file.deposit_time(R, t)
    k = float(t_dep[-1] / t[-1])   # deposit time over flow time at the end
    fit_lab = fit_power_time(t_dep, dp)
    T = seed["t_extrapolate"]
    # A t^(B t) turns at t = 1/e (ln t < 0 below 1 s): a span much shorter than a second does not
    # identify B for lab times, so no extrapolation is claimed from it
    span_lab = float(t_dep[-1])
    extrapolable = span_lab >= 1.0
    g = S["geometry"]["coil"]
    full_clean = clean_dp(S, run) * g["length"] / run["scale"]["length"]
    res = dict(
        title=run["title"], folder=folder, scale=run["scale_name"], t_end=float(t[-1]), fit=fit, fit_lab_time=fit_lab,
        clean_dp_Pa=float(dp[0]), final_dp_Pa=float(dp[-1]), rise_percent=float(100 * (dp[-1] / dp[0] - 1)),
        lab_time_span_s=span_lab, extrapolable=extrapolable, deposit_clock=k, run_scale=R,
        extrapolated_relative_rise=float(power_time(T, 1.0, fit_lab["B"])),
        full_coil_clean_dp_correlation_Pa=float(full_clean), full_coil_length_m=g["length"],
        seed_relative_rise=float(power_time(T, 1.0, seed["B"])), t_extrapolate=T, seed=seed,
        adhered_mass_kg=float(series["adhered_mass_kg"][-1]), injected_mass_kg=float(series["injected_mass_kg"][-1]),
        ledger_error_kg=float(abs(series["injected_mass_kg"][-1] + series.get("added_mass_kg", [0.0])[-1]
                                  - series["present_mass_kg"][-1]
                                  - series["removed_mass_kg"][-1] - series["lost_mass_kg"][-1]
                                  - (series["archived_mass_kg"][-1] if "archived_mass_kg" in series else 0.0))),
        rungs=rungs_text_rows(run), calibrated=S.get("calibrated", {}), accelerations=run["accelerations"],
        simulated_length_fraction=run["simulated_length_fraction"], dem_dt=run["dem_dt"], dem_dt_crit=run["dem_dt_crit"],
        dean_number=run["dean_number"], wall_seconds=study_run.wall_seconds(series), clean_dp_correlation_Pa=clean_dp(S, run),
        injection_deferred=int(run.get("injection_deferred", 0)), entrance_length_m=float(run.get("entrance_length_m", 0.0)),
        entrance_wall_m=float(run.get("entrance_wall_m", 0.0)))
    mass_fit = np.polyfit(series["t"], series["adhered_mass_kg"], 1)
    res["adhered_mass_rate_kg_s"] = float(mass_fit[0])
    res["adhered_mass_fit"] = [float(x) for x in mass_fit]
    names = [n for n in region_names(regions) if n != "unassigned"]
    res["regions_final_kg"] = {n: float(regions[n][-1]) for n in names}
    res["budget"] = mass_budget.budget(run, series, regions, rise=(res["seed_relative_rise"], T)) \
        if "region_area_m2" in run else None   # runs before the budget's run.json entries have none
    res["landing"] = landing_of(S, run, folder)
    res["physics"] = dict(forces=S["forces"], mu_r=S["contact"].get("mu_r", 0.0),
                          contact_model=run.get("contact_model", "full"), capture=run.get("capture", {}))
    return res, t, dp, series, regions, names


def rungs_text_rows(run):
    """The ladder rungs the run used with their measured error (bench/acceleration_ladder.json)."""
    used = acceleration_error.rungs_used(run)
    repo = REPO
    err = acceleration_error.ladder_errors(used, os.path.join(repo, acceleration_error.LADDER))
    rows = [dict(rung=r, setting=s, error=err[r][0], how=err[r][1]) for r, s in used]
    both = acceleration_error.combination_error(used, os.path.join(repo, acceleration_error.LADDER))
    if len(used) > 1:   # errors of rungs measured one at a time do not bound their combination
        rows.append(dict(rung="all of the above together", setting="", error=both and both[0],
                         how=both[1] if both else "this combination was not measured by the ladder"))
    return rows


def landing_of(S, run, folder):
    """Capture positions along and around the simulated coil (scaledem/analysis/landing.py)."""
    from scaledem.geometry import coil
    from scaledem.study.scene_file import flow_rate
    g = S["geometry"]["coil"]
    tube = coil.coil(g, flow_rate(S), run["scale"]["length"])
    return landing.landing(tube, folder, S["crystals"]["rho"], first_bin=g["cell_length"])


def physics_text(ph):
    """The near-wall models this run used (scene [forces]) and what the model leaves out."""
    f = ph["forces"]
    used = [f"drag {f['drag']} with voidage {f['voidage']}",
            f"fluid velocity at a crystal: {f.get('fluid_velocity', 'cell')}",
            f"wall correction of the drag: {f.get('wall_correction', 'none')}"
            + (f" (floor at a gap of {f.get('wall_min_gap')} a)" if f.get("wall_correction", "none") != "none" else "")]
    used += [m for m in ("pressureGradient", "virtualMass", "SaffmanMeiLift", "rotationalDrag") if f.get(m)]
    if ph.get("contact_model", "full") == "capture":
        c = ph["capture"]
        m = c.get("validity", {}).get("measured", {})
        margins = ", ".join(f"{k} {m[k]:.3g}" for k in ("energy", "force", "moment") if k in m)
        contact = (f"Contact model: **capture** (no springs; yade_plugin/Capture.hpp), rolling friction mu_r = "
                   f"{ph['mu_r']}. {c.get('captured', 0)} crystals captured in {c.get('capture_events', 0)} events "
                   f"(sizes {c.get('captured_sizes', {})}), {c.get('joins', 0)} joins in flight; validity margins "
                   f"measured (scaledem/study/capture_validity.py): {margins}.\n\n"
                   "Limits of the capture model: no detachment at all (the seed's auto-cleaning cannot appear, "
                   "and a deposit never moves again); no post-capture travel (the full law's, 3 um median, is "
                   "neglected); no rebound (valid only while the energy margin holds); agglomerates in flight "
                   "are rigid, do not spin and do not break; their drag is the sum of the members' (shielding "
                   "neglected); crystals in flight never collide without joining (no springs).")
    else:
        contact = (f"Contact: full law, rolling friction mu_r = {ph['mu_r']}. Detachment by the flow (the seed's "
                   "auto-cleaning) is in the model but does not happen here: the adhesion is about 1000 times the "
                   "drag on a crystal at the wall.")
    return f"""
## Physics of this run, and what is not modelled

Fluid forces on a crystal: {'; '.join(used)}. {contact}

Not modelled: lift induced by the
wall itself (Saffman-Mei is the unbounded shear lift), lubrication closer than the wall
correction's floor, crystal growth and nucleation at the wall (crystals arrive formed), and the
crystals' shape (spheres).
"""


def landing_text(res):
    L = res.get("landing")
    if not L:
        return "\n(no landing positions: the run folder has no checkpoint with capture positions)\n"
    rows = "\n".join(f"| {1e3 * b['s0_m']:.3g}-{1e3 * b['s1_m']:.3g} | {1e9 * b['inner_kg']:.4g} | {1e9 * b['outer_kg']:.4g} |"
                     for b in L["bins"])
    return f"""
## Where crystals land (scaledem/analysis/landing.py; capture positions, `landing.png`)

{L['n']} crystals, {1e9 * L['mass_kg']:.4g} ug: half of the mass lands within {1e3 * L['s_median_m']:.3g} mm of the
inlet, 90% within {1e3 * L['s_p90_m']:.3g} mm; {100 * L['outer_fraction']:.0f}% on the outer half of the section
(the seed: mostly the outer side, from the centrifugal force).

| arc length [mm] | inner half [ug] | outer half [ug] |
|---|---|---|
{rows}
"""


def plots(res, t, dp, series, regions, names, folder):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    f, k, seed = res["fit"], res["deposit_clock"], res["seed"]
    fig, ax = plt.subplots(1, 2, figsize=(11, 4))
    ax[0].plot(t, dp, ".", ms=2, label="simulated")
    ax[0].plot(t, power_time(t, f["A"], f["B"]), "-", label=f"fit A={f['A']:.4g}, B={f['B']:.3g}, R²={f['R2']:.2f}")
    ax[0].set(xlabel="simulated time [s]", ylabel="pressure drop [Pa]", title=res["title"])
    ax[0].legend(fontsize=8)
    tl = np.linspace(1e-3, res["t_extrapolate"], 400)
    fl = res["fit_lab_time"]
    if res["extrapolable"]:
        ax[1].plot(tl, power_time(tl, 1.0, fl["B"]), label=f"ours, lab time = {k:g} x simulated (B={fl['B']:.3g})")
    else:
        ax[1].plot(scene_file.deposit_time(res["run_scale"], t), dp / res["clean_dp_Pa"], ".", ms=2, label=f"ours (lab time = {k:g} x simulated at the end; too short to extrapolate)")
    ax[1].plot(tl, power_time(tl, 1.0, seed["B"]), "--", label=f"seed fit (B={seed['B']:.3g})")
    ax[1].set(xlabel="lab time [s]", ylabel="dp / dp(clean)", title=f"extrapolation to {res['t_extrapolate']:g} s")
    ax[1].legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(os.path.join(folder, "pressure.png"), dpi=120)
    fig, ax = plt.subplots(figsize=(5.5, 4))
    ts = series["t"]
    ax.plot(ts, 1e9 * series["adhered_mass_kg"], label="adhered")
    ax.plot(ts, 1e9 * series["injected_mass_kg"], "--", label="injected")
    fit_m = res["adhered_mass_fit"]
    ax.plot(ts, 1e9 * np.polyval(fit_m, ts), ":", label=f"linear fit {1e9 * fit_m[0]:.3g} ug/s")
    ax.set(xlabel="simulated time [s]", ylabel="mass [ug]", title="adhered crystal mass")
    ax.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(os.path.join(folder, "adhered_mass.png"), dpi=120)
    seg = sorted({n.split("_")[0] for n in names})
    inner = [regions.get(f"{s}_inner", np.zeros(1))[-1] * 1e9 for s in seg]
    outer = [regions.get(f"{s}_outer", np.zeros(1))[-1] * 1e9 for s in seg]
    fig, ax = plt.subplots(figsize=(6.5, 4))
    x = np.arange(len(seg))
    ax.bar(x - 0.2, inner, 0.4, label="inner side (towards the coil axis)")
    ax.bar(x + 0.2, outer, 0.4, label="outer side")
    ax.set(xticks=x, xticklabels=seg, xlabel="arc-length segment (inlet first)", ylabel="adhered mass [ug]",
           title="fouling hotspots along the coil")
    ax.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(os.path.join(folder, "hotspots.png"), dpi=120)
    if res.get("landing"):
        landing.plot(res["landing"], os.path.join(folder, "landing.png"), f"{res['title']}: where crystals land")


def budget_text(res):
    b = res.get("budget")
    if not b:
        return "\n(no mass budget: run.json predates it)\n"
    ref = b["implied_by_reference"]
    rows = "\n".join(f"| {n} | {1e9 * r['mass_kg']:.4g} | {1e6 * r['area_m2']:.4g} | {1e6 * r['mean_thickness_m']:.3g} |"
                     for n, r in b["regions"].items())
    return f"""
## Mass budget (scaledem/analysis/mass_budget.py; deposit packing {b['packing_assumed']} assumed)

| | value |
|---|---|
| injected solids / simulated tube volume | {b['injected_solid_volume_over_tube_volume']:.3g} (suspension solid fraction {b['injected_solid_volume_fraction']:.3g}) |
| captured fraction (adhered / injected) | {b['captured_fraction']:.3g} |
| deposit volume, mean layer over the wall | {1e18 * b['deposit_volume_m3']:.4g} um3, {1e9 * b['mean_thickness_m']:.3g} nm |
| dp rise of this run / what the deposit explains as a uniform narrowing | x{b['dp_ratio']:.4g} / x{b['narrowing_dp_ratio']:.6g} (a layer of {1e6 * b['layer_for_this_rise_m']:.3g} um would explain the rise) |
| part of the rise that narrowing explains | {100 * (b['narrowing_dp_ratio'] - 1) / max(b['dp_ratio'] - 1, 1e-300):.3g}% (the rest: the drag closure on deposit crystals in the wall cells, issue 11) |
| the seed's x{ref['dp_ratio']:.4g} at {ref['time_s']:g} s as narrowing of the full coil | layer {1e6 * ref['layer_m']:.3g} um ({ref['layer_over_d']:.2g} d), {1e9 * ref['deposit_mass_kg']:.4g} ug of {1e9 * ref['injected_mass_kg']:.4g} ug supplied: capture {ref['captured_fraction']:.3g} |
| transit time: simulated length / full coil | {1e3 * b['transit_time_simulated_s']:.3g} ms / {1e3 * b['transit_time_full_s']:.3g} ms (run = {b['simulated_over_transit']:.3g} transits) |

| region | deposit [ug] | wall area [mm2] | mean layer [um] |
|---|---|---|---|
{rows}
"""


def pct(x):
    return "not measured" if x is None else f"{100 * x:.0f}%"


def report(res, folder):
    f, fl, seed = res["fit"], res["fit_lab_time"], res["seed"]
    S_len = res["full_coil_length_m"]
    ext = (f"{res['extrapolated_relative_rise']:.4g}" if res["extrapolable"] else
           f"{res['extrapolated_relative_rise']:.3g} formally, not meaningful: the run spans "
           f"{res['lab_time_span_s']:.3g} s of lab time, below the t = 1/e turn of t^(B t), so B is not "
           "the seed's growth exponent (use a larger scale)")
    acc = "\n".join(f"| {k} | {v} |" for k, v in res["accelerations"].items())
    rungs = "\n".join(f"| {r['rung']} | {r['setting']} | {pct(r['error'])} | {r['how']} |"
                      for r in res["rungs"]) or "| none (the direct reference) | | 0 | |"
    reg = res["regions_final_kg"]
    inner = sum(v for n, v in reg.items() if n.endswith("inner"))
    outer = sum(v for n, v in reg.items() if n.endswith("outer"))
    text = f"""# {res['title']}: Dynamic Tube Blocking run ({res['scale']} scale)

Run folder `{folder}`; simulated {res['t_end']:.4g} s in {res['wall_seconds']:.0f} s of wall time.
Dean number {res['dean_number']:.0f}; DEM step {res['dem_dt']:.3g} s (critical {res['dem_dt_crit']:.3g} s).
{calibrated_text(res)}
## Accelerations used (each changes the physics by the factor given)

| acceleration | factor |
|---|---|
{acc}

Rungs of the acceleration ladder this run used, with the error the ladder measured
(`bench/acceleration_ladder.json`: largest relative difference over adhered mass, mass per region
and dp rise against the direct reference, 3 seeds):

| rung | setting | error | measured |
|---|---|---|---|
{rungs}

## Pressure drop

| | value |
|---|---|
| clean coil dp (first fluid step, after the particle-free precursor) | {res['clean_dp_Pa']:.4g} Pa (developed curved-pipe flow, Poiseuille x White 1929: {res['clean_dp_correlation_Pa']:.4g} Pa; a short coil is mostly entrance length) |
| final dp | {res['final_dp_Pa']:.4g} Pa ({res['rise_percent']:+.2f}%) |
| fit f(t) = A t^(B t), simulated time | A = {f['A']:.5g} Pa, B = {f['B']:.4g} 1/s, R² = {f['R2']:.3f} |
| fit in lab time (t_dep = t x morphological factor x injection factor) | A = {fl['A']:.5g} Pa, B = {fl['B']:.4g}, R² = {fl['R2']:.3f} |
| seed fit | A = {seed['A']:g} Pa, B = {seed['B']:g} (R² 0.97, on {seed['t_fit']:g} s) |
| extrapolated dp/dp_clean at {res['t_extrapolate']:g} s | ours {ext}, seed {res['seed_relative_rise']:.4g} |
| clean dp of the full {S_len:g} m coil (Poiseuille x White) | {res['full_coil_clean_dp_correlation_Pa']:.5g} Pa, seed A = {seed['A']:g} Pa ({100 * (res['full_coil_clean_dp_correlation_Pa'] / seed['A'] - 1):+.1f}%) |

The seed fits the full coil over {seed['t_fit']:g} s of simulated time; this run covers a
{res['simulated_length_fraction']:.3g} fraction of the coil for
{res['t_end']:.3g} s (lab-time reading {res['lab_time_span_s']:.3g} s), so its numbers check the
method (clean dp, deposit build-up, ledger, fit machinery), not the seed's 350 s value. Plots: `pressure.png` (data, fit, extrapolation beside the
seed's curve), `adhered_mass.png`, `hotspots.png`, `landing.png`.

## Deposits

| | value |
|---|---|
| injected mass | {1e9 * res['injected_mass_kg']:.4g} ug |
| adhered mass at the end | {1e9 * res['adhered_mass_kg']:.4g} ug |
| adhered mass rate (linear fit) | {1e9 * res['adhered_mass_rate_kg_s']:.4g} ug/s |
| inner / outer side of the coil | {1e9 * inner:.4g} / {1e9 * outer:.4g} ug |
| ledger: injected - present - removed - lost | {res['ledger_error_kg']:.3g} kg |
| insertions deferred for lack of room in the injection slab (the crystal rate fell short when > 0) | {res['injection_deferred']} |
| entrance: no captures / non-adhesive wall | {1e3 * res['entrance_length_m']:.3g} / {1e3 * res['entrance_wall_m']:.3g} mm |
{budget_text(res)}{landing_text(res)}{physics_text(res['physics'])}"""
    study_run.write_report(folder, text, res)


def main(argv):
    """The report of the run folder argv[0] (postproc/dtb_report.py)."""
    if len(argv) != 1:
        raise SystemExit(__doc__)
    folder = os.path.abspath(argv[0])
    res, t, dp, series, regions, names = analyse(folder)
    plots(res, t, dp, series, regions, names, folder)
    report(res, folder)
    print(f"dtb_report: {folder}/report.md (dp {res['clean_dp_Pa']:.4g} -> {res['final_dp_Pa']:.4g} Pa, "
          f"fit B = {res['fit']['B']:.4g}, R2 = {res['fit']['R2']:.3f})")
