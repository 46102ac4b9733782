"""The smallest study scene: crystals carried through a straight pipe (scene file
yade_scripts/scenes/pipe.toml), on the shared study machinery.

    bin/yade -n -x yade_scripts/pipe.py scene=yade_scripts/scenes/pipe.toml out=runs/pipe n_procs=2
"""
import os
import sys

sys.path.insert(0, os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
from geometry.pipe import pipe  # noqa: E402
from yade_scripts.study import Study  # noqa: E402



def geometry(study):
    """The pipe of the study's scene and scale (no run.json entries of its own)."""
    return pipe(study.scene["geometry"]["pipe"], study.flow_rate, length=study.scale["length"]), {}


if __name__ == "__main__":
    study = Study("pipe", default_scene="yade_scripts/scenes/pipe.toml")
    study.run(*study.build(geometry))
