"""The valve's mesh (scaledem/geometry/valve.py): the gmsh model of the annulus, sleeve wall with
its ports, bore, ledge and duct (OpenCASCADE kernel, tetrahedra; a sector's two seams meshed as
rotated copies of each other), its wall triangles for YADE, and the OpenFOAM polyMesh through
gmshToFoam with the seams joined as a cyclic pair (createPatch)."""
import itertools
import math
import os
import shutil
import tempfile
import weakref

import numpy as np

from scaledem.foamio.polymesh import cell_centres_and_volumes, read_polymesh
from scaledem.geometry.triangles import triangle_areas, triangle_normals

_GMSH_UP = False
_MODELS = itertools.count()


class ValveMesh:
    """The meshing half of Valve: needs its g (the keys), r (radii) and port_angles()."""

    # --- the gmsh model -------------------------------------------------------------------------
    def mesh(self):
        """Builds and meshes the gmsh model (once). Physical groups: volume 'fluid'; surfaces
        'inlet', 'outlet', 'wall', and with a sector 'seam0' (theta = 0) and 'seam1' (theta =
        sector), the latter meshed as seam0 rotated by the sector angle."""
        if self._meshed:
            return
        import gmsh
        g, r = self.g, self.r
        global _GMSH_UP
        if not _GMSH_UP:   # gmsh 4.8 (Debian 12) has no isInitialized()
            gmsh.initialize(["-noenv"])
            _GMSH_UP = True
        gmsh.option.setNumber("General.Terminal", 0)
        # a model of its own: gmsh has one current model per process, and another Valve's would
        # otherwise be what this one's wall triangles and .msh are read from
        self._model = f"valve{next(_MODELS)}"
        gmsh.model.add(self._model)
        occ = gmsh.model.occ
        sector = math.radians(g["sector"])
        whole = g["sector"] >= 360.0 - 1e-9
        ang = dict() if whole else dict(angle=sector)
        outer = occ.addCylinder(0, 0, 0, 0, 0, g["annulus_length"], r["casing"], **ang)
        inner = occ.addCylinder(0, 0, -1e-3, 0, 0, g["annulus_length"] + 2e-3, r["housing"], **ang)
        annulus, _ = occ.cut([(3, outer)], [(3, inner)])
        bore = occ.addCylinder(0, 0, g["sump_z"], 0, 0, g["ledge_z"] - g["sump_z"], r["bore"], **ang)
        duct = occ.addCylinder(0, 0, g["ledge_z"], 0, 0, g["duct_top"] - g["ledge_z"], r["duct"], **ang)
        # ports from inside the bore to inside the annulus: the union trims them to the walls
        # (each end disk wholly inside the bore or the annulus, so the union leaves no pocket)
        r0 = 0.98 * math.sqrt(r["bore"] ** 2 - r["port"] ** 2)
        r1 = 0.5 * (r["housing"] + math.sqrt(r["casing"] ** 2 - r["port"] ** 2))
        ports = []
        for z in g["row_z"]:
            for a in self.port_angles():
                c, s = math.cos(a), math.sin(a)
                ports.append((3, occ.addCylinder(r0 * c, r0 * s, z, (r1 - r0) * c, (r1 - r0) * s, 0, r["port"])))
        fluid, _ = occ.fuse(annulus, [(3, bore), (3, duct)] + ports)
        occ.synchronize()
        if len(fluid) != 1:
            raise RuntimeError(f"Valve: the fluid is {len(fluid)} pieces, expected one (check the dimensions)")
        vol = fluid[0][1]
        surfs = [t for _, t in gmsh.model.getBoundary(fluid, oriented=False)]
        inlet, outlet, seam0, seam1, wall = [], [], [], [], []
        for t in surfs:
            x0, y0, z0, x1, y1, z1 = gmsh.model.getBoundingBox(2, t)
            cx, cy, cz = occ.getCenterOfMass(2, t)
            tol = 1e-6   # OpenCASCADE's boxes are enlarged by its tolerance
            if z1 - z0 < tol and abs(cz) < tol:
                inlet.append(t)
            elif z1 - z0 < tol and abs(cz - g["duct_top"]) < tol:
                outlet.append(t)
            elif not whole and y1 - y0 < tol and abs(cy) < tol:
                seam0.append(t)
            elif not whole and abs(cy * math.cos(sector) - cx * math.sin(sector)) < tol and self._planar(t, sector):
                seam1.append(t)
            else:
                wall.append(t)
        if not (inlet and outlet) or (not whole and len(seam0) != len(seam1)):
            raise RuntimeError(f"Valve: boundary not recognised (inlet {inlet}, outlet {outlet}, seams {seam0} / {seam1})")
        # mesh size: finer around the ports (where the flow accelerates)
        gmsh.option.setNumber("Mesh.MeshSizeMax", g["cell_size"])
        gmsh.option.setNumber("Mesh.MeshSizeMin", g["port_cell_size"])
        gmsh.option.setNumber("Mesh.MeshSizeFromCurvature", 12)
        field = gmsh.model.mesh.field
        d = field.add("Distance")
        port_surfs = [t for t in wall if self._on_port(t)]
        field.setNumbers(d, "FacesList", port_surfs)   # gmsh 4.8's name (later: SurfacesList)
        th = field.add("Threshold")
        field.setNumber(th, "InField", d)
        field.setNumber(th, "SizeMin", g["port_cell_size"])
        field.setNumber(th, "SizeMax", g["cell_size"])
        field.setNumber(th, "DistMin", 0.5 * r["port"])
        field.setNumber(th, "DistMax", 2.5 * r["port"])
        field.setAsBackgroundMesh(th)
        if not whole:
            c, s = math.cos(sector), math.sin(sector)
            rot = [c, -s, 0, 0, s, c, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1]   # theta -> theta + sector
            for t1 in seam1:
                t0 = self._rotated_partner(t1, seam0, -sector)
                gmsh.model.mesh.setPeriodic(2, [t1], [t0], rot)
        gmsh.model.setPhysicalName(3, gmsh.model.addPhysicalGroup(3, [vol]), "fluid")
        for name, ts in (("inlet", inlet), ("outlet", outlet), ("wall", wall), ("seam0", seam0), ("seam1", seam1)):
            if ts:
                gmsh.model.setPhysicalName(2, gmsh.model.addPhysicalGroup(2, ts), name)
        gmsh.option.setNumber("Mesh.Algorithm3D", 1)   # Delaunay
        gmsh.model.mesh.generate(3)
        self._wall_surfaces = wall
        self._meshed = True

    def _planar(self, t, angle):
        """Surface t lies in the half-plane theta = angle through the axis."""
        import gmsh
        n = np.array([-math.sin(angle), math.cos(angle), 0.0])
        pts = np.array(gmsh.model.getValue(2, t, self._params(t))).reshape(-1, 3)
        return np.abs(pts @ n).max() < 1e-6

    @staticmethod
    def _params(t):
        import gmsh
        lo, hi = gmsh.model.getParametrizationBounds(2, t)
        u = np.linspace(lo[0], hi[0], 4)
        v = np.linspace(lo[1], hi[1], 4)
        return np.array([[a, b] for a in u for b in v]).ravel().tolist()

    def _on_port(self, t):
        """Surface t is a port's wall (its centre between the bore and the housing radii)."""
        import gmsh
        cx, cy, _ = gmsh.model.occ.getCenterOfMass(2, t)
        rc = math.hypot(cx, cy)
        return self.r["bore"] + 1e-6 < rc < self.r["housing"] - 1e-6

    @staticmethod
    def _rotated_partner(t1, candidates, angle):
        """The surface of candidates whose centre of mass is that of t1 rotated by angle."""
        import gmsh
        c1 = np.array(gmsh.model.occ.getCenterOfMass(2, t1))
        c, s = math.cos(angle), math.sin(angle)
        want = np.array([c * c1[0] - s * c1[1], s * c1[0] + c * c1[1], c1[2]])
        d = [np.linalg.norm(np.array(gmsh.model.occ.getCenterOfMass(2, t)) - want) for t in candidates]
        k = int(np.argmin(d))
        if d[k] > 1e-6:
            raise RuntimeError(f"Valve: no seam surface matches surface {t1} rotated by {math.degrees(angle):g} deg")
        return candidates[k]

    # --- outputs ----------------------------------------------------------------------------------
    def write_msh(self, path):
        import gmsh
        self.mesh()
        gmsh.option.setNumber("Mesh.MshFileVersion", 2.2)
        gmsh.model.setCurrent(self._model)
        gmsh.write(path)

    def wall_triangles(self):
        """(T,3,3) wall triangles of the mesh, oriented with their normals out of the fluid."""
        import gmsh
        self.mesh()
        gmsh.model.setCurrent(self._model)
        tags, xyz, _ = gmsh.model.mesh.getNodes()
        where = np.zeros(int(tags.max()) + 1, int)
        where[tags] = np.arange(len(tags))
        xyz = np.asarray(xyz).reshape(-1, 3)
        tris, walls = [], []
        for t in self._wall_surfaces:
            types, _, nodes = gmsh.model.mesh.getElements(2, t)
            for ty, nd in zip(types, nodes):
                if ty != 2:
                    raise RuntimeError(f"Valve: wall surface {t} has elements of gmsh type {ty}, expected triangles")
                walls.append(np.asarray(nd, int).reshape(-1, 3))
                tris.append(xyz[where[walls[-1]]])
        tris = np.concatenate(tris)
        # out of the fluid, away from the tetrahedron each wall triangle bounds (gmsh's surface
        # orientation follows the CAD faces, not the fluid)
        _, _, tets = gmsh.model.mesh.getElements(3)
        tets = np.concatenate([np.asarray(t, int) for t in tets]).reshape(-1, 4)
        faces = np.concatenate([tets[:, [1, 2, 3]], tets[:, [0, 2, 3]], tets[:, [0, 1, 3]], tets[:, [0, 1, 2]]])
        opposite = np.concatenate([tets[:, 0], tets[:, 1], tets[:, 2], tets[:, 3]])
        key = _face_keys(faces)
        order = np.argsort(key)
        wall_nodes = np.concatenate(walls)
        k = np.searchsorted(key[order], _face_keys(wall_nodes))
        if not np.array_equal(key[order][np.minimum(k, len(key) - 1)], _face_keys(wall_nodes)):
            raise RuntimeError("Valve: a wall triangle bounds no tetrahedron of the mesh")
        inward = xyz[where[opposite[order][k]]] - tris.mean(axis=1)
        n = triangle_normals(tris)
        flip = (n * inward).sum(axis=1) > 0
        tris[flip] = tris[flip][:, [0, 2, 1]]
        return tris

    def write_polymesh(self, folder):
        """constant/polyMesh at folder: gmshToFoam of the mesh, the seams joined as a cyclic pair
        with the sector's rotational transform (createPatch), walls in one patch 'wall'. Converted
        once per Valve (the cells' order, which cell_centres() gives, is the written mesh's)."""
        self._convert()
        if os.path.exists(folder):
            shutil.rmtree(folder)
        shutil.copytree(self._polymesh, folder)

    def _convert(self):
        """The OpenFOAM polyMesh of the gmsh mesh, in a folder of its own, and what the study
        asks of it (points, cells, inlet faces)."""
        if self._cells is not None:
            return
        from scaledem.foamio.case import foam_run, minimal_system, write_foam_dict
        self.mesh()
        work = tempfile.mkdtemp(prefix="valve_mesh_")
        weakref.finalize(self, shutil.rmtree, work, True)   # removed with the object
        minimal_system(work, "gmshToFoam")
        msh = os.path.join(work, "valve.msh")
        self.write_msh(msh)
        foam_run(["gmshToFoam", msh], work)
        if self.g["sector"] < 360.0 - 1e-9:
            write_foam_dict(os.path.join(work, "system", "createPatchDict"), _cyclic_dict(self.g["sector"]))
            foam_run(["createPatch", "-overwrite"], work)
        self._polymesh = os.path.join(work, "constant", "polyMesh")
        _set_wall_types(os.path.join(self._polymesh, "boundary"))
        pts, faces, owner, neighbour, patches = read_polymesh(self._polymesh)
        self.points = pts
        cen, vol = cell_centres_and_volumes(pts, faces, owner, neighbour)
        self._cells = dict(centres=cen, volumes=vol)
        start, n = patches["inlet"]
        tri = np.array([pts[f] for f in faces[start:start + n]])   # gmshToFoam's inlet faces are triangles
        self.inlet_face_centres = tri.mean(1)
        self.inlet_face_areas = triangle_areas(tri)


