"""The deposit of a capture-model run (issues 12-13). A captured crystal is deposit for good (the
capture model has no detachment), so the deposit is counted from the captures, not from contacts:
a crystal's region is that of the wall element it was captured on (CaptureEngine.anchors: the wall
of its own capture, or of the deposit crystal it landed on). It stands in for the plugin's
DepositTracker in the study (the same attributes and calls; nothing freezes or thaws).

With [deposit] model = "wallLayer" the fluid feels every deposit crystal as the porous wall layer
(coupling/scalePimpleFoam/deposit/wallLayer; the crystal is written to constant/depositCrystals and
taken out of the coupling's particle list), and a buried crystal leaves YADE: only the deposit's
surface stays as static bodies that crystals in flight can meet. Buried: no position within the
particle range of its surface where a new crystal of its size could sit, among the deposit and the
wall (probe centres at 2r and 2r + delta_pp from its centre, N_PROBES directions each). Nothing in a
capture deposit moves, so a buried crystal stays buried and only crystals near a new deposit
crystal are tested again."""
import math

import numpy as np

N_PROBES = 48
# archived crystals are written to constant/depositCrystals under keys from here on (YADE reuses an
# erased body's id)
ARCHIVE_KEY0 = 10 ** 9


def directions(n=N_PROBES):
    """n nearly uniform unit vectors (a Fibonacci sphere)."""
    k = np.arange(n) + 0.5
    z = 1 - 2 * k / n
    phi = math.pi * (3 - math.sqrt(5)) * k
    s = np.sqrt(1 - z * z)
    return np.stack([s * np.cos(phi), s * np.sin(phi), z], axis=1)


class WallDistance:
    """Signed distance to a closed wall of outward triangles: > 0 inside the fluid."""

    def __init__(self, tris):
        from scipy.spatial import cKDTree
        self.tris = np.asarray(tris, float)
        c = self.tris.mean(axis=1)
        self.reach = float(np.linalg.norm(self.tris - c[:, None, :], axis=2).max())
        self.tree = cKDTree(c)
        n = np.cross(self.tris[:, 1] - self.tris[:, 0], self.tris[:, 2] - self.tris[:, 0])
        self.normal = n / np.linalg.norm(n, axis=1)[:, None]

    def __call__(self, points, radius):
        """Signed distance [m] of points (N,3) whose own size is radius (a bound for the search)."""
        from postproc.deposit_structure import triangle_distance
        p = np.asarray(points, float).reshape(-1, 3)
        out = np.full(len(p), np.inf)
        centre = p.mean(axis=0)
        spread = float(np.linalg.norm(p - centre, axis=1).max()) if len(p) else 0.0
        near = self.tree.query_ball_point(centre, spread + self.reach + 4 * radius)
        if not near:
            return out
        T = self.tris[near]
        d = triangle_distance(p, T)
        k = d.argmin(axis=1)
        inside = ((p - T[k, 0]) * self.normal[near][k]).sum(axis=1) < 0
        return np.where(inside, d[np.arange(len(p)), k], -d[np.arange(len(p)), k])


