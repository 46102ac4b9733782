"""What sets how much the DTB captures (issue 15, the evidence for choosing the calibration
parameter): one factor at a time on the deposit set-up of bench/deposit_setup.py (case I, 5 mm
piece, crystal rate unscaled), t_end long enough for crystals to cross the piece (the mean
transit is 5.9 ms). Per run: the fate of the injected mass (adhered, left through the outlet,
in flight), the deposit per 0.5 mm segment and, from the segments past the first (the entrance
and its pile), the capture rate per length lambda of an exponential decay of the flux (the
deposit rate per segment over the run's last 40%, once the crystals' front has passed the
piece), read as the fraction the whole 0.26 m coil would capture, 1 - exp(-lambda 0.26 m). What the seed's fit
implies for comparison: +10% dp at 27 s from narrowing by a uniform layer needs about 4% of the
crystals captured over the coil (SPEC.md §3, per-m3-solution reading). dp rise per adhered ug.
Since the weak-adhesion runs: the dp's slope over the run's last 40% (a growing deposit against the
steady dp of crystals in flight), and in the summary that slope over the clean dp, per variant over
its seeds, against the seed's growth read the same way (its B fitted with A fixed is a relative
rate of rise, scaledem/analysis/fit.fit_B_fixed_A).
Writes bench/dtb_deposition_sensitivity.json (runs kept: resumes).
    /usr/bin/python3 bench/dtb_deposition_sensitivity.py [t_end=0.01] [seeds=1] [variants=all | "name;name"]"""
import glob
import json
import os
import sys
import tempfile

import meshio
import numpy as np

REPO = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
sys.path.insert(0, REPO)
from bench.deposit_setup import SCENE, dtb_capture_cmd, lengths  # noqa: E402
from bench.harness import Record, run_checked  # noqa: E402
from scaledem.analysis.calibrate import rate_as_B  # noqa: E402
from scaledem.foamio.foam_fields import read_csv, region_names  # noqa: E402
from scaledem.study import scene_file  # noqa: E402
from scaledem.study.scene_tools import parse_args  # noqa: E402

P = parse_args(dict(t_end=0.01, seeds="1", variants="all"), sys.argv[1:])
LENGTH, COIL = lengths()   # the set-up's piece and the whole coil [m]
S = scene_file.load(SCENE)
CRYSTAL = scene_file.crystal_mass(S)   # kg (no variant changes d or rho)
SMALL_RANGES = ["contact.range_pw=5e-6", "contact.range_pp=0.5e-6"]


def full_law(soften, f_adh, *more):
    """Overrides of a full-law variant: E / soften, f_adh, and more."""
    return ["contact.model=full", f"soften={soften}", f"crystals.f_adh={f_adh}", *more]


# name: overrides (after the set-up's capture model, mu_r 0.2, injection 1)
VARIANTS = {
    "capture, table-2 ranges": [],
    "range_pw 20 um": ["contact.range_pw=20e-6"],
    "range_pw 5 um": ["contact.range_pw=5e-6"],
    "range_pp 2 um": ["contact.range_pp=2e-6"],
    "ranges 5 / 2 um": ["contact.range_pw=5e-6", "contact.range_pp=2e-6"],
    "mu_r 1": ["contact.mu_r=1.0"],
    "uniform injection": ["numerics.injection_profile=uniform"],
    # whether contact means sticking: the full law, where drag can roll and lift a crystal off
    "full law E/10, f_adh 1e5": ["contact.model=full", "soften=10"],
    "full law E/10, f_adh 1e3": ["contact.model=full", "soften=10", "crystals.f_adh=1e3"],
    "full law E/10, f_adh 1e2": ["contact.model=full", "soften=10", "crystals.f_adh=1e2"],
    "full law E/10, f_adh 1e1": ["contact.model=full", "soften=10", "crystals.f_adh=1e1"],
    # adhesion as strong as the crystal's weight: where drag and lift may beat it on the wall
    "full law E/10, f_adh 1e0": full_law(10, "1e0"),
    "full law E/10, f_adh 1e1, ranges 5 / 0.5 um": full_law(10, "1e1", *SMALL_RANGES),
}
# weak adhesion in the full law, softened: what limits the softening is a crystal pulled over the wall
# range (dtb.py's overlap limit), and that pull goes with f_adh, so up to f_adh 1000 E/1000 is allowed (the
# DEM step 10x E/10's); E/100 and E/10 at f_adh 10 measure what the softening changes. With mu_r 0.2 a lone
# crystal on the clean coil's wall (shear 4.9e3-2.9e4 1/s) stops where G < G_c = 43 f_adh 1/s (the capture
# model's rolling edge): nowhere below f_adh ~110, everywhere above ~670
for f in ("3", "10", "30", "100", "200", "300", "1000"):
    VARIANTS[f"full law E/1000, f_adh {f}"] = full_law(1000, f)
