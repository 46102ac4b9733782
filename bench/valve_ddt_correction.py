"""Does the clean valve flow depend on the fluid step? (issue 16: the paper scale's settling cost)
Our solver alone on the coarse 45 deg sector (mesh factor 2) at the printed rate: the study's
precursor (40 s at 0.1 s), then 0.5 s at the run's step 3.125e-4 s, with the face flux's
time-derivative correction of OpenFOAM ("openfoam": fvc::ddtCorr, a limited coefficient) and at
coefficient 1 ("full"). Per variant: dp at the precursor's end, its spread over the last quarter
(the laminar flow's own unsteadiness), dp at the first step after the change, the steps until dp
stays within that spread of the final value, dp after 0.5 s, wall time. Resumes (runs kept).
Writes bench/valve_ddt_correction.json.
    /usr/bin/python3 bench/valve_ddt_correction.py [variants=openfoam,full] [settle=0.5]"""
import os
import sys
import tempfile
import time

import numpy as np

REPO = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
sys.path.insert(0, REPO)
from bench.harness import Record, sig7  # noqa: E402
from scaledem.coupling import yadefoam  # noqa: E402
from scaledem.geometry.valve import Valve, coarsened  # noqa: E402
from scaledem.study import scene_file  # noqa: E402
from scaledem.study.scene_tools import parse_args  # noqa: E402

SCENE = os.path.join(REPO, "yade_scripts", "scenes", "ssv.toml")


def main():
    P = parse_args(dict(variants="openfoam,full", settle=0.5), sys.argv[1:])
    S = scene_file.load(SCENE)
    N, R = S["numerics"], S["scales"]["default"]
    rec = Record("bench/valve_ddt_correction.json", "bench/valve_ddt_correction.py", P)
    pre_dt, run_dt = N["precursor_dt"], R["fluid_dt"]
    n_pre, n_settle = int(round(N["precursor"] / pre_dt)), int(round(P["settle"] / run_dt))
    rec.data.update(precursor_s=N["precursor"], precursor_dt_s=pre_dt, run_dt_s=run_dt, settle_s=P["settle"])
    geo = Valve(coarsened(S["geometry"]["valve"], 2.0), flow_rate=scene_file.flow_rate(S))
    for name in P["variants"].split(","):
        if name in rec.runs:
            continue
        with tempfile.TemporaryDirectory() as case:
            t0 = time.time()
            dp = yadefoam.clean_flow_with_settle(case, geo, S["fluid"]["rho"], S["fluid"]["mu"], pre_dt, n_pre,
                                                 (run_dt, n_settle), tol=N["solver_tol"],
                                                 ddt_corr=scene_file.DDT_CORRECTIONS[name])
            wall = time.time() - t0
        pre, after = dp[:n_pre], dp[n_pre:]
        spread = float(np.ptp(pre[-n_pre // 4:]))
        off = np.abs(after - after[-1]) > spread
        within = int(np.nonzero(off)[0][-1] + 1) if off.any() else 0   # steps until dp stays within the spread
        rec.runs[name] = dict(coefficient=scene_file.DDT_CORRECTIONS[name], dp_precursor_end_Pa=float(pre[-1]),
                              dp_precursor_last_quarter_spread_Pa=spread, dp_first_step_after_Pa=float(after[0]),
                              steps_until_within_spread=within, dp_after_settle_Pa=float(after[-1]), wall_s=wall,
                              dp_after_every_step_first_20=sig7(after[:20]), dp_after_every_50_steps=sig7(after[::50]))
        rec.save()
        print(f"{name}: dp {pre[-1]:.4g} Pa at the precursor's end, {after[0]:.4g} Pa one step after the change, "
              f"within the flow's own spread ({spread:.2g} Pa) of {after[-1]:.4g} Pa after {within} steps; {wall:.0f} s",
              flush=True)


if __name__ == "__main__":
    main()
