"""Accuracy of each drag voidage closure in a fixed FCC bed (eps = 0.449), the fluid's pressure
gradient over Ergun's (1952) and over the lattice-Boltzmann random-array drag of Beetstra et al.
(2007) at 4 superficial Reynolds numbers: the packed-bed test harness (tests/test_fluid.run_bed)
with voidage none, DiFelice and Gidaspow. Writes bench/closures_vs_ergun.json.
    /usr/bin/python3 bench/closures_vs_ergun.py"""
import os
import sys
import tempfile
import time

REPO = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
sys.path.insert(0, REPO)
sys.path.insert(0, os.path.join(REPO, "tests"))
from bench.harness import save  # noqa: E402
from references import beetstra_gradient, ergun_gradient  # noqa: E402
from test_fluid import BED, run_bed  # noqa: E402

rows = []
with tempfile.TemporaryDirectory() as d:
    for closure in ("none", "DiFelice", "Gidaspow"):
        for Re in (0.5, 5, 20, 50):
            eps, Us, dp, F, A, L = run_bed(os.path.join(d, f"{closure}{Re}"), Re, voidage=closure)
            args = (eps, Us, BED["rho"], BED["mu"], BED["d"])
            rows.append(dict(voidage=closure, Re_s=Re, eps=eps, dp_over_ergun=dp[-1] / L / ergun_gradient(*args),
                             dp_over_beetstra=dp[-1] / L / beetstra_gradient(*args)))
            print(rows[-1], flush=True)
save(os.path.join(REPO, "bench", "closures_vs_ergun.json"), dict(date=time.strftime("%Y-%m-%dT%H:%M:%SZ", time.gmtime()), rows=rows), "bench/closures_vs_ergun.py", {})
