"""The DTB capillary: a helical tube (scene section [geometry.coil]) with its wall regions
(arc-length segment x inner/outer side of the coil) and the laminar curved-pipe correlation."""
import math

from scaledem.geometry import registry
from scaledem.geometry.tube import Helix, SweptConduit
from scaledem.schema import COUNT, POSITIVE

# [geometry.coil] (yade_scripts/scenes/dtb_case_*.toml)
SCHEMA = {"inner_diameter": POSITIVE, "coil_diameter": POSITIVE, "pitch": POSITIVE, "length": POSITIVE,
          "n_core": COUNT, "n_ring": COUNT, "cell_length": POSITIVE, "segments": COUNT}
registry.register("coil", SCHEMA, module=__name__)


def coil(g, flow_rate, length=None):
    """The coil of section g ([geometry.coil]) carrying flow_rate [m3/s]; length overrides the
    section's (a run at a smaller scale)."""
    L = length if length is not None else g["length"]
    return SweptConduit(Helix(g["coil_diameter"], g["pitch"], L), g["inner_diameter"], flow_rate, g["n_core"],
                        g["n_ring"], g["cell_length"], g["segments"], sides=True)


def dean_number(rho, mu, U, D, D_coil):
    """De = Re sqrt(D / D_coil)."""
    return rho * U * D / mu * math.sqrt(D / D_coil)


def white_factor(De):
    """Laminar curved-pipe friction over the straight pipe's, White (1929), 11.6 < De < 2000."""
    if not 11.6 < De < 2000:
        raise ValueError(f"White's correlation holds for 11.6 < De < 2000, got De = {De:.1f}")
    return 1.0 / (1.0 - (1.0 - (11.6 / De) ** 0.45) ** (1 / 0.45))
