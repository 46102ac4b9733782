"""The smallest study scene: crystals carried through a straight pipe (scene file
yade_scripts/scenes/pipe.toml), on the shared study machinery.

    bin/yade -n -x yade_scripts/pipe.py scene=yade_scripts/scenes/pipe.toml out=runs/pipe n_procs=2
"""

from scaledem.geometry.pipe import pipe
from scaledem.study.study import Study


def geometry(study):
    """The pipe of the study's scene and scale (no run.json entries of its own)."""
    return pipe(study.scene["geometry"]["pipe"], study.flow_rate, length=study.scale["length"]), {}


if __name__ == "__main__":
    study = Study("pipe", default_scene="yade_scripts/scenes/pipe.toml")
    study.run(*study.build(geometry))
