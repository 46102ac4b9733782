"""A finished study run's outputs (scaledem/study/study.py writes them): run.json, series.csv,
regions.csv; the one reader every report uses."""
import json
import os

from scaledem.foamio.foam_fields import read_csv


def load_run(folder, tool, make):
    """(run.json, series, regions) of the run in folder; `tool` and `make` name the report and the
    command that makes the run, for the messages."""
    if not os.path.exists(os.path.join(folder, "series.csv")):
        raise SystemExit(f"{tool}: {folder}/series.csv not found (run {make} first)")
    if not os.path.exists(os.path.join(folder, "run.json")):
        raise SystemExit(f"{tool}: {folder}/run.json not found: the run did not finish ({make} RESUME=1 continues it)")
    with open(os.path.join(folder, "run.json")) as fh:
        run = json.load(fh)
    return run, read_csv(os.path.join(folder, "series.csv")), read_csv(os.path.join(folder, "regions.csv"))


def write_report(folder, text, res):
    """report.md (text) and report.json (res) of a run folder."""
    with open(os.path.join(folder, "report.md"), "w") as fh:
        fh.write(text)
    with open(os.path.join(folder, "report.json"), "w") as fh:
        json.dump(res, fh, indent=1)


def wall_seconds(series):
    """Wall time of a run over all its segments [s]: each resume restarts series' wall_s, so the
    total is the sum of each segment's last value (pauses within a segment count)."""
    w = series["wall_s"]
    return float(sum(w[i] for i in range(len(w)) if i == len(w) - 1 or w[i + 1] < w[i]))
