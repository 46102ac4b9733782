"""What the long benches share: a JSON record that keeps every finished run, so an interrupted
bench resumes where it stopped (written atomically after each run), and a study run that may stop
itself when the capture model leaves its validity (outputs kept: the bench measures what it reached).
    rec = Record("bench/x.json", "bench/x.py", P)       # rec.runs: {key: result}; rec.data: the whole JSON
    stopped = run_study(cmd)                             # None, or the validity message
    rec.runs[key] = dict(series=sig7(values), ...)
    rec.save()"""
import json
import os
import re
import subprocess
import time

from scaledem.study.scene_tools import write_json

REPO = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))


class Record:
    def __init__(self, path, script, params, one_line=False):
        """path: the JSON (relative to the repo or absolute); script and params make its `command`;
        one_line: the runs keep time series (one line, not one per number)."""
        self.path = os.path.join(REPO, path)
        self.one_line = one_line
        self.data = json.load(open(self.path)) if os.path.exists(self.path) else {}
        self.command = f"/usr/bin/python3 {script} " + " ".join(f"{k}={v}" for k, v in params.items())
        self.runs = self.data.setdefault("runs", {})

    def save(self):
        # every call that saved runs stays named ("commands"): an extended or resumed bench is often
        # called with other arguments (variants=...), and the last call alone hides how earlier runs were made
        calls = self.data.setdefault("commands", [self.data["command"]] if "command" in self.data else [])
        if self.command not in calls:
            calls.append(self.command)
        self.data["command"] = self.command
        self.data["date"] = time.strftime("%Y-%m-%dT%H:%M:%SZ", time.gmtime())
        write_json(self.path, self.data, indent=None if self.one_line else 1)


def sig7(values):
    """Values to 7 significant digits: the runs' series kept in a bench JSON stay small."""
    return [float(f"{x:.7g}") for x in values]


def run_study(cmd):
    """Runs a study command; returns None, or the capture model's validity message if it stopped
    there (its outputs are kept); any other failure ends the bench with the log's tail."""
    p = subprocess.run(cmd, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
    if p.returncode == 0:
        return None
    m = re.search(r"(\[contact\] model = \"capture\" is not valid at t = \S+ s[^\n]*)", p.stdout)
    if not m:
        raise SystemExit(f"{' '.join(cmd)} failed:\n{p.stdout[-3000:]}")
    return m.group(1)
