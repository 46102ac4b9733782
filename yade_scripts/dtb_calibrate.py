"""make dtb-calibrate (issue 15): calibrates one entry of a DTB scene against the seed's fit of that
case. The scene's [calibration] names the entry (`parameter`), the values of its profile, the
seeds, the run scale of the surrogate (`scale`, e.g. [scales.calibrate]: a short piece) and the
entries that surrogate fixes. Each evaluation is one dtb run (yade_scripts/dtb.py) whose growth is
read as the seed's B with A its own clean dp (scaledem/analysis/calibrate.growth_B); the profile's crossing
of the seed's B (scaledem/analysis/calibrate.solve, 95% interval from the seeds) is then checked with the
same seeds at the crossing. Only a check within `tolerance` of the target writes the value (and
the fixed entries) into the scene file, with a comment naming the calibration
(scene_file.write_calibrated); otherwise the report says why not. Evaluations are kept in
<out>/calibration.json and an interrupted run resumes from its checkpoint: the command resumes.
    /usr/bin/python3 yade_scripts/dtb_calibrate.py scene=yade_scripts/scenes/dtb_case_I.toml out=runs/dtb_calibrate_I
        [values=10,30] [seeds=1,2] [tolerance=0.1] [write=1] [target=<B>] [yade=bin/yade]
(target: a B other than the seed's, e.g. a synthetic one for a test.)"""
import json
import os
import subprocess
import sys
import time

