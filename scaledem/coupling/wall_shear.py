"""The wall's shear rate from a fluid case, per YADE wall element: what the capture model's rolling
criterion reads (CaptureEngine.setWallShear, `[contact] sticking = "edges"`).

Per wall face of the mesh (patches of type wall): the owner cell's velocity along the wall over the
distance from the face centre to the cell centre, times (nu + nu_t at the wall) / nu where the case
has a nut field (the wall function's viscosity: the wall shear stress over mu, as OpenFOAM's
wallShearStress function object computes it). A first-cell estimate: for a parabolic profile it is
low by y / (2 R) (y the cell centre's distance, R the pipe radius). Each wall element takes the value
of the nearest wall face centre."""
import os
import re

import numpy as np

from scaledem.foamio.polymesh import cell_centres_and_volumes, read_polymesh
from scaledem.foamio.foam_fields import read_internal_field


def wall_patches(mesh_dir):
    """Names of the patches of type wall in a polyMesh's boundary file."""
    text = open(os.path.join(mesh_dir, "boundary")).read()
    return [m.group(1) for m in re.finditer(r"(\w+)\s*\{[^}]*?\btype\s+wall;", text)]


def read_patch_values(path, patch, n):
    """The `value` of one patch of an ASCII field file: (n,) scalars (uniform ones repeated), or None
    if the patch gives none."""
    text = open(path).read()
    m = re.search(r"\b" + re.escape(patch) + r"\s*\{([^}]*)\}", text[text.index("boundaryField"):])
    if not m:
        return None
    body = m.group(1)
    u = re.search(r"value\s+uniform\s+([^;]+);", body)
    if u:
        return np.full(n, float(u.group(1)))
    nu = re.search(r"value\s+nonuniform\s+List<scalar>\s*(\d+)\s*\(([^)]*)\)", body)
    if not nu:
        return None
    vals = np.array(nu.group(2).split(), float)
    if len(vals) != n:
        raise ValueError(f"{path}: patch {patch}: {len(vals)} values, the mesh has {n} faces")
    return vals


def face_shear(case_dir, time_dir, nu):
    """(face centres (F, 3), shear rate vectors (F, 3) [1/s]) of the wall faces of a case at one time
    folder; nu the kinematic viscosity [m2/s]."""
    mesh = os.path.join(case_dir, "constant", "polyMesh")
    if not os.path.isdir(mesh):
        raise FileNotFoundError(f"wall shear: no mesh in {mesh}")
    if not nu > 0:
        raise ValueError(f"wall shear: the kinematic viscosity must be > 0, got {nu}")
    pts, faces, owner, neighbour, patches = read_polymesh(mesh)
    centres, _ = cell_centres_and_volumes(pts, faces, owner, neighbour)
    folder = os.path.join(case_dir, time_dir)
    U = np.atleast_2d(read_internal_field(os.path.join(folder, "U")))
    if len(U) == 1:
        U = np.repeat(U, len(centres), axis=0)
    nut_path = os.path.join(folder, "nut")
    xs, gs = [], []
    for name in wall_patches(mesh):
        start, n = patches[name]
        k = np.arange(start, start + n)
        v = [pts[faces[j]] for j in k]
        fc = np.array([p.mean(0) for p in v])
        S = np.array([0.5 * np.cross(p[1:-1] - p[:1], p[2:] - p[:1]).sum(0) for p in v])
        nrm = S / np.linalg.norm(S, axis=1)[:, None]   # out of the fluid (OpenFOAM's boundary faces)
        c = owner[k]
        y = np.einsum("ij,ij->i", fc - centres[c], nrm)
        if np.any(y <= 0):
            raise ValueError(f"wall shear: patch {name}: a cell centre on or beyond its wall face")
        u = U[c]
        ut = u - np.einsum("ij,ij->i", u, nrm)[:, None] * nrm
        factor = 1.0
        if os.path.exists(nut_path):
            nut = read_patch_values(nut_path, name, n)
            if nut is not None:
                factor = (1 + nut / nu)[:, None]
        xs.append(fc)
        gs.append(factor * ut / y[:, None])
    if not xs:
        raise ValueError(f"wall shear: {mesh}/boundary has no patch of type wall")
    return np.concatenate(xs), np.concatenate(gs)


def element_shear(case_dir, time_dir, nu, triangles):
    """Shear rate vectors (T, 3) [1/s] of YADE wall elements (triangles (T, 3, 3)): each the
    nearest wall face's."""
    from scipy.spatial import cKDTree
    x, g = face_shear(case_dir, time_dir, nu)
    _, j = cKDTree(x).query(np.asarray(triangles, float).mean(1))
    return g[j]
