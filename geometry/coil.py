"""The DTB capillary: a helical tube built from a scene file (yade_scripts/scenes/dtb_*.toml),
with its wall regions (arc-length segment x inner/outer side of the coil)."""
import math

import numpy as np

from geometry.tube import Helix, Tube


def coil(S, length=None):
    """The coil of scene S; length overrides the scene's (a run at a smaller scale)."""
    g = S["geometry"]
    L = length if length is not None else g["length"]
    return Tube(Helix(g["coil_diameter"], g["pitch"], L), g["inner_diameter"] / 2, n_core=int(g["n_core"]),
                n_ring=int(g["n_ring"]), cell_length=g["cell_length"])


def mean_velocity(S):
    """U = Q / (pi D^2 / 4)."""
    from yade_scripts.scene_file import flow_rate
    return flow_rate(S) / (math.pi / 4 * S["geometry"]["inner_diameter"] ** 2)


def wall_regions(tube, segments):
    """(triangles (T,3,3), region name per triangle, region names in order): segment k of
    `segments` equal arc-length pieces, 'inner' (towards the coil axis) or 'outer'."""
    tris, s, side = tube.wall_triangles()
    k = np.minimum((s / tube.centreline.length * segments).astype(int), segments - 1)
    names = [f"s{kk:02d}_{'inner' if sd > 0 else 'outer'}" for kk, sd in zip(k, side)]
    order = [f"s{kk:02d}_{sd}" for kk in range(segments) for sd in ("inner", "outer")]
    return tris, names, order


def dean_number(S):
    """De = Re sqrt(D / D_coil)."""
    f, g = S["fluid"], S["geometry"]
    Re = f["rho"] * mean_velocity(S) * g["inner_diameter"] / f["mu"]
    return Re * math.sqrt(g["inner_diameter"] / g["coil_diameter"])


def white_factor(De):
    """Laminar curved-pipe friction over the straight pipe's, White (1929), 11.6 < De < 2000."""
    if not 11.6 < De < 2000:
        raise ValueError(f"White's correlation holds for 11.6 < De < 2000, got De = {De:.1f}")
    return 1.0 / (1.0 - (1.0 - (11.6 / De) ** 0.45) ** (1 / 0.45))
