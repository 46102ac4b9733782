"""Runs a YADE script (one thread, no GUI) that writes its results to out=<file.json>; returns them.
Shared by the bench drivers."""
import json
import os
import subprocess
import tempfile

REPO = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))


def run_yade_json(script, args):
    with tempfile.TemporaryDirectory() as d:
        out = os.path.join(d, "r.json")
        cmd = [os.path.join(REPO, "bin", "yade"), "-n", "-j1", "-x", os.path.join(REPO, script), *args, f"out={out}"]
        p = subprocess.run(cmd, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
        if p.returncode != 0:
            raise SystemExit(f"{' '.join(cmd)} failed (exit {p.returncode}):\n{p.stdout[-3000:]}")
        with open(out) as fh:
            return json.load(fh)
