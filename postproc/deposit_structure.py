"""How a deposit is built: each adhered crystal's gap to the wall (on the wall, in a groove or
pocket of the first layer, stacked) and how far crystals overlap one another. Both contact
models are measured by the same rule (bench/capture_vs_full.py)."""
import numpy as np

# gap to the wall over d: on the wall, first-layer grooves/pockets (a crystal on two or three
# touching wall crystals sits at 0.82-0.87 d), on top of one, higher
GAP_BINS = (-1.0, 0.05, 0.5, 0.95, 1.05, 2.0, np.inf)
GAP_NAMES = ("wall", "0.05-0.5", "groove 0.5-0.95", "on top 0.95-1.05", "1.05-2", "above 2")


def _segment_distance(p, a, b):
    ab = b - a
    t = np.clip(((p - a) * ab).sum(-1) / (ab * ab).sum(-1), 0, 1)
    return np.linalg.norm(p - (a + t[..., None] * ab), axis=-1)


def triangle_distance(p, tris):
    """Distance from points p (N,3) to triangles (M,3,3): (N,M)."""
    return _point_triangle(p[:, None, :], tris)


def paired_triangle_distance(p, tris):
    """Distance from each point p[k] (K,3) to its own triangle tris[k] (K,3,3): (K,)."""
    return _point_triangle(p, tris)


def _point_triangle(P, tris):
    # P broadcasts against the triangles' leading axis
    a, b, c = tris[:, 0], tris[:, 1], tris[:, 2]
    n = np.cross(b - a, c - a)
    n /= np.linalg.norm(n, axis=1)[:, None]
    h = ((P - a) * n).sum(-1)
    q = P - h[..., None] * n
    side = [(np.cross(v - u, q - u) * n).sum(-1) for u, v in ((a, b), (b, c), (c, a))]
    inside = (side[0] >= 0) & (side[1] >= 0) & (side[2] >= 0)
    edge = np.minimum(np.minimum(_segment_distance(P, a, b), _segment_distance(P, b, c)), _segment_distance(P, c, a))
    return np.where(inside, np.abs(h), edge)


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
