"""What the DTB accelerations cost in accuracy: short runs (case I, 5 mm coil) changing one factor
at a time against the stiffest affordable reference (softening 4, injection x5): softening 10
(the default; the same work, so its speed ratio is a speed-up) and the injection factor 2 and
10 (other work: more or fewer crystals, so no speed-up is claimed). Several seeds, spread shown.
Harness: bench/study_variants.py. Writes bench/dtb_accelerations.json.
    /usr/bin/python3 bench/dtb_accelerations.py [t_end=6e-4] [seeds=1,2,3]"""
import os
import sys
import time

REPO = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
sys.path.insert(0, REPO)
from bench.harness import compare, save  # noqa: E402
from scaledem.study.scene_tools import parse_args  # noqa: E402

P = parse_args(dict(t_end=6e-4, seeds="1,2,3"))
VARIANTS = [("reference (soften 4, injection 5)", ["soften=4", "injection=5"]),
            ("soften 10", ["soften=10", "injection=5"]),
            ("injection 2", ["soften=4", "injection=2"]),
            ("injection 10", ["soften=4", "injection=10"])]
rows = compare("yade_scripts/dtb.py", VARIANTS, [int(s) for s in str(P["seeds"]).split(",")],
               common=[f"t_end={P['t_end']}"], same_work=["soften 10"])
save(os.path.join(REPO, "bench", "dtb_accelerations.json"), dict(date=time.strftime("%Y-%m-%dT%H:%M:%SZ", time.gmtime()),
                   scene="yade_scripts/scenes/dtb_case_I.toml, scale default, 1 fluid rank; wall time = the run loop",
                   rows=rows), "bench/dtb_accelerations.py", P)
