"""SSV report: adhered mass per wall region over time, capture efficiency, pressure drop with its
clean baseline and the hydrostatic head apart, linear fits A t + B extrapolated to 2 h beside the
seed and the experiment, where deposits sit (a picture and a VTK file of the wall facets), from
a run folder of yade_scripts/ssv.py. Masses are of the whole valve (a sector's times 360/sector).
    /usr/bin/python3 postproc/ssv_report.py runs/ssv_default"""
import os

import numpy as np

from scaledem.analysis import actuation, study_run
from scaledem.analysis.ssv_accelerations import valve_rungs
from scaledem.foamio.foam_fields import read_csv, region_names
from scaledem.geometry.triangles import triangle_areas
from scaledem.physics import relaxation_time, settling_velocity
from scaledem.study.scene_file import crystal_mass

# the outflow of crystals counts as steady when, over the last STEADY_WINDOW of the run, the mass
# leaving is within STEADY_TOL of the mass entering less the mass adhering (a mass balance)
STEADY_WINDOW, STEADY_TOL = 0.2, 0.2


def linear_fit(t, y):
    """y = A t + B by least squares: A, B, R^2 and the standard errors of A and B (scipy)."""
    from scipy import stats
    if len(t) < 3 or np.ptp(t) == 0:
        return None
    r = stats.linregress(t, y)
    return dict(A=float(r.slope), B=float(r.intercept), R2=float(r.rvalue ** 2), A_stderr=float(r.stderr),
                B_stderr=float(r.intercept_stderr), n=int(len(t)))


def extrapolate(fit, t):
    """The fit at t with a 95% band from the standard errors of A and B (taken as independent)."""
    if fit is None:
        return None
    v = fit["A"] * t + fit["B"]
    half = 1.96 * np.hypot(fit["A_stderr"] * t, fit["B_stderr"])
    return dict(value=float(v), low=float(v - half), high=float(v + half))


def clean_baseline(folder, series):
    """The clean valve's dp: the end of the particle-free precursor (case/precursor_pressureDrop.csv),
    and the run's first row as a check."""
    path = os.path.join(folder, "case", "precursor_pressureDrop.csv")
    pre = read_csv(path)["dp_Pa"] if os.path.exists(path) else None
    end = float(pre[-1]) if pre is not None else float(series["dp_Pa"][0])
    # how far from steady the precursor ended: the dp change over its last 10% of steps
    tail = pre[int(0.9 * len(pre)):] if pre is not None and len(pre) >= 10 else None
    return dict(dp_Pa=end, first_row_dp_Pa=float(series["dp_Pa"][0]), source="precursor" if pre is not None else "first row",
                precursor_last_tenth_spread=float(np.ptp(tail) / max(abs(end), 1e-300)) if tail is not None else None)


def deposit_on_facets(folder, factor, rho):
    """Adhered mass per wall facet [kg] (the nearest facet to each deposit crystal of the last
    checkpoint, times `factor`: parcel weight x 360/sector), with the facets (walls.npz)."""
    from scipy.spatial import cKDTree
    w = np.load(os.path.join(folder, "walls.npz"))
    tris = w["triangles"]
    ck = np.load(os.path.join(folder, "checkpoint.npz"))
    pos, mass = ck["archived_pos"].reshape(-1, 3), ck["archived_mass"]
    # deposit crystals still YADE bodies (not held): the static ones
    static = ck["static"]
    if len(static):
        r = ck["radius"][static]
        pos = np.vstack([pos, ck["pos"][static]])
        mass = np.concatenate([mass, rho * 4 / 3 * np.pi * r ** 3])
    on = np.zeros(len(tris))
    if len(pos):
        _, k = cKDTree(tris.mean(axis=1)).query(pos)
        np.add.at(on, k, mass)
    area = triangle_areas(tris)
    return tris, w["region"], [str(n) for n in w["regions"]], on * factor, area, pos


