"""OpenFOAM polyMesh (ASCII) from hexahedra: the one writer every geometry generator uses."""
import os

import numpy as np

# the six faces of a hex (vertices 0-3 bottom, 4-7 top)
_HEX_FACES = np.array([[0, 3, 2, 1], [4, 5, 6, 7], [0, 1, 5, 4], [1, 2, 6, 5], [2, 3, 7, 6], [3, 0, 4, 7]])


def _header(cls, obj, note=""):
    return ("FoamFile\n{\n    version 2.0;\n    format ascii;\n    class %s;\n%s    location \"constant/polyMesh\";\n"
            "    object %s;\n}\n" % (cls, note, obj))


def write_hex_mesh(folder, points, hexes, classify, patch_types):
    """points (P,3), hexes (C,8); classify(point_ids (4,)) -> patch name of a boundary face;
    patch_types: ordered {name: 'patch'|'wall'}. Faces are oriented owner -> neighbour (internal)
    and outward (boundary). Returns {patch: (cells (F,), face point arrays (F,4,3))}."""
    pts, hexes = np.asarray(points, float), np.asarray(hexes)
    faces = hexes[:, _HEX_FACES].reshape(-1, 4)
    cell_of = np.repeat(np.arange(len(hexes)), 6)
    _, inv, cnt = np.unique(np.sort(faces, axis=1), axis=0, return_inverse=True, return_counts=True)
    inv = inv.ravel()
    if cnt.max() > 2:
        raise ValueError("write_hex_mesh: a face is shared by more than two cells")
    order = np.argsort(inv, kind="stable")
    first = np.ones(len(order), bool)
    first[1:] = inv[order][1:] != inv[order][:-1]
    group = np.cumsum(first) - 1
    second = np.full(len(cnt), -1)
    second[group[~first]] = order[~first]
    cc = pts[hexes].mean(axis=1)
    internal, boundary = [], {name: [] for name in patch_types}
    for g, f0 in enumerate(order[first]):
        if cnt[g] == 2:
            f1 = second[g]
            c0, c1 = cell_of[f0], cell_of[f1]
            if c0 > c1:
                f0, c0, c1 = f1, c1, c0
            internal.append((c0, c1, f0))
        else:
            name = classify(faces[f0])
            if name not in boundary:
                raise ValueError(f"write_hex_mesh: classify gave unknown patch '{name}'")
            boundary[name].append((cell_of[f0], f0))
    internal.sort()

    def towards(f, x):
        v = pts[faces[f]]
        n = np.cross(v[1] - v[0], v[2] - v[0]) + np.cross(v[2] - v[0], v[3] - v[0])
        return faces[f] if np.dot(n, x - v.mean(0)) > 0 else faces[f][::-1]

    out, owner, neigh = [], [], []
    for c0, c1, f in internal:
        out.append(towards(f, cc[c1]))
        owner.append(c0)
        neigh.append(c1)
    starts, result = {}, {}
    for name in patch_types:
        starts[name] = len(out)
        items = sorted(boundary[name])
        for c, f in items:
            out.append(towards(f, cc[c])[::-1])  # outward
            owner.append(c)
        result[name] = (np.array([c for c, _ in items], int), pts[np.array([out[starts[name] + k] for k in range(len(items))], int)]
                        if items else np.zeros((0, 4, 3)))
    os.makedirs(folder, exist_ok=True)
    with open(os.path.join(folder, "points"), "w") as fh:
        fh.write(_header("vectorField", "points") + "%d\n(\n" % len(pts))
        fh.writelines("(%.12g %.12g %.12g)\n" % tuple(p) for p in pts)
        fh.write(")\n")
    with open(os.path.join(folder, "faces"), "w") as fh:
        fh.write(_header("faceList", "faces") + "%d\n(\n" % len(out))
        fh.writelines("4(%d %d %d %d)\n" % tuple(f) for f in out)
        fh.write(")\n")
    note = '    note "nPoints:%d nCells:%d nFaces:%d nInternalFaces:%d";\n' % (len(pts), len(hexes), len(out), len(internal))
    for name, data in (("owner", owner), ("neighbour", neigh)):
        with open(os.path.join(folder, name), "w") as fh:
            fh.write(_header("labelList", name, note) + "%d\n(\n" % len(data))
            fh.writelines("%d\n" % d for d in data)
            fh.write(")\n")
    with open(os.path.join(folder, "boundary"), "w") as fh:
        fh.write(_header("polyBoundaryMesh", "boundary") + "%d\n(\n" % len(patch_types))
        for name, typ in patch_types.items():
            fh.write("    %s\n    {\n        type %s;\n        nFaces %d;\n        startFace %d;\n    }\n"
                     % (name, typ, len(boundary[name]), starts[name]))
        fh.write(")\n")
    return result


