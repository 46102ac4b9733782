"""The sliding-sleeve valve mock-up (scene section [geometry.valve], SPEC.md section 3b): the
annulus with entrance 1 (z = 0) and entrance 2 (z = annulus_length, a wall at Q = 0), the sleeve
wall with its 2 rows of ports, the sleeve bore closed by the sump, the ledge and the duct up to the
outlet. Built with gmsh's OpenCASCADE kernel (python3-gmsh) and meshed in tetrahedra; the fluid
mesh goes to OpenFOAM through gmshToFoam, and the YADE facets are the same mesh's wall triangles,
so fluid and DEM walls coincide.

A sector of `sector` degrees (default 45: 8-fold symmetry, one port per row, seams halfway
between ports) has its two seams meshed as rotated copies of each other (gmsh periodic meshing),
so OpenFOAM joins them as a cyclic pair with a rotational transform; sector = 360 is the whole
valve (no seams).

    v = Valve(S["geometry"]["valve"], flow_rate)    (S: yade_scripts/scenes/ssv.toml, loaded)
    v.mesh()                          gmsh model and mesh (done once)
    v.write_msh(path)                 gmsh 2.2 mesh with physical groups
    v.write_polymesh(folder)          constant/polyMesh through gmshToFoam (+ createPatch)
    tris, region, names = v.wall_regions()
"""
import math

import numpy as np

from scaledem.geometry import registry
from scaledem.geometry.interface import MAX_CELLS, Frame, Injection, MeshTooLarge, StudyGeometry
from scaledem.geometry.valve_mesh import ValveMesh
from scaledem.schema import COUNT, HEIGHTS, NON_NEGATIVE, POSITIVE

# [geometry.valve] (values and meaning: yade_scripts/scenes/ssv.toml; SPEC.md 3b: an assumed geometry
# around the seed's 16 x 32 mm ports)
SCHEMA = {
    "casing_id": POSITIVE, "housing_od": POSITIVE, "bore_diameter": POSITIVE, "duct_id": POSITIVE,
    "port_diameter": POSITIVE, "ports_per_row": COUNT, "row_z": HEIGHTS, "port_angle0": NON_NEGATIVE,
    "annulus_length": POSITIVE, "sump_z": POSITIVE, "ledge_z": POSITIVE, "duct_top": POSITIVE,
    "trim_margin": POSITIVE, "ledge_band": POSITIVE, "sump_band": POSITIVE,
    "sector": (lambda v: 0 < v <= 360, "in (0, 360] degrees", float), "cell_size": POSITIVE, "port_cell_size": POSITIVE,
    "injection_z": HEIGHTS, "sleeve_od": POSITIVE}
KEYS = tuple(SCHEMA)
REGIONS = ("trim", "ledge", "sump", "annulus", "bore", "duct")