def wall_approach(folder, S):
    """Crystals in flight at the end: their surface gap to the nearest wall facet (exact distance to
    the 16 facets nearest by centroid), against the capture distance (the wall range): how close
    the flow brings crystals to walls."""
    from scipy.spatial import cKDTree
    from scaledem.geometry.triangles import triangle_distance
    ck = np.load(os.path.join(folder, "checkpoint.npz"))
    fly = np.setdiff1d(np.arange(len(ck["pos"])), ck["static"])
    pos, rad = ck["pos"][fly], ck["radius"][fly]
    tris = np.load(os.path.join(folder, "walls.npz"))["triangles"]
    if not len(pos):
        return None
    _, near = cKDTree(tris.mean(axis=1)).query(pos, k=min(16, len(tris)))
    gap = np.array([triangle_distance(p[None], tris[nb]).min() for p, nb in zip(pos, near)]) - rad
    rng = S["contact"]["range_pw"]
    return dict(in_flight=int(len(pos)), smallest_gap_m=float(gap.min()), median_gap_m=float(np.median(gap)),
                within_2_ranges=int((gap < 2 * rng).sum()), capture_range_m=rng)


def near_seams(pos, sector_deg, reach):
    """How many deposit crystals sit within `reach` of a seam (theta = 0 or the sector angle, at
    their radius): those that CaptureEngine (its `seams`) holds as rotated images beyond the other
    seam too, so crystals there are captured on them."""
    if not len(pos) or sector_deg >= 360:
        return dict(count=0, of=int(len(pos)), reach_m=reach)
    r = np.hypot(pos[:, 0], pos[:, 1])
    th = np.arctan2(pos[:, 1], pos[:, 0])
    gap = r * np.minimum(np.abs(th), np.abs(np.radians(sector_deg) - th))
    return dict(count=int((gap < reach).sum()), of=int(len(pos)), reach_m=reach)


