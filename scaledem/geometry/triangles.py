"""Triangle geometry of the walls: normals, areas and the distance from points to triangles.
Triangles are (T,3,3) arrays of their corners."""
import numpy as np


def triangle_normals(tris):
    """(T,3) normals (b - a) x (c - a), of length twice the triangle's area (right-handed a, b, c)."""
    t = np.asarray(tris, float)
    return np.cross(t[:, 1] - t[:, 0], t[:, 2] - t[:, 0])


def triangle_areas(tris):
    """(T,) areas [m2]."""
    return 0.5 * np.linalg.norm(triangle_normals(tris), axis=1)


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