VARIANTS["full law E/100, f_adh 10"] = full_law(100, 10)
# the capture model's edges against the full law at the same settings ("edges, ranges 5 / 0.5 um, f_adh ...")
# (these cost 15-18 s per 10 ms: with table-2 ranges every crystal within 87 um of the wall walks its facets)
for f in ("200", "300", "400", "500", "1000"):
    VARIANTS[f"full law E/1000, ranges 5 / 0.5 um, f_adh {f}"] = full_law(1000, f, *SMALL_RANGES)
# near the onset of stops, over 100 ms (17 flow-throughs: the rolling layer's transit is past)
for f in ("300", "400"):
    VARIANTS[f"full law E/1000, ranges 5 / 0.5 um, f_adh {f}, 100 ms"] = VARIANTS[
        f"full law E/1000, ranges 5 / 0.5 um, f_adh {f}"] + ["t_end=0.1"]
# over 30 ms, past the slow wall layer's transit (the dp slope's noise falls as the window^-1.5)
for f in ("10", "15", "20", "30"):
    VARIANTS[f"full law E/1000, f_adh {f}, 30 ms"] = full_law(1000, f, "t_end=0.03")
# the capture model with the full law's two edges (sticking = "edges": bounce above the sticking
# edge, roll where the wall's shear beats mu_r a F_adh): f_adh across the rolling edge (about 430 at
# mu_r 0.2 on the clean coil's 1.4e4 1/s; below about 150 the force margin refuses the model), the
# deposit a wall layer held out of YADE (as particles at rest its crystals feel the drag of their
# cells' mean velocity, 30x the one at a wall: the force margin then stops runs at f_adh 1e3)
for f in ("2e2", "3e2", "5e2", "1e3", "1e4", "1e5"):
    VARIANTS[f"edges, f_adh {f}"] = ["contact.sticking=edges", f"crystals.f_adh={f}", "deposit.model=wallLayer",
                                     "deposit.surface=held"]
# the same with the wall range at 5 um: table 2's 86.8 um is 35% of the capillary's radius, so 40% of
# the injected flux starts within it and lands in the first 0.5 mm whatever f_adh
for f in ("3e2", "1e3", "1e4", "1e5"):
    VARIANTS[f"edges, range_pw 5 um, f_adh {f}"] = VARIANTS[f"edges, f_adh {f}"] + ["contact.range_pw=5e-6"]
# and the joins' own range cut to 0.5 um: at 17.3 um a quarter of the crystals are born within a
# neighbour's range, and agglomerates never roll (most of the capture above is theirs)
for f in ("2e2", "3e2", "1e3", "1e5"):
    VARIANTS[f"edges, ranges 5 / 0.5 um, f_adh {f}"] = VARIANTS[f"edges, f_adh {f}"] + ["contact.range_pw=5e-6",
                                                                                      "contact.range_pp=0.5e-6"]
# the joins' sticking edge: at 0.5 um a pair in the wall's shear (relative speed about G d = 0.35
# m/s) sticks below v* = 0.2 m/s (f_adh 2e2); at 0.05 um v* is 0.063 m/s and most bounce apart. The
# swept step is then 3.7e-9 s (10x the DEM steps)
VARIANTS["edges, ranges 5 / 0.05 um, f_adh 2e2"] = VARIANTS["edges, f_adh 2e2"] + ["contact.range_pw=5e-6",
                                                                                  "contact.range_pp=0.05e-6"]
