"""The clean valve's pressure drop (issue 16): our solver alone from the annular inlet profile, the
precursor's step, to `t_end` of flow, for the sector at three mesh resolutions (mesh_factor 1 =
6/3 mm tets, 2, 3), a 90 deg sector and the whole valve (coarse). Per variant: cells, dp at the
end, the mean and the spread (max - min) of dp over the last quarter, wall time. Targets (issue 16):
two resolutions within 5%, the 45 deg sector against the 90 deg one within 2%. The whole valve
(360x2, 130k cells) with its smoother U solver stopped on a floating-point exception at this
step (tests/test_valve.py compares it with the sector at 0.05 s steps over 1 s). Resumes (runs kept
in the JSON). Writes bench/valve_clean_flow.json.
    /usr/bin/python3 bench/valve_clean_flow.py [t_end=40] [dt=0.1] [variants=45x2,45x3,90x2,45x1]"""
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


def valve(S, sector, factor):
    g = S["geometry"]["valve"]
    return Valve(coarsened(g, factor, sector=sector),
                 flow_rate=scene_file.flow_rate(S))


def main():
    P = parse_args(dict(t_end=40.0, dt=0.1, variants="45x2,45x3,90x2,45x1"), sys.argv[1:])
    S = scene_file.load(SCENE)
    rec = Record("bench/valve_clean_flow.json", "bench/valve_clean_flow.py", P)
    rec.data.update(t_end_s=P["t_end"], dt_s=P["dt"], flow_rate_m3_s=scene_file.flow_rate(S))
    steps = int(round(P["t_end"] / P["dt"]))
    for key in P["variants"].split(","):
        if key in rec.runs:
            continue
        sector, factor = (float(x) for x in key.split("x"))
        v = valve(S, sector, factor)
        with tempfile.TemporaryDirectory() as case:
            t0 = time.time()
            dp = yadefoam.clean_flow(case, v, S["fluid"]["rho"], S["fluid"]["mu"], P["dt"], steps, timeout=7200)
            wall = time.time() - t0
        last = dp[-max(1, len(dp) // 4):]
        rec.runs[key] = dict(sector_deg=sector, mesh_factor=factor, cells=v.n_cells, dp_end_Pa=float(dp[-1]),
                             dp_last_quarter_mean_Pa=float(last.mean()), dp_last_quarter_spread_Pa=float(np.ptp(last)),
                             wall_s=wall, dp_every_10_steps=sig7(dp[::10]))
        rec.save()
        print(f"{key}: {v.n_cells} cells, dp {dp[-1]:.4g} Pa (last quarter {last.mean():.4g} +- {np.ptp(last) / 2:.2g}), "
              f"{wall:.0f} s", flush=True)
    r = rec.runs
    if "45x2" in r and "45x1" in r:
        rec.data["resolution_1_vs_2"] = r["45x2"]["dp_last_quarter_mean_Pa"] / r["45x1"]["dp_last_quarter_mean_Pa"] - 1
    if "45x2" in r and "45x3" in r:
        rec.data["resolution_2_vs_3"] = r["45x3"]["dp_last_quarter_mean_Pa"] / r["45x2"]["dp_last_quarter_mean_Pa"] - 1
    if "45x2" in r and "90x2" in r:
        rec.data["sector_45_vs_90"] = r["45x2"]["dp_last_quarter_mean_Pa"] / r["90x2"]["dp_last_quarter_mean_Pa"] - 1
    if "45x2" in r and "360x2" in r:
        rec.data["sector_45_vs_360"] = r["45x2"]["dp_last_quarter_mean_Pa"] / r["360x2"]["dp_last_quarter_mean_Pa"] - 1
    rec.save()


if __name__ == "__main__":
    main()
