"""What the DTB accelerations cost in accuracy: short runs (0.6 ms, case I, 5 mm coil) with the
softening and the injection factor varied, against the stiffest affordable reference
(softening 4). Per run: adhered fraction of the injected mass, pressure rise per injected
microgram, wall time; ratios to the reference. Writes bench/dtb_accelerations.json.
    /usr/bin/python3 bench/dtb_accelerations.py [t_end=6e-4]"""
import json
import os
import subprocess
import sys
import tempfile
import time

REPO = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
sys.path.insert(0, REPO)
from postproc.foam_fields import read_csv  # noqa: E402
from yade_scripts.scene_tools import parse_args  # noqa: E402

P = parse_args(dict(t_end=6e-4))
RUNS = [("reference", 4.0, 5.0), ("default (soften 10)", 10.0, 5.0), ("injection x2", 10.0, 2.0), ("injection x10", 10.0, 10.0)]
rows = []
with tempfile.TemporaryDirectory() as d:
    for name, soften, inj in RUNS:
        out = os.path.join(d, name.split()[0])
        t0 = time.time()
        cmd = [os.path.join(REPO, "bin", "yade"), "-n", "-x", os.path.join(REPO, "yade_scripts", "dtb.py"),
               f"out={out}", f"t_end={P['t_end']}", f"soften={soften}", f"injection={inj}"]
        p = subprocess.run(cmd, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
        if p.returncode != 0:
            raise SystemExit(f"{' '.join(cmd)} failed:\n{p.stdout[-3000:]}")
        s = read_csv(os.path.join(out, "series.csv"))
        dp = read_csv(os.path.join(out, "case", "postProcessing", "pressureDrop.csv"))["dp_Pa"]
        inj_ug = 1e9 * s["injected_mass_kg"][-1]
        rows.append(dict(run=name, soften=soften, injection=inj, wall_s=time.time() - t0,
                         adhered_fraction=float(s["adhered_mass_kg"][-1] / s["injected_mass_kg"][-1]),
                         dp_rise_Pa_per_ug=float((dp[-5:].mean() - dp[0]) / inj_ug), injected_ug=inj_ug))
        print(rows[-1], flush=True)
ref = rows[0]
for r in rows:
    for k in ("adhered_fraction", "dp_rise_Pa_per_ug"):
        r[k + "_over_reference"] = r[k] / ref[k]
    r["speed_over_reference"] = ref["wall_s"] / r["wall_s"]
with open(os.path.join(REPO, "bench", "dtb_accelerations.json"), "w") as fh:
    json.dump(dict(command="/usr/bin/python3 bench/dtb_accelerations.py " + " ".join(f"{k}={v}" for k, v in P.items()),
                   date=time.strftime("%Y-%m-%dT%H:%M:%SZ", time.gmtime()), rows=rows), fh, indent=1)
