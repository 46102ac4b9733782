"""The stability map (issue 17, item 2): each acceleration factor the studies use, one at a time, to
the edge where a run becomes unstable or is refused, or where its error against the sweep's finest
setting passes 10% by more than its resolution (an error above 10% within it is "not resolved") (scaledem/analysis/acceleration_error.py: adhered mass, mass per region, dp rise, counted
above 5 seed spreads, each mass's spread at least its counting noise: one crystal's mass times the
square root of the crystals it holds). Edges that other benches measured are gathered with their source, so the
map is one table and one figure. Writes bench/stability_map.json and bench/stability_map.png.
    /usr/bin/python3 bench/stability_map.py [seeds=1,2,3] [t_end=0.004] [sweeps=safety,fluid_dt,relaxed_dt]
Swept here, on the DTB deposit set-up (bench/deposit_setup.py: case I, crystal rate unscaled), each
setting against the sweep's first (dp averaged over each output interval, as the ladder's):
- safety: the full law's DEM step over its critical step ([numerics] safety; softening 10, 1 ms: the
  capture model's step is set by its swept limit on the DTB, not by safety);
- fluid_dt: the exchange interval with the held drag (capture model, wall layer with its surface
  held, t_end of flow; refused beyond a fluid Courant number of 3.2 and 1 relaxation time);
- relaxed_dt: the same with the relaxed drag (refused beyond a particle Courant number of 0.8).
Gathered (measured elsewhere, one factor at a time): contact softening (full law) and the
morphological factor (bench/acceleration_ladder.json), the fluid Courant number
(bench/fluid_courant.json), the held and relaxed drag's interval on a settling sphere
(bench/drag_relaxation.json), the valve's exchange interval, flight step and parcel weight
(bench/valve_exchange.json, bench/valve_parcels.json); the valve's numeric sweeps are plotted beside
the DTB's, their error read from positions as their bench's criterion (2 p95 / (r + delta_pw) of the
intercepted fraction). Runs are kept in the JSON: it resumes."""
import json
import os
import subprocess
import sys
import tempfile

import numpy as np

REPO = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
sys.path.insert(0, REPO)
from bench.deposit_setup import SCENE, dtb_capture_cmd  # noqa: E402
from bench.harness import Record, sig7  # noqa: E402
from scaledem.analysis import acceleration_error  # noqa: E402
from scaledem.foamio.foam_fields import read_csv, region_names  # noqa: E402
from scaledem.study import scene_file  # noqa: E402
from scaledem.study.scene_tools import parse_args  # noqa: E402

P = parse_args(dict(seeds="1,2,3", t_end=0.004, sweeps="safety,fluid_dt,relaxed_dt",
                    out=os.path.join("bench", "stability_map.json")), sys.argv[1:])
BUDGET = 0.1
CRYSTAL_MASS = scene_file.crystal_mass(scene_file.load(SCENE))
HELD = ["deposit.model=wallLayer", "deposit.surface=held"]
# name: (factor, values, arguments of a value, flow time); the first value is the sweep's reference
SWEEPS = {
    "safety": ("[numerics] safety (full law, DEM step / critical step)", [0.1, 0.3, 0.6, 1.0, 1.5],
               lambda v: ["contact.model=full", "soften=10", f"safety={v:g}"], 0.001),
    "fluid_dt": ("fluid_dt, held drag [s]", [1e-5, 2e-5, 4e-5, 8e-5, 1.6e-4, 3.2e-4, 6.4e-4],
                 lambda v: HELD + [f"fluid_dt={v:g}", "beyond_limits=1"], P["t_end"]),
    "relaxed_dt": ("fluid_dt, relaxed drag [s]", [1e-5, 2e-5, 3.9e-5, 8e-5],
                   lambda v: HELD + ["forces.drag_coupling=relaxed", f"fluid_dt={v:g}"], P["t_end"]),
}
work = tempfile.mkdtemp(prefix="stability_map_")
rec = Record(P["out"], "bench/stability_map.py", P, one_line=True)
runs = rec.runs
seeds = [int(s) for s in str(P["seeds"]).split(",")]
sweeps = [s for s in str(P["sweeps"]).split(",") if s]
if set(sweeps) - set(SWEEPS):
    raise SystemExit(f"stability_map: sweeps = {P['sweeps']!r}; known: {', '.join(SWEEPS)}")