# crowding: the crystal rate (and so the shear collisions, which go as its square per volume) cut
# by 5 and 25, over 30 ms (later arguments win: the run's own t_end)
for k in (5, 25):
    VARIANTS[f"edges, ranges 5 / 0.5 um, f_adh 2e2, rate / {k}, 30 ms"] = VARIANTS["edges, f_adh 2e2"] + [
        "contact.range_pw=5e-6", "contact.range_pp=0.5e-6", f"injection={1 / k:g}", "t_end=0.03"]
# ... and with mu_r 0.05 (G_c 2.1e3 1/s, below the clean coil's least wall shear 4.9e3: no bare wall
# stops a roller)
VARIANTS["edges, ranges 5 / 0.5 um, f_adh 2e2, rate / 25, 30 ms, mu_r 0.05"] = VARIANTS[
    "edges, ranges 5 / 0.5 um, f_adh 2e2, rate / 25, 30 ms"] + ["contact.mu_r=0.05"]
# rolling resistance: G_c is proportional to mu_r (at f_adh 1e3 and mu_r 0.2, 4.3e4 1/s: nothing rolls)
for mu in ("0.05", "0.02"):
    VARIANTS[f"edges, ranges 5 / 0.5 um, f_adh 1e3, mu_r {mu}"] = VARIANTS["edges, ranges 5 / 0.5 um, f_adh 1e3"] + [
        f"contact.mu_r={mu}"]
work = tempfile.mkdtemp(prefix="dtb_sensitivity_")
rec = Record(os.path.join("bench", "dtb_deposition_sensitivity.json"), "bench/dtb_deposition_sensitivity.py", P)
runs = rec.runs


def run(name, seed):
    out = os.path.join(work, f"{len(runs)}")
    cmd = dtb_capture_cmd(out, seed, P["t_end"], *VARIANTS[name])
    try:
        stopped = run_checked(cmd)   # the capture model may leave its validity: what it reached counts, flagged
    except SystemExit as e:   # another refusal (e.g. the capture engine's swept step): recorded, the bench goes on
        return dict(failed=str(e)[-600:])
    s, g = read_csv(os.path.join(out, "series.csv")), read_csv(os.path.join(out, "regions.csv"))
    # a run stopped by the capture model's validity writes no run.json: the series' clock and the scale's length
    info = (json.load(open(os.path.join(out, "run.json"))) if os.path.exists(os.path.join(out, "run.json")) else
            dict(wall_seconds_this_run=float(s["wall_s"][-1]), simulated_length_m=LENGTH))
    inj = float(s["injected_mass_kg"][-1])
    segs = sorted({n[:3] for n in region_names(g) if n != "unassigned"})
    mass = np.array([sum(g[n] for n in region_names(g) if n.startswith(sg)) for sg in segs])   # [segment, row]
    per_seg = mass[:, -1]
    late = g["t"] >= 0.6 * g["t"][-1]
    rate = (mass[:, -1] - mass[:, late][:, 0]) / (g["t"][-1] - g["t"][late][0])
    dx = info["simulated_length_m"] / len(segs)
    # the flux decays past the first segment as exp(-lambda x), and so does each segment's deposit rate
    k = np.arange(1, len(segs))
    ok = rate[k] > 0
    lam = float(-np.polyfit(k[ok] * dx, np.log(rate[k][ok]), 1)[0]) if ok.sum() >= 3 else float("nan")
    if not lam > 0:   # the flux does not decay along the piece (a plug upstream redistributes it): no rate
        lam = float("nan")
    dp = s["dp_Pa"]
    adh = float(s["adhered_mass_kg"][-1])
    # "adhered" counts every crystal within the wall range, under weak adhesion mostly crystals sliding and
    # rolling along it; at rest: slower than 1 mm/s there in the last particle file (the tracker's freezing
    # needs the adhesion to beat each exchange's change of the fluid force: weak adhesion thaws). The late
    # dp slope tells a growing deposit from the steady dp of crystals in flight
    late_s = s["t"] >= 0.6 * s["t"][-1]
    vtk = meshio.read(sorted(glob.glob(os.path.join(out, "vtk", "particles_*.vtu")))[-1]).point_data
    near = vtk["region"] >= 0 if "region" in vtk else np.ones(len(vtk["velocity"]), bool)
    at_rest = int((np.linalg.norm(vtk["velocity"], axis=1)[near] < 1e-3).sum())
    slope = float(np.polyfit(s["t"][late_s], dp[late_s], 1)[0])
    return dict(wall_s=float(info["wall_seconds_this_run"]), stopped=stopped, injected_ug=1e9 * inj, adhered_fraction=adh / inj,
                left_fraction=float(s["removed_mass_kg"][-1]) / inj,
                # the ledger's rest (a held deposit is no longer among YADE's present bodies)
                in_flight_fraction=float(1 - adh / inj - float(s["removed_mass_kg"][-1]) / inj),
                first_segment_share=float(per_seg[0] / max(per_seg.sum(), 1e-300)),
                segments_ug=[float(1e9 * x) for x in per_seg], late_rate_ug_s=[float(1e9 * x) for x in rate],
                capture_per_m=lam,
                coil_capture=float(1 - np.exp(-lam * COIL)) if np.isfinite(lam) else None,
                dp_rise_Pa_per_adhered_ug=float((dp[-1] - dp[0]) / max(1e9 * adh, 1e-30)), dp_rise_percent=float(100 * (dp[-1] / dp[0] - 1)),
                frozen_fraction=float(s["n_frozen"][-1]) * CRYSTAL / inj, late_dp_slope_Pa_s=slope,
                at_rest_fraction=at_rest * CRYSTAL / inj, in_range_at_end=int(near.sum()),
                adhered_speed_median_m_s=float(s["adhered_speed_median_m_s"][-1]), clean_dp_Pa=float(dp[0]))


