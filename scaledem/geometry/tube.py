"""A circular tube swept along a centreline: one description gives both the structured
OpenFOAM hex mesh (O-grid cross-section) and the YADE wall facets (the mesh's own wall faces),
so fluid walls and DEM walls coincide exactly.

    tube = Tube(Straight(length=5e-3), radius=0.25e-3, n_core=4, n_ring=2, cell_length=0.25e-3)
    tube.write_polymesh("case/constant/polyMesh")
    tris, s, side = tube.wall_triangles()
"""
import numpy as np

from scaledem.geometry.interface import MAX_CELLS, Frame, MeshTooLarge, StudyGeometry
from scaledem.foamio.polymesh import write_conduit_mesh


class Straight:
    """Straight centreline along +x from the origin."""

    def __init__(self, length):
        if not length > 0:
            raise ValueError(f"Straight: length must be > 0, got {length}")
        self.length = float(length)

    def frame(self, s):
        """Position and orthonormal frame (t, n1, n2) at arc lengths s (arrays)."""
        s = np.asarray(s, float)
        pos = np.stack([s, 0 * s, 0 * s], axis=-1)
        t = np.broadcast_to([1.0, 0, 0], pos.shape)
        n1 = np.broadcast_to([0, 1.0, 0], pos.shape)
        n2 = np.broadcast_to([0, 0, 1.0], pos.shape)
        return pos, t, n1, n2


class Helix:
    """Helix about the z axis: coil diameter Dc (of the centreline), pitch p per turn.
    n1 points to the coil axis (the inner side of the coil)."""

    def __init__(self, coil_diameter, pitch, length):
        for k, v in (("coil_diameter", coil_diameter), ("pitch", pitch), ("length", length)):
            if not v > 0:
                raise ValueError(f"Helix: {k} must be > 0, got {v}")
        self.a = coil_diameter / 2.0
        self.c = pitch / (2 * np.pi)
        self.length = float(length)

    def frame(self, s):
        s = np.asarray(s, float)
        k = np.hypot(self.a, self.c)
        th = s / k
        pos = np.stack([self.a * np.cos(th), self.a * np.sin(th), self.c * th], axis=-1)
        t = np.stack([-self.a * np.sin(th), self.a * np.cos(th), self.c + 0 * th], axis=-1) / k
        n1 = np.stack([-np.cos(th), -np.sin(th), 0 * th], axis=-1)  # Frenet normal: to the axis
        n2 = np.cross(t, n1)
        return pos, t, n1, n2


def _cross_section(n_core, n_ring, core_fraction, equal_area=True):
    """2-D O-grid of the unit disk. Returns points (P,2), quads (Q,4) and the ids of the
    outer (wall) edges as (E,2) point pairs. With equal_area the wall polygon is scaled to the
    disk's area, so a flow rate gives the nominal mean velocity (and pressure drop)."""
    a = core_fraction / np.sqrt(2.0)  # half-width of the core square
    g = np.linspace(-a, a, n_core + 1)
    core = np.array([(x, y) for y in g for x in g])
    cid = lambda i, j: j * (n_core + 1) + i  # noqa: E731
    quads = [(cid(i, j), cid(i + 1, j), cid(i + 1, j + 1), cid(i, j + 1))
             for j in range(n_core) for i in range(n_core)]
    # core perimeter, counter-clockwise from the (-a,-a) corner
    per = ([cid(i, 0) for i in range(n_core)] + [cid(n_core, j) for j in range(n_core)]
           + [cid(i, n_core) for i in range(n_core, 0, -1)] + [cid(0, j) for j in range(n_core, 0, -1)])
    n_per = len(per)
    ang = -0.75 * np.pi + 2 * np.pi * np.arange(n_per) / n_per
    scale = np.sqrt(np.pi / (0.5 * n_per * np.sin(2 * np.pi / n_per))) if equal_area else 1.0
    circle = scale * np.stack([np.cos(ang), np.sin(ang)], axis=-1)
    pts = [core]
    ring_ids = [np.array(per)]
    for k in range(1, n_ring + 1):
        t = k / n_ring
        layer = (1 - t) * core[per] + t * circle
        ring_ids.append(len(np.concatenate(pts)) + np.arange(n_per))
        pts.append(layer)
    pts = np.concatenate(pts)
    for k in range(n_ring):
        r0, r1 = ring_ids[k], ring_ids[k + 1]
        for p in range(n_per):
            q = (p + 1) % n_per
            quads.append((r0[p], r0[q], r1[q], r1[p]))
    outer = ring_ids[-1]
    wall_edges = np.array([(outer[p], outer[(p + 1) % n_per]) for p in range(n_per)])
    return pts, np.array(quads), wall_edges