# a command-line runner (plain python3): the package from the repository it sits in
sys.path.insert(0, os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
from scaledem import REPO
from scaledem.analysis import study_run
from scaledem.analysis.calibrate import events_for_interval, growth_B, interval95, rate_as_B, solve
from scaledem.foamio.foam_fields import read_csv
from scaledem.study import scene_file
from scaledem.study.scene_tools import parse_args, write_json

ARGS = dict(scene="", out="", values="", seeds="", tolerance=0.1, write=1, target=0.0, yade=os.path.join(REPO, "bin", "yade"))


class CalibrationError(SystemExit):
    def __init__(self, msg):
        super().__init__(f"dtb_calibrate: {msg}")


def _numbers(text, what, integer=False):
    try:
        v = [int(x) if integer else float(x) for x in str(text).split(",") if x.strip()]
    except ValueError:
        raise CalibrationError(f"{what} = {text!r} must be comma-separated {'integers' if integer else 'numbers'}")
    return v


def evaluation_folder(out, parameter, value, seed):
    return os.path.join(out, f"{parameter}={value:g}", f"seed{seed}")


def evaluate(P, C, folder, value, seed):
    """One surrogate run at parameter = value (resumed from its checkpoint if it was interrupted);
    returns its B (growth_B) and what it cost."""
    S = P["S"]
    R = scene_file.scale(S, C["scale"])
    done = os.path.exists(os.path.join(folder, "run.json"))
    if not done:
        resume = os.path.exists(os.path.join(folder, "checkpoint.json"))
        cmd = [P["yade"], "-n", "-x", os.path.join(REPO, "yade_scripts", "dtb.py"), f"scene={P['scene']}",
               f"scale={C['scale']}", f"out={folder}", f"seed={seed}", f"resume={int(resume)}", *C["fixed"],
               f"{C['parameter']}={value!r}"]
        print(f"dtb_calibrate: {C['parameter']} = {value:g}, seed {seed}{' (resumed)' if resume else ''}", flush=True)
        p = subprocess.run(cmd, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
        if p.returncode != 0:
            raise CalibrationError(f"the evaluation {C['parameter']} = {value:g}, seed {seed} failed (its outputs are "
                                   f"in {folder}; the command resumes it):\n{p.stdout[-2500:]}")
    run, series, _ = study_run.load_run(folder, "dtb_calibrate", "the evaluation")
    pd = read_csv(os.path.join(folder, "case", "postProcessing", "pressureDrop.csv"))
    t_dep = scene_file.deposit_time(R, pd["time"])
    A = float(pd["dp_Pa"][0])   # the run's own clean dp: its first fluid step after the particle-free precursor
    g = growth_B(t_dep, pd["dp_Pa"], A, S["seed_fit"]["t_fit"])
    return dict(B=g["B"], reading=g["reading"], rate_per_s=g["rate_per_s"], R2=g["R2"], clean_dp_Pa=A, final_dp_Pa=float(pd["dp_Pa"][-1]),
                t_dep_end_s=float(t_dep[-1]), wall_s=study_run.wall_seconds(series))


def main(argv):
    P = parse_args(ARGS, argv)
    if not P["scene"]:
        raise CalibrationError("scene= is needed (a dtb scene file with a [calibration] section)")
    try:
        S = scene_file.load(P["scene"])
    except scene_file.SceneFileError as e:
        raise CalibrationError(str(e))
    if "calibration" not in S:
        raise CalibrationError(f"{P['scene']} has no [calibration] section (what to vary, over which values and seeds)")
    C = dict(S["calibration"])
    if P["values"]:
        C["values"] = _numbers(P["values"], "values")
    if P["seeds"]:
        C["seeds"] = _numbers(P["seeds"], "seeds", integer=True)
    if len(C["values"]) < 2 or min(C["values"]) <= 0 or len(C["seeds"]) < 2:
        raise CalibrationError(f"values = {C['values']} (at least 2, > 0) and seeds = {C['seeds']} (at least 2: the "
                               "interval comes from their spread) do not make a profile")
    if not 0 < P["tolerance"] < 1:
        raise CalibrationError(f"tolerance = {P['tolerance']} must be in (0, 1) (relative to the target B)")
    target = P["target"] or S["seed_fit"]["B"]
    out = os.path.abspath(P["out"] or os.path.join("runs", "dtb_calibrate_" + os.path.splitext(os.path.basename(P["scene"]))[0]))
    os.makedirs(out, exist_ok=True)
    P["S"], P["scene"] = S, os.path.abspath(P["scene"])
    rec_path = os.path.join(out, "calibration.json")
    rec = json.load(open(rec_path)) if os.path.exists(rec_path) else {}
    # more values or seeds extend a profile; another parameter, surrogate or scene is another calibration
    same = ("parameter", "scale", "fixed")
    old = rec.get("calibration")
    if (old is not None and any(old[k] != C[k] for k in same)) or rec.get("scene_data", S) != S:
        raise CalibrationError(f"{rec_path} holds a calibration of other settings ({', '.join(same)} or the scene): "
                               f"remove {out} or choose another out=")
    rec.update(calibration=C, scene=P["scene"], scene_data=S, target_B=target, tolerance=P["tolerance"])
    runs = rec.setdefault("evaluations", {})
    n_before = len(runs)
    key = C["parameter"]
    t0 = time.time()

    def measure(values):
        prof = {}
        for v in values:
            for seed in C["seeds"]:
                k = f"{key}={v:g} / seed {seed}"
                if k not in runs:
                    runs[k] = dict(value=v, seed=seed, **evaluate(P, C, evaluation_folder(out, key, v, seed), v, seed))
                    print(f"dtb_calibrate: {k}: B = {runs[k]['B']:.4g} ({runs[k]['reading']}), {runs[k]['wall_s']:.0f} s",
                          flush=True)
                    write_json(rec_path, rec, indent=1)
                prof.setdefault(v, []).append(runs[k]["B"])
        return prof

    profile = measure(C["values"])
    rec["profile"] = {f"{v:g}": dict(zip(("mean", "half95"), interval95(b)), seeds=b) for v, b in sorted(profile.items())}
    readings = sorted({r["reading"] for r in runs.values()})
    try:
        p, (lo, hi), monotone = solve(profile, target)
    except ValueError as e:
        rec["result"] = dict(found=False, why=str(e))
    else:
        check = measure([p])[p]
        mean, half = interval95(check)
        ok = abs(mean - half - target) <= P["tolerance"] * target and abs(mean + half - target) <= P["tolerance"] * target
        rec["result"] = dict(found=True, value=p, interval95=[lo, hi], monotone=monotone, check_B=mean, check_half95=half,
                             check_seeds=check, within_tolerance=bool(ok))
    ev = list(runs.values())
    ran = len(ev) - n_before   # a call that only reads what is kept leaves the last measuring call's time
    rec["cost"] = dict(evaluations=len(ev), wall_s_total=float(sum(r["wall_s"] for r in ev)),
                       wall_s_max=float(max(r["wall_s"] for r in ev)),
                       wall_s_this_command=time.time() - t0 if ran else rec.get("cost", {}).get("wall_s_this_command"))
    rec["readings"] = readings
    res = rec["result"]
    if res.get("within_tolerance") and P["write"]:
        note = (f"make dtb-calibrate {time.strftime('%Y-%m-%d')}: B = {res['check_B']:.4g} +- {res['check_half95']:.2g} "
                f"(95%, seeds {C['seeds']}) against {target:.4g}, surrogate [scales.{C['scale']}]"
                + (f" with {' '.join(C['fixed'])}" if C["fixed"] else ""))
        fixed = {x.split("=", 1)[0]: float(x.split("=", 1)[1]) for x in C["fixed"]}
        scene_file.write_calibrated(P["scene"], {**fixed, key: res["value"]}, note)
        res["written_to"] = P["scene"]
    write_json(rec_path, rec, indent=1)
    report(out, rec)
    return rec


def resolution(rec):
    """What counting allows the surrogate (bench/dp_per_rest.json, if it measured this scene and
    surrogate; else None): at the target B the piece's dp grows at c A, i.e. c A / (dp per crystal at
    rest) crystals coming to rest per second; a run of the surrogate's flow time holds that many times
    its length, against the events per seed an interval within the tolerance needs from the seeds."""
    path = os.path.join(REPO, "bench", "dp_per_rest.json")
    C = rec["calibration"]
    if not os.path.exists(path):
        return None
    b = json.load(open(path))
    if (os.path.basename(b["scene"]) != os.path.basename(rec["scene"]) or b["surrogate"]["scale"] != C["scale"]
            or b["surrogate"]["fixed"] != C["fixed"]):
        return None
    S, s = rec["scene_data"], b["summary"]
    R = scene_file.scale(S, C["scale"])
    rests = rec["target_B"] / rate_as_B(1.0, S["seed_fit"]["t_fit"]) * s["clean_dp_Pa"] / s["dp_per_crystal_Pa"]
    need = events_for_interval(rec["tolerance"], len(C["seeds"]))
    ev = list(rec["evaluations"].values())
    per_flow = sorted(e["wall_s"] / float(scene_file.flow_time(R, e["t_dep_end_s"])) for e in ev)
    return dict(rests_per_s=rests, events_in_run=rests * R["t_end"], events_needed=need, flow_needed_s=need / rests,
                hours_needed=need / rests * per_flow[len(per_flow) // 2] / 3600 if per_flow else None,
                dp_per_crystal_Pa=s["dp_per_crystal_Pa"])


def report(out, rec):
    """report.md and profile.png beside calibration.json."""
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    C, res, target = rec["calibration"], rec["result"], rec["target_B"]
    vs = sorted(float(v) for v in rec["profile"])
    mean = [rec["profile"][f"{v:g}"]["mean"] for v in vs]
    half = [rec["profile"][f"{v:g}"]["half95"] for v in vs]
    fig, ax = plt.subplots(figsize=(6, 4))
    ax.errorbar(vs, mean, yerr=half, fmt="o-", capsize=3, label=f"surrogate [scales.{C['scale']}], 95% over seeds {C['seeds']}")
    ax.axhline(target, color="k", ls="--", label=f"target B = {target:.3g}")
    if res.get("found"):
        ax.errorbar([res["value"]], [res["check_B"]], yerr=[res["check_half95"]], fmt="s", color="C3", capsize=3,
                    label="check at the crossing")
    ax.set_xscale("log")
    ax.set_yscale("symlog", linthresh=target / 10)
    ax.set(xlabel=C["parameter"], ylabel="B (A fixed to the run's clean dp)", title="make dtb-calibrate: profile of B")
    ax.legend(fontsize=7)
    fig.tight_layout()
    fig.savefig(os.path.join(out, "profile.png"), dpi=120)
    plt.close(fig)
    rows = "\n".join(f"| {v:g} | {m:.4g} | {h:.2g} | {', '.join(f'{b:.3g}' for b in rec['profile'][f'{v:g}']['seeds'])} |"
                     for v, m, h in zip(vs, mean, half))
    if res.get("found"):
        verdict = (f"The profile's seed mean meets the target at {C['parameter']} = {res['value']:.4g} (95% interval "
                   f"{res['interval95']}). Checked there: B = {res['check_B']:.4g} +- {res['check_half95']:.2g}; "
                   + ("within" if res["within_tolerance"] else "**not** within")
                   + f" {100 * rec['tolerance']:g}% of the target"
                   + (f": written to {res['written_to']}." if res.get("written_to") else ": nothing written to the scene."))
    else:
        verdict = f"**No calibration**: {res['why']}. Nothing written to the scene."
    r2 = [(k, e["R2"]) for k, e in rec["evaluations"].items() if e.get("R2") is not None]
    shape = "" if not r2 else ("\nR2 of each \"fit\" reading (its shape; a dp that steps up within a transit and stays "
                               "meets a B with R2 below 0): " + ", ".join(f"{k}: {x:.3g}" for k, x in r2) + "\n")
    z = resolution(rec)
    resolved = "" if z is None else f"""
Resolution (`bench/dp_per_rest.json`): one crystal at rest on this piece's wall adds {z['dp_per_crystal_Pa']:.3g} Pa, so
the target B is {z['rests_per_s']:.3g} crystals coming to rest per second here; a surrogate run holds {z['events_in_run']:.3g}
of them, against the {z['events_needed']:.0f} per seed that a 95% interval within {100 * rec['tolerance']:g}% needs from
{len(C['seeds'])} seeds (Poisson counts: scaledem/analysis/calibrate.events_for_interval). Resolving the target needs
{z['flow_needed_s']:.3g} s of flow per evaluation{'' if z['hours_needed'] is None else f", about {z['hours_needed']:.3g} h at the profile's median cost"}.
"""
    text = f"""# make dtb-calibrate: {C['parameter']} against B = {target:.4g}

Scene `{rec['scene']}`, surrogate `[scales.{C['scale']}]` with {', '.join(f'`{x}`' for x in C['fixed']) or 'no fixed entries'};
B read as `{', '.join(rec['readings'])}` (scaledem/analysis/calibrate.growth_B: "fit" is A t^(B t) fitted on t_dep up to the seed's
t_fit with A the run's own clean dp; "late rate" is a run too short for that: its dp slope over the last 40% over A, as the
B of a linear rise at that rate, the way the seed's B is a rate of 3.2e-3 /s). A calibrated value is a calibration, not
a result.

| {C['parameter']} | B (seed mean) | 95% half-width | per seed |
|---|---|---|---|
{rows}

{verdict}
{shape}{resolved}
Cost: {rec['cost']['evaluations']} evaluations, {rec['cost']['wall_s_total'] / 60:.1f} min of run loops, the longest
{rec['cost']['wall_s_max'] / 60:.1f} min (issue 15's budget: 10 min each, 2 h in all).
"""
    with open(os.path.join(out, "report.md"), "w") as fh:
        fh.write(text)
    print(f"dtb_calibrate: {out}/report.md: {verdict}")


if __name__ == "__main__":
    main(sys.argv[1:])