def quad_areas(quads):
    """Areas of (F,4,3) planar-ish quads."""
    q = np.asarray(quads)
    return 0.5 * np.linalg.norm(np.cross(q[:, 2] - q[:, 0], q[:, 3] - q[:, 1]), axis=1)


def write_conduit_mesh(folder, points, hexes, on_inlet, on_outlet):
    """A conduit's mesh with patches inlet, outlet (predicates on a boundary face's point ids)
    and wall (the rest). Returns the inlet faces' centres and areas, in patch order."""
    def classify(ids):
        return "inlet" if on_inlet(ids) else "outlet" if on_outlet(ids) else "wall"

    p = write_hex_mesh(folder, points, hexes, classify, {"inlet": "patch", "outlet": "patch", "wall": "wall"})
    return p["inlet"][1].mean(1), quad_areas(p["inlet"][1])


def _foam_list(path):
    """The list body of an ASCII OpenFOAM list file: (count, text between its outer brackets)."""
    import re
    text = open(path).read()
    m = re.search(r"^\s*(\d+)\s*\n\s*\(", text[text.index("}") + 1:], re.M)
    if not m:
        raise ValueError(f"{path}: no ASCII list found (binary meshes are not read)")
    start = text.index("}") + 1 + m.end()
    return int(m.group(1)), text[start:text.rindex(")")]


def read_polymesh(folder):
    """An ASCII polyMesh of triangles-or-more faces: points (P,3), faces (list of index arrays),
    owner (F,), neighbour (N,), patches {name: (startFace, nFaces)} in file order."""
    import re
    n, body = _foam_list(os.path.join(folder, "points"))
    pts = np.array(body.replace("(", " ").replace(")", " ").split(), float).reshape(n, 3)
    n, body = _foam_list(os.path.join(folder, "faces"))
    faces = [np.array(f.split(), int) for f in re.findall(r"\d+\(([^)]*)\)", body)]
    if len(faces) != n:
        raise ValueError(f"{folder}/faces: {len(faces)} faces read, header says {n}")
    owner = np.array(_foam_list(os.path.join(folder, "owner"))[1].split(), int)
    neighbour = np.array(_foam_list(os.path.join(folder, "neighbour"))[1].split(), int)
    text = open(os.path.join(folder, "boundary")).read()
    patches = {m.group(1): (int(m.group(3)), int(m.group(2))) for m in re.finditer(
        r"(\w+)\s*\{[^}]*?nFaces\s+(\d+);[^}]*?startFace\s+(\d+);[^}]*\}", text)}
    return pts, faces, owner, neighbour, patches


def cell_centres_and_volumes(pts, faces, owner, neighbour):
    """Cell centres (the mean of the face centres: exact for tetrahedra) and volumes
    (divergence theorem over the faces, each fanned into triangles from its first point)."""
    nc = int(max(owner.max(), neighbour.max() if len(neighbour) else -1)) + 1
    fc, S = np.zeros((len(faces), 3)), np.zeros((len(faces), 3))
    sizes = np.array([len(f) for f in faces])
    for m in np.unique(sizes):   # faces of one size at a time, vectorised
        k = np.flatnonzero(sizes == m)
        v = pts[np.array([faces[j] for j in k])]   # (K, m, 3)
        fc[k] = v.mean(1)
        S[k] = 0.5 * np.cross(v[:, 1:-1] - v[:, :1], v[:, 2:] - v[:, :1]).sum(1)
    nb = len(neighbour)
    cen, cnt, vol = np.zeros((nc, 3)), np.zeros(nc), np.zeros(nc)
    np.add.at(cen, owner, fc)
    np.add.at(cnt, owner, 1)
    np.add.at(cen, neighbour, fc[:nb])
    np.add.at(cnt, neighbour, 1)
    flux = (fc * S).sum(1) / 3
    np.add.at(vol, owner, flux)
    np.add.at(vol, neighbour, -flux[:nb])
    return cen / cnt[:, None], vol