def run(name, value, seed):
    """One run: its series and regions, or how it ended (refused before the run, or unstable)."""
    out = os.path.join(work, f"{name}_{value:g}_{seed}")
    cmd = dtb_capture_cmd(out, seed, SWEEPS[name][3], *SWEEPS[name][2](value))
    p = subprocess.run(cmd, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
    if p.returncode != 0:
        last = [line for line in p.stdout.strip().splitlines() if line.strip()][-1:]
        how = "refused" if not os.path.exists(os.path.join(out, "series.csv")) else "stopped"
        return dict(ended=how, message=(last[0] if last else "")[:400])
    s, g = read_csv(os.path.join(out, "series.csv")), read_csv(os.path.join(out, "regions.csv"))
    info = json.load(open(os.path.join(out, "run.json")))
    series = {c: sig7(s[c]) for c in ("t", "t_dep", "dp_Pa", "adhered_mass_kg")}
    series["dp_avg_Pa"] = sig7(acceleration_error.interval_mean_dp(
        s["t"], read_csv(os.path.join(out, "case", "postProcessing", "pressureDrop.csv"))))
    return dict(ended="ran", wall_s=float(info["wall_seconds_this_run"]), series=series,
                regions={c: sig7(g[c]) for c in ["t_dep"] + region_names(g)})


for name in sweeps:
    for value in SWEEPS[name][1]:
        for seed in seeds:
            key = f"{name}/{value:g}/{seed}"
            if key not in runs:
                runs[key] = run(name, value, seed)
                print(key, runs[key]["ended"], runs[key].get("message", ""), flush=True)
                rec.save()


def tables(key):
    r = runs[key]
    return {c: np.array(v) for c, v in r["series"].items()}, {c: np.array(v) for c, v in r["regions"].items()}


swept = {}
for name in sweeps:
    what, values = SWEEPS[name][:2]
    ref = [f"{name}/{values[0]:g}/{s}" for s in seeds]
    rows = []
    for v in values:
        keys = [f"{name}/{v:g}/{s}" for s in seeds]
        ended = sorted({runs[k]["ended"] for k in keys})
        row = dict(value=v, ended=ended[0] if len(ended) == 1 else "/".join(ended),
                   message=next((runs[k].get("message") for k in keys if runs[k].get("message")), None))
        if ended == ["ran"] and v != values[0]:
            e = acceleration_error.error([tables(k) for k in ref], [tables(k) for k in keys], quantum=CRYSTAL_MASS)
            row.update(error=e["error"] if e["counted"] else None, where=e["where"], resolution=e["resolution"],
                       counted=len(e["counted"]), wall_s=float(np.median([runs[k]["wall_s"] for k in keys])))
        elif ended == ["ran"]:
            row.update(error=0.0, wall_s=float(np.median([runs[k]["wall_s"] for k in keys])))
        rows.append(row)
    for r in rows:   # beyond the budget only where the error exceeds it by more than its resolution
        e, res = r.get("error"), r.get("resolution") or 0.0
        r["verdict"] = (r["ended"] if r["ended"] != "ran" else "no signal" if e is None else "within" if e <= BUDGET
                        else "beyond" if e - res > BUDGET else "not resolved")
    beyond = [r["value"] for r in rows if r["verdict"] not in ("within", "not resolved", "no signal")]
    edge = [r["value"] for r in rows if r["verdict"] in ("within", "not resolved") and (not beyond or r["value"] < min(beyond))]
    swept[name] = dict(factor=what, reference=values[0], rows=rows, edge=max(edge) if edge else None,
                       first_beyond=min(beyond) if beyond else None)


def gathered():
    """The edges other benches measured, with their source and the values either side."""
    def load(name):
        path = os.path.join(REPO, "bench", name)
        return json.load(open(path)) if os.path.exists(path) else None
    g = {}
    lad = load("acceleration_ladder.json")
    if lad:
        short, long_ = lad["summary"]["short"]["rungs"], lad["summary"]["long"]["rungs"]
        s4 = short["soften 4"]
        beyond = s4["error"] - s4["error_resolution"] > BUDGET   # this map's rule: beyond by more than the resolution
        g["contact softening (full law, E divided by)"] = dict(
            source="bench/acceleration_ladder.json (short window, vs the unsoftened direct reference)",
            points=[dict(value=1, error=0.0), dict(value=4, error=s4["error"], resolution=s4["error_resolution"])],
            budget_edge="below 4" if beyond else "not resolved at 4 (its error within its resolution)")
        g["morphological factor M"] = dict(
            source="bench/acceleration_ladder.json (long window, vs deposits out at M 1)",
            points=[dict(value=1, error=0.0)] + [dict(value=m, error=long_[f"M {m}"]["error"]) for m in (3, 10, 30)],
            budget_edge="below 3")
    fc = load("fluid_courant.json")
    if fc:
        g["fluid Courant number (2 U dt / cell)"] = dict(
            source="bench/fluid_courant.json (the pipe: clean dp against the smallest step's; unstable = solver exception)",
            points=[dict(value=r["courant"], error=abs(r["clean_dp_over_smallest_step"] - 1) if r["survived"] else None,
                         ended="ran" if r["survived"] else "unstable") for r in fc["runs"]],
            budget_edge=f"stable to {fc['largest_stable_courant']:.3g}, unstable from {fc['smallest_unstable_courant']:.3g}")
    dr = load("drag_relaxation.json")
    if dr:
        g["exchange interval / relaxation time (settling sphere)"] = dict(
            source="bench/drag_relaxation.json (terminal velocity against Morsi-Alexander)",
            points=[dict(value=float(k.split()[-1]), coupling=k.split()[0], error=v.get("error"),
                         ended="unstable" if v.get("diverged") else "ran") for k, v in dr["runs"].items()],
            budget_edge=f"held {dr['largest_interval_held_over_tau']:g}, relaxed {dr['largest_interval_relaxed_over_tau']:g}")
    ve = load("valve_exchange.json")
    if ve:
        # the bench's own reading: a position error e moves the intercepted (captured) fraction by about
        # 2 e / (r + delta_pw), so its criterion 0.05 (r + delta_pw) is a 10% error
        S = scene_file.load(os.path.join(REPO, "yade_scripts", "scenes", "ssv.toml"))
        reach = S["crystals"]["d"] / 2 + S["contact"]["range_pw"]
        runs_ = {k: v for k, v in ve["runs"].items() if len(k.split(":")) == 2}
        def pts(keys, value):
            return [dict(value=value(k), key=k, error=2 * runs_[k]["error_p95_m"] / reach if runs_[k].get("completed") else None,
                         ended="ran" if runs_[k].get("completed") else "unstable") for k in keys]
        at3 = sorted((k for k in runs_ if k.endswith(":3")), key=lambda k: float(k.split(":")[0]))
        src = ("bench/valve_exchange.json (default sector, 1.5 s, parcels of 1000, seed 1: the intercepted fraction's "
               "error 2 p95 / (r + delta_pw) against fluid_dt 3.125e-4 s with flight_safety 0.3)")
        g["valve: exchange interval / relaxation time (flight_safety 3)"] = dict(
            source=src, points=pts(at3, lambda k: runs_[k]["fluid_dt_over_tau"]),
            budget_edge="26.7 relaxation times (scaledem/study/limits.py)")
        fl = sorted((k for k in runs_ if k.startswith("3.125e-4:")), key=lambda k: float(k.split(":")[1]))
        g["valve: flight step (flight_safety, fluid_dt 3.125e-4 s)"] = dict(
            source=src, points=pts(fl, lambda k: runs_[k]["flight_safety"]), budget_edge="3 (scaledem/study/limits.py)")
        held = {k: v for k, v in ve["runs"].items() if len(k.split(":")) == 3 and v.get("completed")}
        g["valve: held flow (flow_hold 0.01 against solved every step)"] = dict(
            source="bench/valve_exchange.json (held twin of fluid_dt:flight_safety, the same error reading)",
            points=[dict(value=k, error=2 * v["held_flow_error_p95_over_range_pw"] * S["contact"]["range_pw"] / reach)
                    for k, v in held.items()],
            budget_edge="beyond the 10% reading at 1e-3:3 (a scatter of the unsteady laminar flow: README)")
    vp = load("valve_parcels.json")
    if vp:
        g["valve: parcel weight"] = dict(source="bench/valve_parcels.json",
                                         points=vp.get("summary", {}), budget_edge="not resolved (75% resolution)")
    return g


def plot(swept, gathered, path):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    # the valve's swept factors (gathered from its benches) as panels beside the DTB's
    valve = {k: v for k, v in gathered.items() if k.startswith("valve:") and isinstance(v["points"], list) and all(
        isinstance(p.get("value"), (int, float)) for p in v["points"])}
    n = len(swept) + len(valve)
    fig, axes = plt.subplots(1, n, figsize=(4.2 * n, 3.6), squeeze=False)
    for ax, (name, v) in zip(axes[0][len(swept):], valve.items()):
        ran = [p for p in v["points"] if p.get("error") is not None]
        ax.plot([p["value"] for p in ran], [100 * p["error"] for p in ran], "s-", color="C1", label="error vs the finest")
        for p in v["points"]:
            if p.get("ended") == "unstable":
                ax.axvline(p["value"], color="r", ls=":", lw=1)
                ax.text(p["value"], 5, "unstable", color="r", rotation=90, va="bottom", fontsize=8)
        within = [p["value"] for p in ran if p["error"] <= BUDGET]
        if within:
            ax.axvline(max(within), color="g", lw=2, alpha=0.5, label="edge")
        ax.axhline(100 * BUDGET, color="k", ls="--", lw=1, label="10% budget")
        ax.set_xscale("log")
        ax.set_xlabel(name, fontsize=8)
        ax.set_ylabel("error [%] (valve, from positions)")
        ax.legend(fontsize=7)
    for ax, (name, s) in zip(axes[0], swept.items()):
        ran = [r for r in s["rows"] if r["ended"] == "ran" and r.get("error") is not None]
        ax.plot([r["value"] for r in ran], [100 * r["error"] for r in ran], "o-", label="error vs the finest")
        for r in s["rows"]:
            if r["ended"] != "ran":
                ax.axvline(r["value"], color="r", ls=":", lw=1)
                ax.text(r["value"], 5, r["ended"], color="r", rotation=90, va="bottom", fontsize=8)
        ax.axhline(100 * BUDGET, color="k", ls="--", lw=1, label="10% budget")
        ax.errorbar([r["value"] for r in ran], [100 * r["error"] for r in ran],
                    yerr=[[100 * min(r["error"], r.get("resolution") or 0) for r in ran],
                          [100 * (r.get("resolution") or 0) for r in ran]], fmt="none", ecolor="C0", alpha=0.5)
        if s["edge"] is not None:
            ax.axvline(s["edge"], color="g", lw=2, alpha=0.5, label="edge")
        ax.set_xscale("log")
        ax.set_xlabel(s["factor"], fontsize=8)
        ax.set_ylabel("error [%]")
        ax.legend(fontsize=7)
    fig.tight_layout()
    fig.savefig(path, dpi=110)


rec.data.update(summary=swept, gathered=gathered(), budget=BUDGET,
                note="one factor at a time on one scene each: edges measured so do not bound combinations (the runner "
                     "refuses a setting beyond a measured limit: scaledem/study/limits.py; combinations: limits.COMBINATIONS)")
rec.save()
plot(swept, rec.data["gathered"], os.path.join(REPO, "bench", "stability_map.png"))
for name, s in swept.items():
    print(f"{name}: edge {s['edge']}, beyond (or refused, unstable) from {s['first_beyond']}: " + "; ".join(
        f"{r['value']:g} {r['verdict']}" + (f" {100 * r['error']:.0f}% +- {100 * (r.get('resolution') or 0):.0f}%"
                                           if r.get("error") is not None else "") for r in s["rows"]))