def _face_keys(f):
    """One integer per triangle of node tags (F,3), whatever their order."""
    f = np.sort(np.asarray(f, np.int64), axis=1)
    if f.max() >= 1 << 21:
        raise RuntimeError("Valve: more than 2 million mesh nodes")
    return (f[:, 0] << 42) | (f[:, 1] << 21) | f[:, 2]


def _cyclic_dict(sector):
    """createPatchDict: seam1 (theta = sector) and seam0 (theta = 0) as one cyclic pair, the
    transform a rotation about z."""
    pair = ("    {{\n        name {me};\n        patchInfo\n        {{\n            type cyclic;\n"
            "            neighbourPatch {other};\n            transform rotational;\n"
            "            rotationAxis (0 0 1);\n            rotationCentre (0 0 0);\n"
            "            rotationAngle {angle:g};\n        }}\n        constructFrom patches;\n"
            "        patches ({src});\n    }}\n")
    return ("pointSync false;\npatches\n(\n"
            + pair.format(me="cyclic0", other="cyclic1", angle=sector, src="seam0")
            + pair.format(me="cyclic1", other="cyclic0", angle=-sector, src="seam1") + ");\n")


def _set_wall_types(boundary):
    """gmshToFoam makes every patch a 'patch': the walls are walls."""
    text = open(boundary).read()
    head, sep, rest = text.partition("wall\n")
    if not sep:
        raise RuntimeError(f"Valve: no 'wall' patch in {boundary}")
    rest = rest.replace("type            patch;", "type            wall;", 1).replace("type patch;", "type wall;", 1)
    open(boundary, "w").write(head + sep + rest)