class Tube:
    """Swept tube. n_core: cells across the core square; n_ring: radial cells in the ring;
    cell_length: target axial cell size. Patches: inlet (s=0), outlet (s=L), wall."""

    def __init__(self, centreline, radius, n_core=4, n_ring=2, cell_length=None, core_fraction=0.55, equal_area=True):
        if not radius > 0:
            raise ValueError(f"Tube: radius must be > 0, got {radius}")
        if n_core < 1 or n_ring < 1:
            raise ValueError(f"Tube: n_core and n_ring must be >= 1, got {n_core}, {n_ring}")
        self.centreline, self.radius = centreline, float(radius)
        cl = cell_length if cell_length else 2 * radius / n_core
        if not cl > 0:
            raise ValueError(f"Tube: cell_length must be > 0, got {cell_length}")
        n_axial = centreline.length / cl
        # the O-grid section has n_core^2 + 4 n_core n_ring cells
        if n_axial * (n_core ** 2 + 4 * n_core * n_ring) > MAX_CELLS:
            raise MeshTooLarge(f"the mesh would have {n_axial * (n_core ** 2 + 4 * n_core * n_ring):.3g} cells (length "
                               f"{centreline.length:g} m / cell_length {cl:g} m x {n_core ** 2 + 4 * n_core * n_ring} per "
                               f"section, n_core {n_core}, n_ring {n_ring}), more than {MAX_CELLS:.0e}")
        self.n_axial = max(1, int(round(n_axial)))
        self.n_core, self.n_ring = n_core, n_ring
        self._xs, self._quads, self._wall_edges = _cross_section(n_core, n_ring, core_fraction, equal_area)
        self._build()

    # --- mesh --------------------------------------------------------------------------------
    def _build(self):
        P = len(self._xs)
        s = np.linspace(0.0, self.centreline.length, self.n_axial + 1)
        pos, _, n1, n2 = self.centreline.frame(s)
        xs = self.radius * self._xs
        self.s_layers = s
        self.points = (pos[:, None, :] + xs[None, :, 0:1] * n1[:, None, :]
                       + xs[None, :, 1:2] * n2[:, None, :]).reshape(-1, 3)
        q = self._quads
        hexes = [np.concatenate([q + l * P, q + (l + 1) * P], axis=1) for l in range(self.n_axial)]
        self.hexes = np.concatenate(hexes)
        e = self._wall_edges
        self._wall_quads = np.concatenate(
            [np.stack([e[:, 0] + l * P, e[:, 1] + l * P, e[:, 1] + (l + 1) * P, e[:, 0] + (l + 1) * P], 1)
             for l in range(self.n_axial)])
        self._wall_layer = np.repeat(np.arange(self.n_axial), len(e))

    @property
    def n_cells(self):
        return len(self.hexes)

    def min_cell_width(self):
        """Smallest edge length of the cross-section cells (unresolved coupling needs it >= ~3 d_p)."""
        xs = self.radius * self._xs
        q = self._quads
        d = np.linalg.norm(xs[q] - xs[np.roll(q, -1, axis=1)], axis=-1)
        return float(d.min())

    def write_polymesh(self, folder):
        """Writes the mesh as an OpenFOAM polyMesh (patches inlet, outlet, wall)."""
        P = len(self._xs)
        last = self.n_axial * P
        self.inlet_face_centres, self.inlet_face_areas = write_conduit_mesh(
            folder, self.points, self.hexes, lambda ids: np.all(ids < P), lambda ids: np.all(ids >= last))

    # --- DEM walls ---------------------------------------------------------------------------
    def wall_triangles(self):
        """Wall quads of the mesh split in two triangles each.
        Returns (T,3,3) vertices, (T,) arc length of each triangle's layer centre, and
        (T,) side: +1 where the face is on the n1 side (inner side of a helix), -1 otherwise."""
        q = self._wall_quads
        v = self.points[q]
        tris = np.concatenate([v[:, [0, 1, 2]], v[:, [0, 2, 3]]])
        layer = np.concatenate([self._wall_layer, self._wall_layer])
        s = 0.5 * (self.s_layers[layer] + self.s_layers[layer + 1])
        pos, _, n1, _ = self.centreline.frame(s)
        side = np.where(np.einsum("ij,ij->i", tris.mean(1) - pos, n1) > 0, 1, -1)
        return tris, s, side

    def cell_centres(self):
        """Cell centres in the order of the written mesh."""
        return self.points[self.hexes].mean(axis=1)

    def poiseuille(self, x, mean_velocity):
        """Developed laminar velocity 2U(1 - r^2/R^2) along the local tangent at points x
        (nearest centreline point found on the layer grid, exact for a straight tube)."""
        _, x1, x2, t = self.section_coordinates(x)
        u = 2 * mean_velocity * np.clip(1 - (np.hypot(x1, x2) / self.radius) ** 2, 0, None)
        return u[:, None] * t

    def section_coordinates(self, x, per_cell=4):
        """Points x (N,3) in the tube's frame: arc length s of the nearest centreline point (on
        a grid of per_cell points per axial cell), the offsets x1 along n1 (towards a helix's
        axis: the inner side) and x2 along n2, and the local tangent (N,3)."""
        x = np.asarray(x, float).reshape(-1, 3)
        s = np.linspace(0, self.centreline.length, per_cell * self.n_axial + 1)
        pos, t, n1, n2 = self.centreline.frame(s)
        # in chunks: a full coil has 1e4 centreline points
        step = max(1, 2_000_000 // len(s))
        k = np.concatenate([np.argmin(((x[i:i + step, None, :] - pos[None]) ** 2).sum(-1), axis=1)
                            for i in range(0, len(x), step)] or [np.zeros(0, int)])
        d = x - pos[k]
        return s[k], (d * n1[k]).sum(1), (d * n2[k]).sum(1), t[k]

    def inlet_profile(self, mean_velocity):
        """Poiseuille velocity at the inlet face centres (call after write_polymesh)."""
        return self.poiseuille(self.inlet_face_centres, mean_velocity)


class SweptConduit(Tube, StudyGeometry):
    """A swept tube as a study geometry (scaledem/geometry/interface.py) carrying flow rate Q, with
    developed laminar (Poiseuille) initial and inlet velocity and wall regions of `segments`
    equal arc-length pieces; with sides, each piece is split into 'inner' (the n1 side: towards
    a helix's axis) and 'outer'."""

    def __init__(self, centreline, diameter, flow_rate, n_core, n_ring, cell_length, segments, sides=False):
        if not flow_rate >= 0:
            raise ValueError(f"flow_rate must be >= 0, got {flow_rate}")
        if not (segments >= 1 and float(segments).is_integer()):
            raise ValueError(f"segments must be an integer >= 1, got {segments}")
        super().__init__(centreline, diameter / 2, n_core=int(n_core), n_ring=int(n_ring), cell_length=cell_length)
        self.diameter, self.segments, self.sides = float(diameter), int(segments), bool(sides)
        self.flow_area = np.pi / 4 * diameter ** 2   # the O-grid section has the disk's area (equal_area)
        self.volume = self.flow_area * centreline.length
        self.mean_velocity = flow_rate / (np.pi / 4 * diameter ** 2)
        pos, t, _, _ = centreline.frame(np.array([0.0, centreline.length]))
        self.inlet = Frame(pos[0], t[0], self.radius)
        self.outlet = Frame(pos[1], t[1], self.radius)

    def initial_velocity(self, x):
        return self.poiseuille(x, self.mean_velocity)

    def inlet_velocity(self):
        return self.inlet_profile(self.mean_velocity)

    def bounds(self):
        return self.points.min(0), self.points.max(0)

    def entrance_walls(self, length):
        """Wall triangles of the mesh layers that begin within `length` of the inlet (arc length: so
        the wall is covered at least that far, whole layers), and the end of the last such layer [m]."""
        s = self.wall_triangles()[1]
        mask = self.s_layers[np.searchsorted(self.s_layers, s) - 1] < length
        end = float(self.s_layers[np.searchsorted(self.s_layers, s[mask].max())]) if mask.any() else 0.0
        return mask, end

    def wall_regions(self):
        tris, s, side = self.wall_triangles()
        k = np.minimum((s / self.centreline.length * self.segments).astype(int), self.segments - 1)
        if not self.sides:
            return tris, [f"s{kk:02d}" for kk in k], [f"s{kk:02d}" for kk in range(self.segments)]
        names = [f"s{kk:02d}_{'inner' if sd > 0 else 'outer'}" for kk, sd in zip(k, side)]
        order = [f"s{kk:02d}_{sd}" for kk in range(self.segments) for sd in ("inner", "outer")]
        return tris, names, order
