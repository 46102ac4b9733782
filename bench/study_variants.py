"""The harness for speed/accuracy trades of a study (DTB accelerations now, the acceleration ladder
later): runs a study runner with one set of overrides per variant and several seeds, and compares
each variant with the reference seed by seed. Wall time is the run loop's (run.json
wall_seconds_this_run: no start-up, no precursor); a speed ratio is reported only for variants
that do the same work as the reference (same simulated time and injected mass), others get None.
    from bench.study_variants import compare
    rows = compare("yade_scripts/dtb.py", variants, seeds=(1, 2, 3), common=["t_end=6e-4"])"""
import json
import os
import subprocess
import tempfile

from bench.stats import spread
from scaledem.foamio.foam_fields import read_csv

REPO = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))


def run_study(runner, out, args):
    """One study run; returns its figures (adhered fraction, dp rise per injected ug, loop wall time)."""
    cmd = [os.path.join(REPO, "bin", "yade"), "-n", "-x", os.path.join(REPO, runner), f"out={out}", *args]
    p = subprocess.run(cmd, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
    if p.returncode != 0:
        raise SystemExit(f"{' '.join(cmd)} failed:\n{p.stdout[-3000:]}")
    s = read_csv(os.path.join(out, "series.csv"))
    dp = read_csv(os.path.join(out, "case", "postProcessing", "pressureDrop.csv"))["dp_Pa"]
    with open(os.path.join(out, "run.json")) as fh:
        run = json.load(fh)
    inj_ug = 1e9 * float(s["injected_mass_kg"][-1])
    res = dict(wall_s=float(run["wall_seconds_this_run"]), injected_ug=inj_ug, t_end=float(s["t"][-1]),
               adhered_fraction=float(s["adhered_mass_kg"][-1]) * 1e9 / inj_ug,
               dp_rise_Pa_per_ug=float((dp[-5:].mean() - dp[0]) / inj_ug), n_frozen=int(s["n_frozen"][-1]))
    for col in ("adhered_travel_median_m", "adhered_travel_p90_m", "adhered_speed_median_m_s"):
        if col in s:
            res[col] = float(s[col][-1])
    return res



def compare(runner, variants, seeds, common=(), same_work=(), extra=()):
    """variants: list of (name, [overrides]) (runner arguments: scale keys such as soften=10, or
    scene entries such as contact.mu_r=0.1); the first is the reference. same_work: names of the
    variants doing the reference's work (their speed ratio counts as a speed-up). extra: more
    figures of run_study to compare (e.g. adhered_travel_median_m)."""
    runs = {}
    with tempfile.TemporaryDirectory() as d:
        for seed in seeds:
            for name, overrides in variants:
                out = os.path.join(d, f"{len(runs)}")
                runs[name, seed] = run_study(runner, out, [*common, *overrides, f"seed={seed}"])
                print(name, seed, runs[name, seed], flush=True)
    ref = variants[0][0]
    rows = []
    for name, overrides in variants:
        row = dict(variant=name, overrides=list(overrides), seeds=list(seeds),
                   runs=[runs[name, s] for s in seeds])
        for key in ("wall_s", "adhered_fraction", "dp_rise_Pa_per_ug", "injected_ug", *extra):
            row[key] = spread([runs[name, s][key] for s in seeds])
            row[key + "_over_reference"] = spread([runs[name, s][key] / runs[ref, s][key] if runs[ref, s][key] else None
                                                   for s in seeds])
        work = name == ref or name in same_work
        row["same_work_as_reference"] = work
        row["speedup"] = spread([runs[ref, s]["wall_s"] / runs[name, s]["wall_s"] for s in seeds]) if work else None
        rows.append(row)
    return rows
