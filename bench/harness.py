"""The one bench harness: how a bench runs a study variant or a YADE script, and the one record
format every bench JSON has: the command that produced it, the commit, the date, the machine, and
spreads (median, min, max) of repeated figures. Records are written atomically; a long bench
keeps each finished run, so an interrupted one resumes where it stopped.

    rec = Record("bench/x.json", "bench/x.py", P)   # rec.runs: {key: result}; rec.data: the JSON
    rec.runs[key] = dict(series=sig7(values), ...); rec.save()
    save("bench/y.json", data, "bench/y.py", P)     # a bench that writes its record once
    figures = study_figures("yade_scripts/dtb.py", out, ["t_end=6e-4", "seed=2"])
    rows = compare("yade_scripts/dtb.py", variants, seeds=(1, 2, 3))
    result = run_yade_json("bench/contact_law_scene.py", ["n=1000"])
"""
import json
import os
import platform
import re
import statistics
import subprocess
import tempfile
import time

from scaledem import REPO
from scaledem.foamio.foam_fields import read_csv
from scaledem.study.scene_tools import write_json

# the keys every record carries (tests/test_bench_records.py checks new records have them)
PROVENANCE = ("command", "commit", "date", "machine")


def spread(values):
    """Median, min and max of the values that are not None (None if there are none)."""
    v = [x for x in values if x is not None]
    return dict(median=statistics.median(v), min=min(v), max=max(v)) if v else None


def sig7(values):
    """Values to 7 significant digits: the runs' series kept in a bench JSON stay small."""
    return [float(f"{x:.7g}") for x in values]


def command_of(script, params, runner="/usr/bin/python3"):
    """The command line that makes a record (runner: "bin/yade -n -j1 -x" for a YADE script)."""
    return f"{runner} {script} " + " ".join(f"{k}={v}" for k, v in (params or {}).items())


def _machine():
    model = ""
    try:
        with open("/proc/cpuinfo") as fh:
            model = next((line.split(":", 1)[1].strip() for line in fh if line.startswith("model name")), "")
    except OSError:
        pass
    return f"{platform.system()} {platform.machine()}, {os.cpu_count()} cores, {model}".strip(", ")


def _commit():
    git = ["git", "-C", REPO]
    head = subprocess.run(git + ["rev-parse", "--short", "HEAD"], stdout=subprocess.PIPE, stderr=subprocess.DEVNULL,
                          text=True).stdout.strip() or "unknown"
    dirty = subprocess.run(git + ["status", "--porcelain", "--untracked-files=no"], stdout=subprocess.PIPE,
                           stderr=subprocess.DEVNULL, text=True).stdout.strip()
    return head + ("+uncommitted" if dirty else "")


def provenance(script, params, runner="/usr/bin/python3"):
    """command, commit, date and machine of a record made now by script with params."""
    return dict(command=command_of(script, params, runner).strip(), commit=_commit(),
                date=time.strftime("%Y-%m-%dT%H:%M:%SZ", time.gmtime()), machine=_machine())


def save(path, data, script, params=None, indent=1, runner="/usr/bin/python3"):
    """Writes the record data (with its provenance first) to path (relative to the repository or
    absolute), atomically; returns the record."""
    rec = dict(provenance(script, params, runner), **{k: v for k, v in data.items() if k not in PROVENANCE})
    write_json(os.path.join(REPO, path), rec, indent=indent)
    return rec


class Record:
    """A record that keeps every finished run (`runs`) across calls: an extended or resumed bench is
    often called with other arguments, so every call that saved runs stays named in `commands`."""

    def __init__(self, path, script, params, one_line=False):
        """one_line: the runs keep time series (one line, not one per number)."""
        self.path, self.script, self.params = path, script, params
        self.one_line = one_line
        full = os.path.join(REPO, path)
        self.data = json.load(open(full)) if os.path.exists(full) else {}
        self.command = command_of(script, params).strip()
        self.runs = self.data.setdefault("runs", {})

    def save(self):
        calls = self.data.setdefault("commands", [self.data["command"]] if "command" in self.data else [])
        if self.command not in calls:
            calls.append(self.command)
        self.data = save(self.path, self.data, self.script, self.params, indent=None if self.one_line else 1)
        self.runs = self.data["runs"]


def run_checked(cmd):
    """Runs a study command; returns None, or the capture model's validity message if it stopped
    there (its outputs are kept: the bench measures what it reached); any other failure ends the
    bench with the log's tail."""
    p = subprocess.run(cmd, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
    if p.returncode == 0:
        return None
    m = re.search(r"(\[contact\] model = \"capture\" is not valid at t = \S+ s[^\n]*)", p.stdout)
    if not m:
        raise SystemExit(f"{' '.join(cmd)} failed:\n{p.stdout[-3000:]}")
    return m.group(1)


def study_figures(runner, out, args):
    """One study run of runner (yade_scripts/<scene>.py) into out; returns its figures: adhered
    fraction, dp rise per injected ug, the run loop's wall time (run.json wall_seconds_this_run:
    no start-up, no precursor)."""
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
    """Speed/accuracy of study variants, seed by seed against the first. variants: list of (name,
    [overrides]) (runner arguments: scale keys such as soften=10, or scene entries such as
    contact.mu_r=0.1). same_work: names of the variants doing the reference's work (same
    simulated time and injected mass): only their speed ratio is a speed-up, others get None.
    extra: more figures of study_figures to compare (e.g. adhered_travel_median_m)."""
    runs = {}
    with tempfile.TemporaryDirectory() as d:
        for seed in seeds:
            for name, overrides in variants:
                out = os.path.join(d, f"{len(runs)}")
                runs[name, seed] = study_figures(runner, out, [*common, *overrides, f"seed={seed}"])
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


def run_yade_json(script, args):
    """Runs a YADE script (one thread, no GUI) that writes its results to out=<file.json>; returns them."""
    with tempfile.TemporaryDirectory() as d:
        out = os.path.join(d, "r.json")
        cmd = [os.path.join(REPO, "bin", "yade"), "-n", "-j1", "-x", os.path.join(REPO, script), *args, f"out={out}"]
        p = subprocess.run(cmd, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
        if p.returncode != 0:
            raise SystemExit(f"{' '.join(cmd)} failed (exit {p.returncode}):\n{p.stdout[-3000:]}")
        with open(out) as fh:
            return json.load(fh)
