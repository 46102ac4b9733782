"""Post-capture travel of crystals on the wall in the DTB flow, with and without rolling
resistance: how far an adhered crystal moves after it is first seen adhered (median and 90th
percentile over the adhered crystals at the end), its speed, and what rolling friction changes
in the adhered fraction and the pressure rise. Case I, default scale, one factor (contact.mu_r)
changed against mu_r = 0, several seeds. Harness: bench/study_variants.py. Writes
bench/rolling_travel.json.
    /usr/bin/python3 bench/rolling_travel.py [t_end=6e-4] [seeds=1,2]"""
import os
import sys
import time

REPO = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
sys.path.insert(0, REPO)
from bench.harness import compare, save  # noqa: E402
from scaledem.study.scene_tools import parse_args  # noqa: E402

P = parse_args(dict(t_end=6e-4, seeds="1,2"))
VARIANTS = [("mu_r 0 (rolls freely)", ["contact.mu_r=0.0"]), ("mu_r 0.1", ["contact.mu_r=0.1"]),
            ("mu_r 0.3", ["contact.mu_r=0.3"])]
rows = compare("yade_scripts/dtb.py", VARIANTS, [int(s) for s in str(P["seeds"]).split(",")],
               common=[f"t_end={P['t_end']}"], same_work=[v[0] for v in VARIANTS[1:]],
               extra=("adhered_travel_median_m", "adhered_travel_p90_m", "adhered_speed_median_m_s"))
save(os.path.join(REPO, "bench", "rolling_travel.json"), dict(date=time.strftime("%Y-%m-%dT%H:%M:%SZ", time.gmtime()),
                   scene="yade_scripts/scenes/dtb_case_I.toml, scale default, 1 fluid rank; travel = distance from "
                         "where a crystal was first seen adhered (outputs every 0.2 ms) to where it is at the end",
                   rows=rows), "bench/rolling_travel.py", P)