def analyse(folder):
    run, series, regions = study_run.load_run(folder, "ssv_report", "make ssv")
    S, whole, W = run["scene_data"], 1.0 / run["share_of_scene"], run["parcel_weight"]
    seed = S["seed_results"]
    t, td = series["t"], series["t_dep"]
    names = region_names(regions)
    inj, adh, rem = (whole * series[k] for k in ("injected_mass_kg", "adhered_mass_kg", "removed_mass_kg"))
    # deposit crystals out of the DEM (a held or wall-layer deposit) are archived, not present
    ledger = whole * (series["injected_mass_kg"] + series["added_mass_kg"] - series["present_mass_kg"]
                      - series["removed_mass_kg"] - series["lost_mass_kg"] - series["archived_mass_kg"])
    # capture efficiency adhered / (adhered + exited), once the outflow is steady
    k0 = int((1 - STEADY_WINDOW) * (len(t) - 1))
    d_in, d_adh, d_out = inj[-1] - inj[k0], adh[-1] - adh[k0], rem[-1] - rem[k0]
    steady = d_out > 0 and abs(d_out - (d_in - d_adh)) <= STEADY_TOL * max(d_in - d_adh, 1e-300)
    eff = dict(steady_outflow=bool(steady), adhered_over_injected=float(adh[-1] / inj[-1]) if inj[-1] > 0 else None,
               window_s=[float(t[k0]), float(t[-1])], mass_in_kg=float(d_in), mass_adhered_kg=float(d_adh),
               mass_out_kg=float(d_out))
    if steady:
        eff["capture_efficiency"] = float(d_adh / (d_adh + d_out))
    clean = clean_baseline(folder, series)
    # the clean loss in port velocity heads (whole valve's ports: the sector's velocity is the same)
    v_port = run["valve"]["mean_velocity_m_s"]["ports"]
    clean["K_ports"] = float(clean["dp_Pa"] / (0.5 * S["fluid"]["rho"] * v_port ** 2))
    # the bore collects the ports' radial jets: its static pressure falls by rho V_bore^2 (momentum)
    clean["K_collector"] = float(2 * (run["valve"]["mean_velocity_m_s"]["bore"] / v_port) ** 2)
    rise = series["dp_Pa"] - clean["dp_Pa"]
    T = seed["t_extrapolate"]
    # a held flow that the deposit never made solve again repeats dp to the digit: nothing to fit
    dp_constant = bool(np.ptp(series["dp_Pa"]) == 0)
    fit_m, fit_dp = linear_fit(td, adh), None if dp_constant else linear_fit(td, rise)
    res = dict(
        title=S["title"], crystal_density=S["crystals"]["rho"], range_pw_m=S["contact"]["range_pw"], t_end=float(t[-1]), t_dep_end=float(td[-1]), parcel_weight=W, sector_deg=run["sector_deg"],
        mesh_factor=run["mesh_factor"], cells=run["cells"], wall_seconds=study_run.wall_seconds(series), wall_seconds_last_segment=run["wall_seconds_this_run"],
        flow_model=S["flow"]["model"], dispersion=S["flow"].get("dispersion", "none"), flow_rate=S["fluid"]["flow_rate"], flow_rate_unit=S["fluid"]["flow_rate_unit"],
        valve=run["valve"], accelerations=run["accelerations"], capture=run.get("capture", {}),
        injected_mass_kg=float(inj[-1]), adhered_mass_kg=float(adh[-1]), removed_mass_kg=float(rem[-1]),
        region_mass_kg={n: float(whole * regions[n][-1]) for n in names},
        ledger_error_kg=float(np.abs(ledger).max()), seam_crossings=int(series["seam_crossings"][-1]),
        efficiency=eff, clean=clean, approach=wall_approach(folder, S), physics=valve_physics(S, run), hydrostatic_head_Pa=run["valve"]["hydrostatic_head_Pa"],
        dp_end_Pa=float(series["dp_Pa"][-1]), dp_rise_end_Pa=float(rise[-1]),
        fit_mass=fit_m, fit_dp_rise=fit_dp, dp_constant=dp_constant, t_extrapolate=T,
        mass_at_extrapolate_kg=extrapolate(fit_m, T), dp_rise_at_extrapolate_Pa=extrapolate(fit_dp, T),
        seed=dict(mass_2h_kg=seed["adhered_mass_2h"], pressure_2h_Pa=seed["pressure_2h"], t_simulated=seed["t_simulated"],
                  capture_efficiency=seed["adhered_mass_2h"] / (S["crystals"]["solid_rate"] * T)),
        experiment=dict(mass_2h_kg=seed["experiment_mass_2h"], pressure_2h_Pa=[seed["experiment_pressure_low"],
                                                                               seed["experiment_pressure_high"]],
                        capture_efficiency=seed["experiment_mass_2h"] / (S["crystals"]["solid_rate"] * T)))
    from scaledem.geometry.valve import Valve, coarsened
    valve = Valve(coarsened(S["geometry"]["valve"], run["mesh_factor"]))
    tris, _, _, on, area, dep_pos = deposit_on_facets(folder, whole * W, S["crystals"]["rho"])
    # CaptureEngine's image reach: a diameter plus the particle range
    res["deposit_near_seams"] = near_seams(dep_pos, run["sector_deg"], S["crystals"]["d"] + S["contact"]["range_pp"])
    res["rungs"] = valve_rungs(run, folder, int(round(adh[-1] / (whole * W * crystal_mass(S)))))
    mx = res["mass_at_extrapolate_kg"]
    res["actuation"] = actuation.assess(S, valve, tris, on, area, {
        f"{T:g} s, this run's fit": mx["value"] if mx and mx["value"] > 0 else None,
        f"the seed's {T:g} s": seed["adhered_mass_2h"], f"the experiment's {T:g} s": seed["experiment_mass_2h"]})
    return res, series, regions, names, whole


def valve_physics(S, run):
    """Why crystals do or do not reach walls: Stokes number in the ports, settling speed and the
    distance it covers within the run."""
    c, f = S["crystals"], S["fluid"]
    tau = relaxation_time(c["rho"], c["d"], f["mu"])
    w_s = settling_velocity(c["rho"], f["rho"], c["d"], f["mu"])
    v = run["valve"]
    return dict(relaxation_time_s=tau, stokes_ports=tau * v["mean_velocity_m_s"]["ports"] / v["hydraulic_diameter_m"]["ports"],
                settling_m_s=w_s, settling_distance_m=w_s * run["scale"]["t_end"])


