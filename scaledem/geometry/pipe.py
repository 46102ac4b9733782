"""A straight pipe along +x (scene section [geometry.pipe]): the smallest study geometry."""
from scaledem.geometry import registry
from scaledem.geometry.tube import Straight, SweptConduit
from scaledem.schema import COUNT, POSITIVE

# [geometry.pipe] (yade_scripts/scenes/pipe.toml)
SCHEMA = {"diameter": POSITIVE, "length": POSITIVE, "n_core": COUNT, "n_ring": COUNT, "cell_length": POSITIVE,
          "segments": COUNT}
registry.register("pipe", SCHEMA, module=__name__)


def pipe(g, flow_rate, length=None):
    """The pipe of section g ([geometry.pipe]) carrying flow_rate [m3/s]."""
    L = length if length is not None else g["length"]
    return SweptConduit(Straight(L), g["diameter"], flow_rate, g["n_core"], g["n_ring"], g["cell_length"],
                        g["segments"])
