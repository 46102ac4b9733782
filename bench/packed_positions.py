"""Pre-packed sphere positions for the contact-law speed benchmark, one text file that YADE and
LIGGGHTS both load: n equal spheres on an FCC lattice whose nearest-neighbour distance is
(1 - overlap) * 2r, so every lattice neighbour pair overlaps by overlap * 2r (12 contacts for an
interior sphere), plus a small seeded jitter that keeps every such overlap > 0, in a closed box
of 6 walls (infinite planes) each placed so that the spheres next to it overlap it by the same
overlap * 2r. Deterministic: the same arguments give the same file, byte for byte.

File: '#' lines, the first holding the scene as JSON (n, r, box, ...), then 'x y z' per sphere
(repr precision, so every code reads the same doubles).
    /usr/bin/python3 bench/packed_positions.py n=1000 out=/tmp/p1000.txt   (prints the check)"""
import json
import math
import os
import sys

import numpy as np

HEADER = "# packed_positions "


def lattice_sites(n):
    """(nx, ny, nz) of the simple-cubic grid whose even sites (i+j+k even: FCC) hold the spheres,
    nx <= ny <= nz (z vertical). With nx*ny*nz = 2n and one side even the box holds exactly n
    sites, every wall face complete; the most cube-like such box is taken when its sides differ
    by at most 3x, otherwise a near-cubic box whose top layer is only partly filled."""
    best = None
    for nx in range(2, int(round((2 * n) ** (1 / 3))) + 2):
        for ny in range(nx, int(math.sqrt(2 * n / nx)) + 2):
            if (2 * n) % (nx * ny):
                continue
            nz = 2 * n // (nx * ny)
            if nz < ny:
                continue
            if best is None or nz / nx < best[2] / best[0]:
                best = (nx, ny, nz)
    if best is not None and best[2] / best[0] <= 3:
        return best, True
    m = max(2, int(round((2 * n) ** (1 / 3))))
    return (m, m, int(math.ceil(2 * n / (m * m)))), False


def generate(n, r=1e-3, overlap=0.01, jitter=0.1, seed=1):
    """Centres (n, 3) and the scene dict. overlap: neighbour overlap over the diameter 2r;
    jitter: half-width of the uniform per-coordinate jitter, as a fraction of the overlap depth
    (a pair's overlap changes by at most 2*sqrt(3)*jitter of it, so jitter < 0.28 keeps all > 0)."""
    if not (n >= 2 and r > 0 and 0 < overlap < 0.1 and 0 <= jitter < 0.25):
        raise ValueError(f"packed_positions: need n >= 2, r > 0, 0 < overlap < 0.1, 0 <= jitter < 0.25; "
                         f"got n={n}, r={r}, overlap={overlap}, jitter={jitter}")
    depth = overlap * 2 * r          # overlap depth of every lattice pair and of every wall contact
    d = 2 * r - depth                # nearest-neighbour distance
    s = d / math.sqrt(2)             # simple-cubic grid step (FCC cube edge 2s)
    (nx, ny, nz), exact = lattice_sites(n)
    i, j, k = np.meshgrid(np.arange(nx), np.arange(ny), np.arange(nz), indexing="ij")
    ijk = np.stack([i.ravel(), j.ravel(), k.ravel()], 1)
    ijk = ijk[ijk.sum(1) % 2 == 0]
    ijk = ijk[np.lexsort((ijk[:, 0], ijk[:, 1], ijk[:, 2]))][:n]  # layer by layer from the bottom
    c0 = r - depth                   # first centre from its wall: overlap `depth` with it
    pos = c0 + ijk * s
    hi = [c0 + (m - 1) * s + (r - depth) for m in (nx, ny)] + [pos[:, 2].max() + (r - depth)]
    rng = np.random.default_rng(seed)
    pos = pos + rng.uniform(-jitter * depth, jitter * depth, pos.shape)
    scene = dict(n=n, r=r, lattice="fcc", overlap_over_diameter=overlap, overlap_depth=depth,
                 neighbour_distance=d, sites=[nx, ny, nz], complete_faces=exact, jitter_over_depth=jitter,
                 seed=seed, box_lo=[0.0, 0.0, 0.0], box_hi=hi,
                 walls="6 infinite planes x=0, x=Lx, y=0, y=Ly, z=0, z=Lz (closed box, top wall included)")
    return pos, scene


def write(path, pos, scene):
    with open(path, "w") as fh:
        fh.write(HEADER + json.dumps(scene, sort_keys=True) + "\n")
        fh.write("# x y z [m], one sphere a line\n")
        for x, y, z in pos:
            fh.write(f"{x!r} {y!r} {z!r}\n")


def load(path):
    """(centres (n, 3), scene dict) of a file written by write()."""
    with open(path) as fh:
        first = fh.readline()
    if not first.startswith(HEADER):
        raise ValueError(f"{path}: not a packed_positions file (first line must start with '{HEADER.strip()}')")
    scene = json.loads(first[len(HEADER):])
    pos = np.loadtxt(path, comments="#", ndmin=2)
    if pos.shape != (scene["n"], 3):
        raise ValueError(f"{path}: {pos.shape[0]} positions, header says n={scene['n']}")
    return pos, scene


def contact_stats(pos, r, lo, hi):
    """Geometric contacts of equal spheres (radius r) in the box lo..hi: pairs with overlap > 0
    and sphere-wall contacts with overlap > 0, each with its overlap range [m]."""
    from scipy.spatial import cKDTree
    pairs = cKDTree(pos).query_pairs(2 * r, output_type="ndarray")
    ov = 2 * r - np.linalg.norm(pos[pairs[:, 0]] - pos[pairs[:, 1]], axis=1)
    ov = ov[ov > 0]
    lo, hi = np.asarray(lo), np.asarray(hi)
    wov = np.concatenate([r - (pos - lo), r - (hi - pos)], 1).ravel()
    wov = wov[wov > 0]
    return dict(pair_contacts=int(len(ov)), contacts_per_sphere=2 * len(ov) / len(pos),
                pair_overlap_min=float(ov.min()) if len(ov) else None, pair_overlap_max=float(ov.max()) if len(ov) else None,
                wall_contacts=int(len(wov)), wall_overlap_min=float(wov.min()) if len(wov) else None,
                wall_overlap_max=float(wov.max()) if len(wov) else None)


def make(path, n, **kw):
    """Writes the file for n and reads it back (so the caller holds the file's doubles); checks
    that every pair and wall contact of the lattice overlaps; returns (centres, scene, stats)."""
    pos, scene = generate(n, **kw)
    write(path, pos, scene)
    pos, scene = load(path)
    stats = contact_stats(pos, scene["r"], scene["box_lo"], scene["box_hi"])
    if not (stats["pair_contacts"] and stats["pair_overlap_min"] > 0 and stats["wall_contacts"] and stats["wall_overlap_min"] > 0):
        raise AssertionError(f"packed_positions n={n}: a lattice contact does not overlap: {stats}")
    return pos, scene, stats


if __name__ == "__main__":
    sys.path.insert(0, os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
    from scaledem.study.scene_tools import parse_args
    P = parse_args(dict(n=1000, out="packed.txt", r=1e-3, overlap=0.01, jitter=0.1, seed=1))
    _, sc, st = make(P["out"], P["n"], r=P["r"], overlap=P["overlap"], jitter=P["jitter"], seed=P["seed"])
    print(json.dumps(dict(scene=sc, stats=st)))
