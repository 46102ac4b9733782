"""The geometry interface of a study scene: what the shared study machinery
(scaledem/study/study.py) asks of a scene's geometry. The DTB coil (scaledem/geometry/coil.py), the
straight pipe (scaledem/geometry/pipe.py) and the valve implement it; one description gives both the
OpenFOAM mesh and the YADE wall facets, so fluid and DEM walls coincide.

    geo.write_polymesh(folder)        fluid mesh (patches inlet, outlet, wall)
    geo.cell_centres()                (C,3), in the order of the written mesh
    geo.initial_velocity(x)           (N,3) velocity to start the fluid from at points x
    geo.inlet_velocity()              (F,3) at the inlet face centres (after write_polymesh)
    geo.inlet, geo.outlet             Frame(point, normal, radius): normals along the flow
    geo.wall_regions()                (triangles (T,3,3), region name per triangle, names in order)
    geo.entrance_walls(length)        (mask over those triangles within `length` of the inlet along
                                      the flow, whole mesh layers where the mesh has them; how far
                                      the masked wall reaches from the inlet [m])
    geo.flow_area, geo.volume         inlet flow area [m2], fluid volume [m3]
    geo.mean_velocity                 flow rate / flow area [m/s]
    geo.bounds()                      (lo, hi) corners of the fluid's bounding box
    geo.n_cells, geo.min_cell_width() mesh size (the unresolved coupling wants cells >= ~3 d_p)
    geo.u_solver (optional)           the fluid's U solver, a key of scaledem.coupling.yadefoam.U_SOLVERS
                                      (default "smooth")
    geo.injection(d, fraction, flux)  Injection: where crystals enter (default: the inlet disc,
                                      centres within fraction x its radius, flux-weighted or not)
    geo.hydraulic_diameter            of the narrowest passage, for wall-shear estimates 8U/D
                                      (default: the inlet's diameter)
    geo.seams                         None, or the rotational periodicity of a sector (SectorSeams'
                                      axisPoint, axis, seam0, angle [rad])
"""
import math
from abc import ABC, abstractmethod
from collections import namedtuple

# the largest mesh a study builds: the biggest run here are the valve at mesh factor 1 (115k cells)
# and the whole 0.26 m coil (85.8k: its scene built without the fluid in 14 s, 62k wall facets);
# the 2.6 m coil's 858k cells took 3.5 min to build before a first step (a dry run). Beyond this
# a scene file's value is more likely a slip than a study this 2-core machine can run.
MAX_CELLS = 500_000


class MeshTooLarge(ValueError):
    """A geometry whose mesh would exceed MAX_CELLS (raised before anything is built)."""


# point on the patch, unit normal along the flow, radius of the patch (or of its circumcircle)
Frame = namedtuple("Frame", "point normal radius")
# CrystalInjector's zone: centres between radii inner and outer about `centre` along `normal`,
# depth deep; flux_outer > 0: weighted by the developed flux of a tube of that radius, or of the
# annulus flux_inner-flux_outer; at angles 0 to arc_angle about the normal from arc_start (a
# sector; arc_start zero: the whole ring); share: the fraction of the scene's solid rate it receives
Injection = namedtuple("Injection", "centre normal inner outer depth flux_outer flux_inner arc_start arc_angle share")


class StudyGeometry(ABC):
    inlet: Frame
    outlet: Frame
    flow_area: float
    volume: float
    mean_velocity: float

    @abstractmethod
    def write_polymesh(self, folder): ...

    @abstractmethod
    def cell_centres(self): ...

    @abstractmethod
    def initial_velocity(self, x): ...

    @abstractmethod
    def inlet_velocity(self): ...

    @abstractmethod
    def wall_regions(self): ...

    @abstractmethod
    def entrance_walls(self, length): ...

    @abstractmethod
    def bounds(self): ...

    @abstractmethod
    def min_cell_width(self): ...

    @property
    @abstractmethod
    def n_cells(self): ...

    seams = None

    @property
    def hydraulic_diameter(self):
        return 2 * self.inlet.radius

    def injection(self, d, fraction, flux):
        """The inlet disc: centres within fraction x its radius, two diameters deep."""
        i = self.inlet
        return Injection(i.point, i.normal, 0.0, fraction * i.radius, 2 * d, i.radius if flux else 0.0, 0.0,
                         (0.0, 0.0, 0.0), 2 * math.pi, 1.0)


def points_on_walls(tris, n, rng, offset=0.0):
    """n points uniform by area on outward wall triangles (T,3,3), each moved `offset` along its
    triangle's inward normal (a crystal's radius: its centre touching the wall). rng: a numpy
    Generator, drawn in a fixed order (triangles, then the two barycentric draws) so a seeded call
    gives the same points (a resumed run rebuilds the same layer)."""
    import numpy as np
    from scaledem.geometry.triangles import triangle_normals
    t = np.asarray(tris, float)
    nrm = triangle_normals(t)
    area = 0.5 * np.linalg.norm(nrm, axis=1)
    j = np.minimum(np.searchsorted(np.cumsum(area) / area.sum(), rng.random(n)), len(t) - 1)
    a, b = rng.random(n), rng.random(n)
    flip = a + b > 1   # the square's other half folded back onto the triangle
    a, b = np.where(flip, 1 - a, a), np.where(flip, 1 - b, b)
    tj = t[j]
    return tj[:, 0] + a[:, None] * (tj[:, 1] - tj[:, 0]) + b[:, None] * (tj[:, 2] - tj[:, 0]) - offset * nrm[j] / (2 * area[j, None])