def plots(res, series, regions, names, whole, folder):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    td = series["t_dep"]
    fig, ax = plt.subplots(1, 2, figsize=(11, 4))
    for n in names:
        ax[0].plot(td, 1e6 * whole * regions[n], label=n)
    ax[0].plot(td, 1e6 * whole * series["adhered_mass_kg"], "k-", lw=2, label="all")
    ax[0].set(xlabel="deposit time [s]", ylabel="adhered mass, whole valve [mg]", title="adhered mass per wall region")
    ax[0].legend(fontsize=7)
    ax[1].plot(series["t"], series["dp_Pa"], ".", ms=3, label="coupled run")
    ax[1].axhline(res["clean"]["dp_Pa"], color="k", ls="--", label=f"clean valve {res['clean']['dp_Pa']:.3g} Pa")
    ax[1].set(xlabel="flow time [s]", ylabel="dp, dynamic (p_rgh) [Pa]",
              title=f"pressure drop (hydrostatic head {res['hydrostatic_head_Pa'] / 1e3:.2f} kPa apart)")
    ax[1].legend(fontsize=7)
    fig.tight_layout()
    fig.savefig(os.path.join(folder, "regions_pressure.png"), dpi=120)
    plt.close(fig)
    tris, region, rnames, on, area, _ = deposit_on_facets(folder, whole * res["parcel_weight"], res["crystal_density"])
    dens = on / area
    vmax = max(dens.max(), 1e-300)
    # two flat views of the sector's walls, facet centres in grey, facets holding deposit coloured by
    # mass per area: the side view (radius, height) and the unrolled one (angle, height)
    c = tris.mean(axis=1)
    r, th, z = np.hypot(c[:, 0], c[:, 1]), np.degrees(np.arctan2(c[:, 1], c[:, 0])), c[:, 2]
    hit = on > 0
    fig, ax = plt.subplots(1, 2, figsize=(11, 6), sharey=True)
    for a, x, label in ((ax[0], 1e3 * r, "radius [mm]"), (ax[1], th, "angle about the axis [deg]")):
        a.scatter(x[~hit], 1e3 * z[~hit], s=1, c="0.8", lw=0)
        sc = a.scatter(x[hit], 1e3 * z[hit], s=12, c=1e3 * dens[hit], cmap="inferno_r", vmin=0, vmax=1e3 * vmax)
        a.set(xlabel=label)
    ax[0].set(ylabel="height [mm]")
    fig.colorbar(sc, ax=ax, label="adhered mass per wall area [g/m2], whole valve's equivalent")
    fig.suptitle(f"where deposits sit at t = {res['t_end']:.3g} s (grey: wall facets without deposit)", fontsize=9)
    fig.savefig(os.path.join(folder, "deposit_facets.png"), dpi=110)
    plt.close(fig)
    import meshio
    pts = tris.reshape(-1, 3)
    meshio.write(os.path.join(folder, "deposit_walls.vtu"),
                 meshio.Mesh(pts, [("triangle", np.arange(len(pts)).reshape(-1, 3))],
                             cell_data={"deposit_kg_m2": [dens], "region": [region.astype(float)]}))


def approach_text(res):
    ph, a = res["physics"], res["approach"]
    text = (f"Crystals relax to the flow in {1e6 * ph['relaxation_time_s']:.3g} us: Stokes number {ph['stokes_ports']:.2g} "
            f"in the ports, so they follow the streamlines (no inertial impaction); they settle at "
            f"{1e3 * ph['settling_m_s']:.3g} mm/s, {1e3 * ph['settling_distance_m']:.3g} mm over the run. A crystal is "
            f"captured when its surface comes within the wall range {1e6 * res['range_pw_m']:.3g} um of a wall: "
            + ("in laminar flow only the streamlines that pass that close bring crystals to a wall, and settling in "
               "slow regions (the sump, the dead annulus above the ports, the ledge's lee) over longer times."
               if res["flow_model"] == "laminar" else
               "with RANS and no turbulent dispersion (dispersion = \"none\") the crystals follow the mean flow's "
               "streamlines; the fluctuations that carry crystals to walls are not modelled."
               if res["dispersion"] == "none" else
               f"in RANS the crystals see the fluctuations of the dispersion model {res['dispersion']} (an "
               f"Ornstein-Uhlenbeck walk of variance 2k/3 and diffusivity nu_t/Sc_t), which carry them across the mean "
               f"streamlines to the walls."))
    if a:
        text += (f" At the end, of {a['in_flight']} crystals in flight the closest is {1e6 * a['smallest_gap_m']:.4g} um "
                 f"from a wall (median {1e3 * a['median_gap_m']:.3g} mm); {a['within_2_ranges']} within two ranges.")
    return text


def _g(x):
    return "n/a" if x is None else f"{1e3 * x:.4g} g"