def _check(g):
    for k in ("casing_id", "housing_od", "bore_diameter", "duct_id", "port_diameter", "annulus_length", "sump_z",
              "ledge_z", "duct_top", "cell_size", "port_cell_size"):
        if not g[k] > 0:
            raise ValueError(f"[geometry.valve] {k} must be > 0, got {g[k]}")
    if not g["casing_id"] > g["housing_od"] > g["bore_diameter"]:
        raise ValueError("[geometry.valve] needs casing_id > housing_od > bore_diameter (annulus outside the sleeve wall)")
    if not g["housing_od"] > g["sleeve_od"] > g["bore_diameter"]:
        raise ValueError("[geometry.valve] needs housing_od > sleeve_od > bore_diameter (the sliding gap lies in the port wall)")
    if not g["housing_od"] > g["duct_id"] > g["bore_diameter"]:
        raise ValueError("[geometry.valve] needs housing_od > duct_id > bore_diameter (the ledge is the step from the bore to the duct)")
    if not 0 < g["sump_z"] < min(g["row_z"]) - g["port_diameter"] / 2:
        raise ValueError("[geometry.valve] sump_z must be above 0 and below the lower ports")
    if not max(g["row_z"]) + g["port_diameter"] / 2 < g["ledge_z"] < g["annulus_length"] < g["duct_top"]:
        raise ValueError("[geometry.valve] needs the ports below ledge_z < annulus_length < duct_top")
    z0, z1 = g["injection_z"]
    if not 0 <= z0 < z1 < min(g["row_z"]) - g["port_diameter"] / 2:
        raise ValueError(f"[geometry.valve] injection_z = {list(g['injection_z'])} must be a band z0 < z1 of the annulus "
                         "between entrance 1 (z = 0) and the lower ports")
    n = int(g["ports_per_row"])
    if n < 1:
        raise ValueError(f"[geometry.valve] ports_per_row must be >= 1, got {n}")
    if not 360.0 % g["sector"] == 0 or (360.0 / g["sector"]) > n or n % round(360.0 / g["sector"]):
        raise ValueError(f"[geometry.valve] sector must divide 360 degrees into a whole number of parts that each "
                         f"hold the same ports ({n} per row), got {g['sector']}")
    half_gap = math.radians(180.0 / n) * g["bore_diameter"] / 2
    if g["port_diameter"] / 2 >= half_gap:
        raise ValueError(f"[geometry.valve] ports of {g['port_diameter']} m overlap at the bore ({n} per row)")
    if g["sector"] < 360.0 - 1e-9:   # a port across a seam has no rotated partner at the other
        w = math.degrees(math.asin(min(1.0, g["port_diameter"] / g["bore_diameter"])))   # half-width at the bore
        for k in range(n):
            a = (g["port_angle0"] + 360.0 * k / n) % g["sector"]
            if not w < a < g["sector"] - w:
                raise ValueError(f"[geometry.valve] port_angle0 = {g['port_angle0']:g} deg puts a port across the sector's "
                                 f"seam (its axis {a:.3g} deg into a {g['sector']:g} deg sector, half-width {w:.3g} deg "
                                 f"at the bore)")


def coarsened(g, factor, **changes):
    """[geometry.valve] keys g with both cell sizes times factor (a scale's mesh_factor), and changes."""
    return dict(g, cell_size=factor * g["cell_size"], port_cell_size=factor * g["port_cell_size"], **changes)


def annular_profile(r, r_in, r_out, mean_velocity):
    """Developed laminar axial velocity in the annulus r_in < r < r_out with mean
    mean_velocity (Bird, Stewart & Lightfoot, Transport Phenomena, section 2.4); 0 outside."""
    k = r_in / r_out
    rho = np.clip(np.asarray(r, float) / r_out, k, 1.0)
    L = math.log(1 / k)
    shape = 1 - rho ** 2 + (1 - k ** 2) * np.log(rho) / L
    mean = 0.5 * ((1 - k ** 4) / (1 - k ** 2) - (1 - k ** 2) / L)
    return mean_velocity * shape / mean


