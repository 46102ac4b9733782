"""What the near-wall physics switches change in the DTB (issue 11, item 4): the fluid velocity
interpolated to the crystal (forces.fluid_velocity = cellPoint) and, on top, the wall-corrected
drag (forces.wall_correction = FaxenBrenner), each against the cell-centre velocity with free
drag (the scene's default before issue 11; all three set explicitly): adhered fraction, dp rise per injected microgram and the loop's wall time.
Case I, default scale, several seeds. Harness: bench/study_variants.py. Writes
bench/near_wall.json.
    /usr/bin/python3 bench/near_wall.py [t_end=6e-4] [seeds=1,2]"""
import os
import sys
import time

REPO = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
sys.path.insert(0, REPO)
from bench.harness import compare, save  # noqa: E402
from scaledem.study.scene_tools import parse_args  # noqa: E402

P = parse_args(dict(t_end=6e-4, seeds="1,2"))
VARIANTS = [("cell-centre velocity, free drag", ["forces.fluid_velocity=cell", "forces.wall_correction=none"]),
            ("interpolated velocity (cellPoint)", ["forces.fluid_velocity=cellPoint", "forces.wall_correction=none"]),
            ("interpolated velocity + wall-corrected drag (the scene's default since issue 11)",
             ["forces.fluid_velocity=cellPoint", "forces.wall_correction=FaxenBrenner"])]
rows = compare("yade_scripts/dtb.py", VARIANTS, [int(s) for s in str(P["seeds"]).split(",")],
               common=[f"t_end={P['t_end']}"], same_work=[v[0] for v in VARIANTS[1:]])
save(os.path.join(REPO, "bench", "near_wall.json"), dict(date=time.strftime("%Y-%m-%dT%H:%M:%SZ", time.gmtime()),
                   scene="yade_scripts/scenes/dtb_case_I.toml, scale default, 1 fluid rank", rows=rows), "bench/near_wall.py", P)