def report(res, folder):
    e, v, c = res["efficiency"], res["valve"], res["clean"]
    fm, fd = res["fit_mass"], res["fit_dp_rise"]
    mx, dx = res["mass_at_extrapolate_kg"], res["dp_rise_at_extrapolate_Pa"]
    rows = "\n".join(f"| {n} | {1e6 * m:.4g} mg |" for n, m in res["region_mass_kg"].items())
    eff_text = (f"{100 * e['capture_efficiency']:.3g}% over t = {e['window_s'][0]:.3g}-{e['window_s'][1]:.3g} s"
                if e["steady_outflow"] else
                f"not defined yet: the outflow of crystals is not steady by the end ({1e6 * e['mass_out_kg']:.3g} mg left "
                f"over the last {100 * STEADY_WINDOW:g}% of the run against {1e6 * (e['mass_in_kg'] - e['mass_adhered_kg']):.3g} mg "
                f"entering and not adhering); a crystal needs about {v['transit_to_outlet_s']:.0f} s to cross the valve "
                f"(residence {v['residence_s']:.0f} s). Adhered / injected so far: {100 * (e['adhered_over_injected'] or 0):.3g}%")
    fit_text = ("too few rows to fit" if fm is None else
                f"adhered mass = {1e6 * fm['A']:.4g} mg/s x t + {1e6 * fm['B']:.3g} mg (R² {fm['R2']:.3f}, standard error of "
                f"the slope {1e6 * fm['A_stderr']:.2g} mg/s)")
    dp_fit = ("dp is the same in every row: after the first row the deposit's drag never made the held flow solve "
              "again, so the rise is the step from the precursor's to the run's, not deposit"
              if res.get("dp_constant") else "too few rows to fit" if fd is None else
              f"dp rise = {fd['A']:.4g} Pa/s x t + {fd['B']:.3g} Pa (R² {fd['R2']:.3f}, slope's standard error "
              f"{fd['A_stderr']:.2g} Pa/s)")
    T = res["t_extrapolate"]
    # what the seed's window can show: the passages a crystal reaches within it (plug flow)
    t5 = res["seed"]["t_simulated"]
    reach = [(n, v[k]) for n, k in (("the lower ports", "transit_to_ports_s"), ("the ledge", "transit_to_ledge_s"),
                                    ("the outlet", "transit_to_outlet_s"))]
    got, not_yet = [n for n, s in reach if s <= t5], [n for n, s in reach if s > t5]
    both = lambda xs, w: ", ".join(xs[:-1]) + f" {w} " + xs[-1] if len(xs) > 1 else "".join(xs)   # noqa: E731
    window_text = (f"Within the seed's {t5:g} s window crystals reach {both(got, 'and') or 'no passage yet'}"
                   + (f" but not {both(not_yet, 'or')}" if not_yet else "") + ": "
                   + ("nothing leaves, so such a run shows no capture efficiency." if "the outlet" in not_yet else
                      "crystals leave, and the efficiency is defined once the outflow is steady (a few residence times)."))
    rungs_text = "\n".join(f"| {r['acceleration']} | {r['setting']} | "
                            f"{'-' if r['error'] is None else '%.2g%%' % (100 * r['error'])} | {r['what']} | `{r['source']}` |"
                            for r in res["rungs"])
    text = f"""# {res['title']}: valve study report

Geometry {v['geometry']}. A {res['sector_deg']:g} deg sector with rotational periodic seams, {res['cells']} cells
(mesh factor {res['mesh_factor']:g}), {res['flow_model']} flow at {res['flow_rate']:g} {res['flow_rate_unit']}
(Reynolds numbers: {', '.join(f"{k} {x:.0f}" for k, x in v['reynolds'].items())}). Flow time {res['t_end']:.4g} s,
deposit time {res['t_dep_end']:.4g} s, {res['wall_seconds']:.0f} s of wall time over its segments (the last {res['wall_seconds_last_segment']:.0f} s; pauses count). Each simulated crystal stands for
{res['parcel_weight']:g} (parcels); masses are of the whole valve (the sector's x {360 / res['sector_deg']:g}).
Plots: `regions_pressure.png`, `deposit_facets.png`; ParaView: `deposit_walls.vtu` (mass per facet area),
`vtk/particles_*.vtu`.

## Time scales (plug flow at the passages' mean velocities)

| | s |
|---|---|
| injection band to the lower ports | {v['transit_to_ports_s']:.3g} |
| to the ledge | {v['transit_to_ledge_s']:.3g} |
| to the outlet | {v['transit_to_outlet_s']:.3g} |
| residence (valve volume / Q) | {v['residence_s']:.3g} |

{window_text}

## Deposits (whole valve)

| region | adhered mass at the end |
|---|---|
{rows}
| all | {1e6 * res['adhered_mass_kg']:.4g} mg |

- injected {1e6 * res['injected_mass_kg']:.4g} mg, left through the outlet {1e6 * res['removed_mass_kg']:.4g} mg;
  ledger (injected - present - removed - lost - archived) largest error {res['ledger_error_kg']:.2g} kg; seam crossings
  {res['seam_crossings']} (parcels)
- deposit crystals within {1e6 * res['deposit_near_seams']['reach_m']:.3g} um of a seam: {res['deposit_near_seams']['count']} of
  {res['deposit_near_seams']['of']} (held, they have rotated images beyond the other seam that capture crystals there)
- capture efficiency adhered / (adhered + exited): {eff_text}
- linear fit on deposit time: {fit_text}

## Why crystals do or do not reach walls

{approach_text(res)}

## Pressure drop

- clean valve: {c['dp_Pa']:.4g} Pa ({c['source']}; first coupled row {c['first_row_dp_Pa']:.4g} Pa), {c['K_ports']:.3g}
  velocity heads of the ports' mean velocity (a square-edged port's entry and exit alone would be about 1.5, the bore's
  momentum as a collecting header, rho V_bore^2, {c['K_collector']:.3g} more; the network of these losses is checked
  against the clean valve at the m3/h reading: tests/test_valve.py, README "The valve study"). The solver's
  pressure has no hydrostatic part: the head rho g H = {res['hydrostatic_head_Pa']:.4g} Pa is apart.
- at the end {res['dp_end_Pa']:.4g} Pa, rise {res['dp_rise_end_Pa']:.3g} Pa; {dp_fit}

## Extrapolated to {T:g} s, beside the seed and the experiment

| | adhered mass | pressure | capture efficiency |
|---|---|---|---|
| this run (linear fit, 95% band) | {_g(mx and mx['value'])} ({_g(mx and mx['low'])} to {_g(mx and mx['high'])}) | {('no fit (dp constant)' if res.get('dp_constant') else 'no fit') if dx is None else f"rise {dx['value']:.3g} Pa (band {dx['low']:.3g} to {dx['high']:.3g})"} | {'%.3g%%' % (100 * e['capture_efficiency']) if e['steady_outflow'] else 'not yet steady'} |
| seed (fits over 5 s) | {_g(res['seed']['mass_2h_kg'])} | {res['seed']['pressure_2h_Pa'] / 1e5:.3g} bar | {100 * res['seed']['capture_efficiency']:.3g}% |
| experiment | about {_g(res['experiment']['mass_2h_kg'])} | {res['experiment']['pressure_2h_Pa'][0] / 1e5:.2g}-{res['experiment']['pressure_2h_Pa'][1] / 1e5:.2g} bar | {100 * res['experiment']['capture_efficiency']:.3g}% |

A linear fit over a window far shorter than the residence time extrapolates the trim's early
capture, not the valve's: read the efficiency once the outflow is steady.

## Accelerations this run used, with their error measured on the valve

| acceleration | setting | error | what the error is | from |
|---|---|---|---|---|
{rungs_text}

Errors measured one at a time do not bound their combination; "not measured" is said where it holds.

{actuation.text(res['actuation'])}"""
    study_run.write_report(folder, text, res)


def main(argv):
    """The report of the run folder argv[0] (postproc/ssv_report.py)."""
    if len(argv) != 1:
        raise SystemExit(__doc__)
    folder = os.path.abspath(argv[0])
    res, series, regions, names, whole = analyse(folder)
    plots(res, series, regions, names, whole, folder)
    report(res, folder)
    print(f"ssv_report: {folder}/report.md (adhered {1e6 * res['adhered_mass_kg']:.4g} mg of {1e6 * res['injected_mass_kg']:.4g} "
          f"mg injected, dp {res['clean']['dp_Pa']:.4g} -> {res['dp_end_Pa']:.4g} Pa)")
