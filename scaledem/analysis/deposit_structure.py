"""How a deposit is built: each adhered crystal's gap to the wall (on the wall, in a groove or
pocket of the first layer, stacked) and how far crystals overlap one another. Both contact
models are measured by the same rule (bench/capture_vs_full.py)."""
import numpy as np

from scaledem.geometry.triangles import triangle_distance

# gap to the wall over d: on the wall, first-layer grooves/pockets (a crystal on two or three
# touching wall crystals sits at 0.82-0.87 d), on top of one, higher
GAP_BINS = (-1.0, 0.05, 0.5, 0.95, 1.05, 2.0, np.inf)
GAP_NAMES = ("wall", "0.05-0.5", "groove 0.5-0.95", "on top 0.95-1.05", "1.05-2", "above 2")


def wall_gaps(pos, radius, tris, chunk=64):
    """Surface gap of each sphere to the nearest wall triangle [m]."""
    pos = np.asarray(pos, float).reshape(-1, 3)
    d = [triangle_distance(pos[i:i + chunk], tris).min(1) for i in range(0, len(pos), chunk)]
    return (np.concatenate(d) if d else np.zeros(0)) - radius


def structure(deposit_pos, all_pos, diameter, tris):
    """Counts of deposit crystals per wall-gap class (GAP_NAMES) and of crystal pairs (all
    crystals) whose centres are closer than 0.99, 0.9 and 0.5 d."""
    from scipy.spatial import cKDTree
    gaps = wall_gaps(deposit_pos, diameter / 2, tris) / diameter
    counts = np.histogram(gaps, bins=GAP_BINS)[0]
    pts = np.asarray(all_pos, float).reshape(-1, 3)
    pairs = cKDTree(pts).query_pairs(0.99 * diameter, output_type="ndarray") if len(pts) else np.zeros((0, 2), int)
    dist = np.linalg.norm(pts[pairs[:, 0]] - pts[pairs[:, 1]], axis=1) / diameter if len(pairs) else np.zeros(0)
    return dict(wall_gap_classes=dict(zip(GAP_NAMES, (int(c) for c in counts))),
                pairs_closer_than={"0.99d": int(len(dist)), "0.9d": int((dist < 0.9).sum()), "0.5d": int((dist < 0.5).sum())})