class Valve(ValveMesh, StudyGeometry):
    def __init__(self, g, flow_rate=0.0):
        """g: the [geometry.valve] keys (KEYS); flow_rate [m3/s] through the whole
        valve at entrance 1 (a sector carries its share)."""
        unknown, missing = set(g) - set(KEYS), [k for k in KEYS if k not in g]
        if unknown:
            raise ValueError(f"[geometry.valve] unknown keys: {', '.join(sorted(unknown))}; known: {', '.join(KEYS)}")
        if missing:
            raise ValueError(f"[geometry.valve] missing keys: {', '.join(missing)}")
        self.g = dict(g)
        self.g["row_z"] = tuple(float(z) for z in self.g["row_z"])
        if len(self.g["injection_z"]) != 2:
            raise ValueError(f"[geometry.valve] injection_z must be [z0, z1], got {self.g['injection_z']}")
        self.g["injection_z"] = tuple(float(z) for z in self.g["injection_z"])
        _check(self.g)
        if not flow_rate >= 0:
            raise ValueError(f"Valve: flow_rate must be >= 0, got {flow_rate}")
        self._meshed = False
        r = self.r
        self.flow_rate = float(flow_rate) * self.g["sector"] / 360.0
        self.mean_velocity = self.flow_rate / self.flow_area
        self.volume = self.nominal_volume()
        # a lower bound of gmsh's cell count before meshing (regular tetrahedra of the largest size,
        # 8.5 per cube; the ports at their size): 5.0e3 and 4.0e4 against 16.5k and 115k at mesh factor 2 and 1
        g = self.g
        ports = int(g["ports_per_row"]) * len(g["row_z"]) * g["sector"] / 360 * math.pi * r["port"] ** 2 * (
            r["housing"] - r["bore"])
        low = 8.5 * (self.volume / g["cell_size"] ** 3 + ports / g["port_cell_size"] ** 3)
        if low > MAX_CELLS:
            raise MeshTooLarge(f"[geometry.valve] the mesh would have at least {low:.3g} cells (cell_size {g['cell_size']:g} m, "
                               f"port_cell_size {g['port_cell_size']:g} m, mesh factor included), more than {MAX_CELLS:.0e}")
        a = math.radians(self.g["sector"] / 2)
        r_m = 0.5 * (r["housing"] + r["casing"])
        self.inlet = Frame(np.array([r_m * math.cos(a), r_m * math.sin(a), 0.0]), np.array([0, 0, 1.0]), r["casing"])
        self.outlet = Frame(np.array([0, 0, self.g["duct_top"]]), np.array([0, 0, 1.0]), r["duct"])
        self._cells = None
        # symGaussSeidel diverges across the rotational cyclic seams (scaledem/coupling/yadefoam.U_SOLVERS)
        whole = self.g["sector"] >= 360.0 - 1e-9
        self.u_solver = "smooth" if whole else "krylov"
        self.seams = None if whole else dict(axisPoint=(0.0, 0.0, 0.0), axis=(0.0, 0.0, 1.0), seam0=(1.0, 0.0, 0.0),
                                              angle=math.radians(self.g["sector"]))

    @property
    def hydraulic_diameter(self):
        """The narrower of the annulus (2 x its gap) and a port, for wall-shear estimates."""
        r = self.r
        return min(2 * (r["casing"] - r["housing"]), 2 * r["port"])

    def injection(self, d, fraction, flux):
        """SPEC 3b: the annulus band injection_z "near the trim entrance", over the sector's arc at
        its share of the rate; centres kept (1 - fraction)/2 of the gap from either wall."""
        r, (z0, z1) = self.r, self.g["injection_z"]
        gap = r["casing"] - r["housing"]
        return Injection(np.array([0.0, 0.0, z0]), np.array([0.0, 0.0, 1.0]), r["housing"] + 0.5 * (1 - fraction) * gap,
                         r["casing"] - 0.5 * (1 - fraction) * gap, z1 - z0, r["casing"] if flux else 0.0,
                         r["housing"] if flux else 0.0, (1.0, 0.0, 0.0), math.radians(self.g["sector"]),
                         self.g["sector"] / 360.0)

    # --- dimensions ------------------------------------------------------------------------------
    @property
    def r(self):
        g = self.g
        return dict(casing=g["casing_id"] / 2, housing=g["housing_od"] / 2, bore=g["bore_diameter"] / 2,
                    duct=g["duct_id"] / 2, port=g["port_diameter"] / 2)

    def port_angles(self):
        """Port axis angles [rad] within the sector."""
        g = self.g
        n = int(g["ports_per_row"])
        angles = [math.radians(g["port_angle0"] + 360.0 * k / n) for k in range(n)]
        return [a for a in angles if a < math.radians(g["sector"]) - 1e-9]

    def nominal_volume(self):
        """Fluid volume of the sector from the dimensions (cylinders; the ports as straight
        cylinders between the bore and housing radii, which the curved walls cut slightly
        differently) [m3]."""
        g, r = self.g, self.r
        f = g["sector"] / 360.0
        annulus = math.pi * (r["casing"] ** 2 - r["housing"] ** 2) * g["annulus_length"]
        bore = math.pi * r["bore"] ** 2 * (g["ledge_z"] - g["sump_z"])
        duct = math.pi * r["duct"] ** 2 * (g["duct_top"] - g["ledge_z"])
        ports = len(self.port_angles()) * len(g["row_z"]) * math.pi * r["port"] ** 2 * (r["housing"] - r["bore"])
        return f * (annulus + bore + duct) + ports

    @property
    def flow_area(self):
        """Entrance 1 (the annulus ring at z = 0) of the sector [m2]."""
        r = self.r
        return self.g["sector"] / 360.0 * math.pi * (r["casing"] ** 2 - r["housing"] ** 2)

    def passage_numbers(self, rho, mu, gravity_z):
        """Reynolds numbers of the passages and the crystals' time scales at the whole valve's
        flow rate (SPEC.md 3b's derived numbers; the run writes them to run.json)."""
        g, r = self.g, self.r
        Q = self.flow_rate * 360.0 / g["sector"]
        n_ports = int(g["ports_per_row"]) * len(g["row_z"])
        u = dict(annulus=Q / (math.pi * (r["casing"] ** 2 - r["housing"] ** 2)), ports=Q / (n_ports * math.pi * r["port"] ** 2),
                 bore=Q / (math.pi * r["bore"] ** 2), duct=Q / (math.pi * r["duct"] ** 2))
        D = dict(annulus=2 * (r["casing"] - r["housing"]), ports=2 * r["port"], bore=2 * r["bore"], duct=2 * r["duct"])
        Re = {k: rho * u[k] * D[k] / mu for k in u}
        z_port = min(g["row_z"]) - r["port"]
        whole = self.volume * 360.0 / g["sector"]
        # plug-flow estimates at the passages' mean velocities, leg by leg
        to_ports = (z_port - g["injection_z"][1]) / u["annulus"]
        to_ledge = to_ports + (g["ledge_z"] - z_port) / u["bore"]
        return dict(
            reynolds=Re, mean_velocity_m_s=u, hydraulic_diameter_m=D,
            transit_to_ports_s=to_ports, transit_to_ledge_s=to_ledge,
            transit_to_outlet_s=to_ledge + (g["duct_top"] - g["ledge_z"]) / u["duct"],
            residence_s=whole / Q if Q > 0 else math.inf, valve_volume_m3=whole,
            hydrostatic_head_Pa=rho * abs(gravity_z) * g["duct_top"],
            geometry="assumed (SPEC.md 3b): the seed gives only the 16 x 32 mm ports")


    def _inside(self, pts):
        """Points inside the fluid, from the dimensions (cylinders and port cylinders)."""
        g, r = self.g, self.r
        x, y, z = pts[:, 0], pts[:, 1], pts[:, 2]
        rr = np.hypot(x, y)
        ann = (rr > r["housing"]) & (rr < r["casing"]) & (z > 0) & (z < g["annulus_length"])
        bore = (rr < r["bore"]) & (z > g["sump_z"]) & (z < g["ledge_z"])
        duct = (rr < r["duct"]) & (z > g["ledge_z"]) & (z < g["duct_top"])
        return ann | bore | duct | self._near_port(pts, r["port"], r["housing"])

    def _near_port(self, pts, radius, reach=math.inf):
        """Points within `radius` of a port's axis, on its side of the axis of the valve and less
        than `reach` from it."""
        out = np.zeros(len(pts), bool)
        for zc in self.g["row_z"]:
            for a in self.port_angles():
                axis = np.array([math.cos(a), math.sin(a), 0.0])
                along = pts[:, :2] @ axis[:2]
                off = pts - np.outer(along, axis) - np.array([0, 0, zc])
                out |= (np.linalg.norm(off, axis=1) < radius) & (along > 0) & (along < reach)
        return out

    def sliding_gap_facets(self, tris, band):
        """Facets of the port walls whose centres lie within `band` of the sliding gap, the cylinder
        r = sleeve_od/2 where the sleeve's port edge slides past the housing's (the clearance itself
        is not meshed): the deposit that must be sheared to move the sleeve."""
        g, r = self.g, self.r
        c = tris.mean(axis=1)
        rr = np.hypot(c[:, 0], c[:, 1])
        sag = g["port_cell_size"] ** 2 / (4 * r["port"])
        on_wall = self._near_port(c, r["port"] + sag) & ~self._near_port(c, r["port"] - sag)
        return on_wall & (np.abs(rr - g["sleeve_od"] / 2) < band)

    def wall_regions(self):
        """(triangles (T,3,3), region name per triangle, region names in order), SPEC.md 3b:
        trim (port walls and walls within trim_margin of a port's edge), ledge (the ledge face and
        the duct wall up to ledge_band above it), sump (the bore's bottom and its wall below
        sump_band), annulus (its walls and entrance 2), bore (the rest of the sleeve bore), duct."""
        g, r = self.g, self.r
        tris = self.wall_triangles()
        c = tris.mean(axis=1)
        rr, z = np.hypot(c[:, 0], c[:, 1]), c[:, 2]
        near_port = self._near_port(c, r["port"] + g["trim_margin"])
        # a facet's centre is off the curved wall by up to its sagitta, h^2 / (8 R): radii are
        # compared within twice the largest (cells of cell_size on the bore)
        tol = 1e-6
        sag = g["cell_size"] ** 2 / (4 * r["bore"])
        trim = near_port & (rr > r["bore"] - sag) & (rr < r["housing"] + sag)
        ledge = ~trim & (((np.abs(z - g["ledge_z"]) < tol) & (rr > r["bore"] - sag) & (rr < r["duct"] + sag))
                         | ((np.abs(rr - r["duct"]) < sag) & (z < g["ledge_z"] + g["ledge_band"])))
        sump = ~trim & ~ledge & (rr < r["bore"] + sag) & (z < g["sump_band"])
        annulus = ~trim & ~ledge & ~sump & (rr > r["housing"] - sag)
        bore = ~trim & ~ledge & ~sump & ~annulus & (z < g["ledge_z"] + tol)
        region = np.full(len(c), "duct", dtype=object)
        for name, m in (("trim", trim), ("ledge", ledge), ("sump", sump), ("annulus", annulus), ("bore", bore)):
            region[m] = name
        return tris, list(region), list(REGIONS)


    # --- the study geometry interface (scaledem/geometry/interface.py) -------------------------------------
    def _written(self):
        self._convert()
        return self._cells

    def cell_centres(self):
        return self._written()["centres"]

    @property
    def n_cells(self):
        return len(self._written()["volumes"])

    def min_cell_width(self):
        """Edge of the regular tetrahedron with the smallest cell's volume [m]."""
        return float((6 * math.sqrt(2) * self._written()["volumes"].min()) ** (1 / 3))

    def bounds(self):
        self._convert()
        return self.points.min(0), self.points.max(0)

    def initial_velocity(self, x):
        """The developed annular profile in the annulus below the lower ports, at rest elsewhere
        (the precursor develops the rest)."""
        x = np.asarray(x, float).reshape(-1, 3)
        r, g = np.hypot(x[:, 0], x[:, 1]), self.g
        u = np.zeros_like(x)
        below = (r > self.r["housing"]) & (x[:, 2] < min(g["row_z"]) - g["port_diameter"])
        u[below, 2] = annular_profile(r[below], self.r["housing"], self.r["casing"], self.mean_velocity)
        return u

    def entrance_walls(self, length):
        """Wall triangles whose centre is within `length` of entrance 1 (z), and how far up the
        farthest of them reaches [m]."""
        tris = self.wall_triangles()
        mask = tris.mean(axis=1)[:, 2] < length
        return mask, float(tris[mask][:, :, 2].max()) if mask.any() else 0.0

    def inlet_velocity(self):
        """Entrance 1: the developed laminar annular profile at the inlet face centres, axial."""
        self._convert()
        c = self.inlet_face_centres
        u = np.zeros_like(c)
        u[:, 2] = annular_profile(np.hypot(c[:, 0], c[:, 1]), self.r["housing"], self.r["casing"], self.mean_velocity)
        return u


registry.register("valve", SCHEMA, check=lambda g: Valve(g), module=__name__)