names = list(VARIANTS) if P["variants"] == "all" else P["variants"].split(";")   # names hold commas
if set(names) - set(VARIANTS):
    raise SystemExit(f"dtb_deposition_sensitivity: unknown variants {sorted(set(names) - set(VARIANTS))}; known: "
                     + ", ".join(VARIANTS))
for seed in (int(x) for x in str(P["seeds"]).split(",")):
    for name in names:
        key = f"{name} / seed {seed}"
        if key not in runs:
            runs[key] = run(name, seed)
            print(key, {k: v for k, v in runs[key].items() if k not in ("segments_ug", "late_rate_ug_s")}, flush=True)
            rec.save()

# the seed's growth as a dp slope on this piece: B of a slow linear rise A (1 + c t) fitted with A fixed
# on 0-t_fit is proportional to c (scaledem/analysis/calibrate.rate_as_B), so the seed's B is a relative rate c*
c_seed = S["seed_fit"]["B"] / rate_as_B(1.0, S["seed_fit"]["t_fit"])


def clean_dp(r):
    """The run's first dp row [Pa]; runs recorded before it was kept: from the rise it was stored with."""
    if "clean_dp_Pa" in r:
        return r["clean_dp_Pa"]
    rise = r["dp_rise_Pa_per_adhered_ug"] * r["adhered_fraction"] * r["injected_ug"]   # dp[-1] - dp[0]
    return rise / (r["dp_rise_percent"] / 100)


slopes = {}
for key, r in runs.items():
    if "late_dp_slope_Pa_s" in r:
        name = key.rsplit(" / seed ", 1)[0]
        slopes.setdefault(name, []).append(r["late_dp_slope_Pa_s"] / clean_dp(r))
rec.data["summary"] = dict(
    seed_relative_rate_per_s=c_seed,
    note="late_dp_slope over the piece's clean dp, per variant: mean, sd over seeds (n), and over the seed's rate",
    late_relative_slope_per_s={n: dict(mean=float(np.mean(v)), sd=float(np.std(v, ddof=1)) if len(v) > 1 else None,
                                       n=len(v), over_seed=float(np.mean(v) / c_seed)) for n, v in slopes.items()})
rec.save()
print(json.dumps(rec.data["summary"], indent=1))
