"""The geometry interface of a study scene: what the shared study machinery
(yade_scripts/study.py) asks of a scene's geometry. The DTB coil (geometry/coil.py), the
straight pipe (geometry/pipe.py) and the valve implement it; one description gives both the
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
    geo.u_solver (optional)           the fluid's U solver, a key of coupling.yadefoam.U_SOLVERS
                                      (default "smooth")
"""
from abc import ABC, abstractmethod
from collections import namedtuple

# point on the patch, unit normal along the flow, radius of the patch (or of its circumcircle)
Frame = namedtuple("Frame", "point normal radius")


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