class CapturedDeposit:
    def __init__(self, wall_tris, range_pp, layer=False, case_dir=None):
        self.regionNames, self.regionMass, self.regionCount = ["unassigned"], [0.0], [0]
        self.adheredMass, self.adheredCount, self.nFrozen, self.nThawed = 0.0, 0, 0, 0
        self.wall_region = {}          # facet id -> region index
        self.range_pp, self.layer, self.case_dir = float(range_pp), bool(layer), case_dir
        self.wall = WallDistance(wall_tris)
        self.archived = {}             # key -> (centre, radius, region index, mass): out of the DEM
        self.next_key = ARCHIVE_KEY0
        self.in_layer = set()          # deposit crystals handed to the fluid's layer (out of the coupling)
        self.exposed = set()           # tested and found with room around them
        self.fc = None
        self.just_archived = []
        self._region = {}              # body id -> region index of the deposit bodies

    # --- the DepositTracker interface the study uses ------------------------------------------
    def setRegion(self, name, ids):
        if name not in self.regionNames:
            self.regionNames.append(name)
            self.regionMass.append(0.0)
            self.regionCount.append(0)
        k = self.regionNames.index(name)
        for i in ids:
            self.wall_region[int(i)] = k

    def bodyRegion(self, i):
        return self._region.get(i, -1)

    def adheredIds(self):
        return list(self._region)

    def frozenState(self):
        return [], []

    def restState(self):
        return [], [], [], 0

    def restoreFrozen(self, ids, forces):
        pass

    def restoreRest(self, ids, times, positions, since):
        pass

    # --- the deposit ---------------------------------------------------------------------------
    def attach(self, fc):
        """The FoamCoupling engine: deposit crystals given to the layer leave its particle list."""
        self.fc = fc

    def update(self):
        from yade import O
        cap = next(e for e in O.engines if e.label == "capture")
        anchors = cap.anchors()
        region = {i: self.wall_region.get(w, 0) for i, w in anchors.items()}
        self.just_archived = []
        if self.layer:
            self._to_layer(O, region)
        self._region = region
        mass = [0.0] * len(self.regionNames)
        count = [0] * len(self.regionNames)
        for i, k in region.items():
            mass[k] += O.bodies[i].state.mass
            count[k] += 1
        for x, r, k, m in self.archived.values():
            mass[k] += m
            count[k] += 1
        self.regionMass, self.regionCount = mass, count
        self.adheredMass, self.adheredCount = float(sum(mass)), int(sum(count))

    @property
    def archivedMass(self):
        return float(sum(m for _, _, _, m in self.archived.values()))

    def _to_layer(self, O, region):
        new = [i for i in region if i not in self.in_layer]
        for i in new:
            if self.fc is not None:
                self.fc.eraseId(i)
            self.in_layer.add(i)
        if not new:
            return
        buried = self._buried(O, region, new)
        self.just_archived = list(buried)   # body ids now free for YADE to reuse
        for i in buried:
            b = O.bodies[i]
            self.archived[self.next_key] = (np.array(b.state.pos), b.shape.radius, region[i], b.state.mass)
            self.next_key += 1
            self.in_layer.discard(i)
            self.exposed.discard(i)
            del region[i]
            O.bodies.erase(i)
        self.write_layer(O, region)

    def _geometry(self, O, ids):
        """Centres and radii of the deposit bodies ids, then of them and the archived crystals."""
        pos = np.array([O.bodies[i].state.pos for i in ids]).reshape(-1, 3)
        rad = np.array([O.bodies[i].shape.radius for i in ids])
        arch = list(self.archived.values())
        allpos = np.concatenate([pos, np.array([a[0] for a in arch]).reshape(-1, 3)])
        allrad = np.concatenate([rad, np.array([a[1] for a in arch])])
        return pos, rad, allpos, allrad

    def _buried(self, O, region, new):
        """Deposit crystals (bodies) with no room left for a crystal within the particle range."""
        from scipy.spatial import cKDTree
        ids = list(region)
        pos, rad, allpos, allrad = self._geometry(O, ids)
        tree = cKDTree(allpos)
        rmax = float(allrad.max())
        index = {i: k for k, i in enumerate(ids)}
        # a new crystal changes the room around those within reach of it
        reach = 4 * rmax + self.range_pp
        newpos = np.array([O.bodies[i].state.pos for i in new]).reshape(-1, 3)
        test = set(new)
        for near in cKDTree(newpos).query_ball_tree(cKDTree(pos), reach):
            test.update(ids[k] for k in near)
        U = directions()
        out = []
        for i in sorted(test):
            k = index[i]
            x, r = pos[k], rad[k]
            probes = np.concatenate([x + 2 * r * (1 + 1e-6) * U, x + (2 * r + self.range_pp) * U])
            free = self.wall(probes, r) >= r
            for j, p in enumerate(probes):
                if not free[j]:
                    continue
                for m in tree.query_ball_point(p, r + rmax):
                    if m != k and np.linalg.norm(p - allpos[m]) < r + allrad[m]:
                        free[j] = False
                        break
                if free[j]:
                    break
            if free.any():
                self.exposed.add(i)
            else:
                out.append(i)
        return out

    def write_layer(self, O, region=None):
        """constant/depositCrystals: every deposit crystal, bodies and archived."""
        from coupling.yadefoam import write_deposit_crystals
        region = self._region if region is None else region
        ids = list(region) + list(self.archived)
        pos = [O.bodies[i].state.pos for i in region] + [a[0] for a in self.archived.values()]
        d = [2 * O.bodies[i].shape.radius for i in region] + [2 * a[1] for a in self.archived.values()]
        write_deposit_crystals(self.case_dir, ids, pos, d)

    def contact_counts(self, tol=1e-6):
        """{body id: contacts} of the deposit bodies at the last update: deposit neighbours (bodies
        and archived) and the wall touching within tol x r."""
        from scipy.spatial import cKDTree
        from yade import O
        ids = list(self._region)
        if not ids:
            return {}
        pos, rad, allpos, allrad = self._geometry(O, ids)
        pairs = cKDTree(allpos).query_pairs(2 * allrad.max() * (1 + tol), output_type="ndarray")
        touch = pairs[np.linalg.norm(allpos[pairs[:, 0]] - allpos[pairs[:, 1]], axis=1)
                      <= (allrad[pairs[:, 0]] + allrad[pairs[:, 1]]) * (1 + tol)]
        n = np.bincount(touch.ravel(), minlength=len(allpos))[:len(ids)]
        on_wall = self.wall(pos, rad.max()) <= rad * (1 + tol)   # one call: all wall elements at once
        return {i: int(n[k] + on_wall[k]) for k, i in enumerate(ids)}

    # --- checkpoint ----------------------------------------------------------------------------
    def state(self):
        a = list(self.archived.items())
        return dict(archived_ids=np.array([i for i, _ in a], int),
                    archived_pos=np.array([v[0] for _, v in a]).reshape(-1, 3),
                    archived_radius=np.array([v[1] for _, v in a], float),
                    archived_region=np.array([v[2] for _, v in a], int),
                    archived_mass=np.array([v[3] for _, v in a], float))

    def restore(self, arr):
        self.archived = {int(i): (np.array(x), float(r), int(k), float(m)) for i, x, r, k, m in zip(
            arr["archived_ids"], arr["archived_pos"], arr["archived_radius"], arr["archived_region"], arr["archived_mass"])}
        self.next_key = max(self.archived, default=ARCHIVE_KEY0 - 1) + 1
