"""The deposit of a capture-model run (issues 12-13). A captured crystal is deposit for good (the
capture model has no detachment), so the deposit is counted from the captures, not from contacts:
a crystal's region is that of the wall element it was captured on (CaptureEngine.anchors: the wall
of its own capture, or of the deposit crystal it landed on). It stands in for the plugin's
DepositTracker in the study (the same attributes and calls; nothing freezes or thaws).

With [deposit] model = "wallLayer" the fluid feels every deposit crystal as the porous wall layer
(coupling/scalePimpleFoam/deposit/wallLayer; the crystal is written to constant/depositCrystals and
taken out of the coupling's particle list), and a buried crystal leaves YADE: only the deposit's
surface stays as static bodies that crystals in flight can meet ([deposit] surface = "bodies"), or,
with surface = "held", every deposit crystal leaves YADE at the first update after its capture and
CaptureEngine holds it as a sphere that crystals in flight are still captured on, land on and
settle against (CaptureEngine.hold: the deposit then costs YADE's collider and integrator nothing,
and no burial test is needed). Buried: no position within the
particle range of its surface where a new crystal of its size could sit, among the deposit and the
wall (probe centres at 2r and 2r + delta_pp from its centre, N_PROBES directions each). Nothing in a
capture deposit moves, so a buried crystal stays buried and only crystals near a new deposit
crystal are tested again."""
import math

import numpy as np

from scaledem.geometry.triangles import paired_triangle_distance, triangle_normals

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
        n = triangle_normals(self.tris)
        self.normal = n / np.linalg.norm(n, axis=1)[:, None]

    def __call__(self, points, radius):
        """Signed distance [m] of points (N,3) to the wall; +inf for a point farther than 4 radius
        from every wall element (each point is tested against the elements near it only: the cost
        grows with the points, not with points x wall)."""
        p = np.asarray(points, float).reshape(-1, 3)
        out = np.full(len(p), np.inf)
        if not len(p):
            return out
        near = self.tree.query_ball_point(p, self.reach + 4 * radius)
        counts = np.array([len(n) for n in near])
        if not counts.sum():
            return out
        pk = np.repeat(np.arange(len(p)), counts)
        tk = np.concatenate([np.asarray(n, int) for n in near if n])
        d = paired_triangle_distance(p[pk], self.tris[tk])
        order = np.lexsort((d, pk))   # by point, nearest element first
        first = order[np.r_[0, np.flatnonzero(np.diff(pk[order])) + 1]]
        k, t, dist = pk[first], tk[first], d[first]
        inside = ((p[k] - self.tris[t, 0]) * self.normal[t]).sum(axis=1) < 0
        out[k] = np.where(inside, dist, -dist)
        return out


class CapturedDeposit:
    def __init__(self, wall_tris, range_pp, layer=False, case_dir=None, held=False):
        """layer: the fluid feels the deposit as its wall layer; held (with layer): every deposit
        crystal leaves YADE at the first update after its capture, and CaptureEngine holds it as a
        sphere that crystals in flight still meet (CaptureEngine.hold); without it only buried ones
        leave, and the surface stays as static bodies."""
        self.regionNames, self.regionMass, self.regionCount = ["unassigned"], [0.0], [0]
        self.adheredMass, self.adheredCount, self.nFrozen, self.nThawed = 0.0, 0, 0, 0
        self.wall_region = {}          # facet id -> region index
        self.range_pp, self.layer, self.case_dir = float(range_pp), bool(layer), case_dir
        self.held = bool(held) and self.layer
        self.wall = WallDistance(wall_tris)
        self.archived = {}             # key -> (centre, radius, region index, mass): out of the DEM
        self.next_key = ARCHIVE_KEY0
        self.in_layer = set()          # deposit crystals handed to the fluid's layer (out of the coupling)
        self.exposed = set()           # tested and found with room around them
        self._free_probe = {}          # body id -> (direction, shell) of the probe last found free
        # body id -> per probe (shell x N_PROBES + direction): clear of the wall (1), not (0), not
        # tested (-1); the wall and a crystal's probes never move, so each is tested once (testing
        # them at every retest was the largest per-output cost)
        self._wall_clear = {}
        self.fc = None
        self.just_archived = []
        self._region = {}              # body id -> region index of the deposit bodies
        # the deposit bodies never move: their centre, radius and mass are read once, and each one's
        # contacts (deposit neighbours and wall) counted when it arrives, its neighbours' raised by one
        self._geom = {}                # body id -> (centre, radius, mass)
        self._touch = {}               # body id -> contacts
        # each deposit crystal's line of constant/depositCrystals, made once (the file is rewritten
        # as the deposit grows; formatting every crystal each time made it O(deposit) per output)
        self._line = {}                # body id -> line
        self._archived_lines = {}      # archive key -> line
        self._unwritten = []           # lines archived since the file was last written
        self.file = None               # constant/depositCrystals (a DepositFile from the first write on)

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
        return sorted(self._region)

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
        """The captures since the last update join the deposit (its bodies never move and a capture
        is for good, so only the new ones are read: the per-output cost follows the capture rate,
        not the deposit's size)."""
        from yade import O
        cap = next(e for e in O.engines if e.label == "capture")
        anchors = cap.anchors()
        self.just_archived = []
        new = [i for i in anchors if i not in self._geom]
        if len(self._region) + len(new) != len(anchors):
            raise RuntimeError(f"CapturedDeposit: {len(self._region)} deposit bodies known and {len(new)} new, but the "
                               f"capture engine has {len(anchors)}: a deposit body was erased outside the deposit")
        for i in new:
            b = O.bodies[i]
            self._geom[i] = (np.array(b.state.pos), float(b.shape.radius), float(b.state.mass))
            k = self._region[i] = self.wall_region.get(anchors[i], 0)
            self.regionMass[k] += self._geom[i][2]
            self.regionCount[k] += 1
        if self.layer:
            self._to_layer(O, new, cap)
        else:   # contacts matter for the particles' validity check only
            self._count_contacts(new)
        self.adheredMass, self.adheredCount = float(sum(self.regionMass)), int(sum(self.regionCount))

    @property
    def archivedMass(self):
        return float(sum(m for _, _, _, m in self.archived.values()))

    def _to_layer(self, O, new, cap):
        """The new deposit bodies leave the coupling for the fluid's layer; those buried (all, when
        held) leave YADE."""
        from scaledem.coupling.deposit_file import deposit_crystal_lines
        for i in new:
            if self.fc is not None:
                self.fc.eraseId(i)
            self.in_layer.add(i)
        if not new:
            return
        buried = list(new) if self.held else self._buried(self._region, new)
        if self.held:
            cap.hold(buried)
        gone = set(buried)
        stay = [i for i in new if i not in gone]
        if stay:
            x, r, _ = zip(*(self._geom[i] for i in stay))
            self._line.update(zip(stay, deposit_crystal_lines(stay, x, 2 * np.array(r))))
        self.just_archived = list(buried)   # body ids now free for YADE to reuse
        for i in buried:
            x, r, m = self._geom[i]
            self._archive(self.next_key, x, r, self._region[i], m)
            self.next_key += 1
            self.in_layer.discard(i)
            self.exposed.discard(i)
            self._free_probe.pop(i, None)
            self._wall_clear.pop(i, None)
            del self._region[i], self._geom[i]
            self._line.pop(i, None)
            self._touch.pop(i, None)
            O.bodies.erase(i)
        self.write_layer()

    def _geometry(self, ids):
        """Centres and radii of the deposit bodies ids, then of them and the archived crystals."""
        pos = np.array([self._geom[i][0] for i in ids]).reshape(-1, 3)
        rad = np.array([self._geom[i][1] for i in ids])
        arch = list(self.archived.values())
        allpos = np.concatenate([pos, np.array([a[0] for a in arch]).reshape(-1, 3)])
        allrad = np.concatenate([rad, np.array([a[1] for a in arch])])
        return pos, rad, allpos, allrad

    def _buried(self, region, new):
        """Deposit crystals (bodies) with no room left for a crystal within the particle range."""
        from scipy.spatial import cKDTree
        ids = sorted(region)
        pos, rad, allpos, allrad = self._geometry(ids)
        tree = cKDTree(allpos)
        rmax = float(allrad.max())
        index = {i: k for k, i in enumerate(ids)}
        # a new crystal changes the room around those within reach of it
        reach = 4 * rmax + self.range_pp
        newpos = np.array([self._geom[i][0] for i in new]).reshape(-1, 3)
        test = set(new)
        for near in cKDTree(newpos).query_ball_tree(cKDTree(pos), reach):
            test.update(ids[k] for k in near)
        test = sorted(test)
        if not test:
            return []
        # the probes in batches of directions spread over the sphere, all open crystals at once: a
        # crystal is exposed at its first probe free of the wall and of every crystal (its own
        # centre is 2r away: never in the way); only buried ones try every probe
        U = directions()[np.random.default_rng(0).permutation(N_PROBES)]
        ks = np.array([index[i] for i in test])
        x, r = pos[ks], rad[ks]
        open_ = np.ones(len(test), bool)
        kk = min(4, len(allpos))   # the nearest few: equal crystals need the nearest only

        wall_clear = np.stack([self._wall_clear.get(i, np.full(2 * N_PROBES, -1, np.int8)) for i in test])

        def free_at(P, rp, k, probe):
            """Probe centres P (probe number probe of test crystal k) free of every crystal and of
            the wall, for crystals of radius rp."""
            dist, near = tree.query(P, k=kk, distance_upper_bound=2 * rmax * (1 + 1e-9))
            dist, near = dist.reshape(len(P), kk), near.reshape(len(P), kk)
            found = near < len(allpos)
            other = np.where(found, allrad[np.minimum(near, len(allpos) - 1)], 0.0)
            free = ~(found & (dist < rp[:, None] + other)).any(axis=1)
            f = np.flatnonzero(free)   # the wall only for probes no crystal is in (in a pile, most are)
            new = f[wall_clear[k[f], probe[f]] < 0]
            if len(new):
                wall_clear[k[new], probe[new]] = self.wall(P[new], rmax) >= rp[new]
            free[f] = wall_clear[k[f], probe[f]] == 1
            return free

        def shell(o, s):   # probe distance from the centre: touching (0) or at the range's edge (1)
            return np.where(s == 0, 2 * r[o] * (1 + 1e-6), 2 * r[o] + self.range_pp)

        # a crystal retested (a new one arrived near it) first tries the probe it was last found
        # free at: most new crystals block none of it, so most retests cost one probe; the set found
        # buried is the same (exposed = some probe free)
        o = np.flatnonzero([i in self._free_probe for i in test])
        if len(o):
            j, s = np.array([self._free_probe[test[k]] for k in o]).reshape(-1, 2).T
            open_[o[free_at(x[o] + shell(o, s)[:, None] * U[j], r[o], o, s * N_PROBES + j)]] = False
        for b in range(0, N_PROBES, 8):
            o = np.flatnonzero(open_)
            if not len(o):
                break
            j, s = np.meshgrid(np.arange(b, min(b + 8, N_PROBES)), [0, 1])   # (2, 8): shells x directions
            j, s = j.ravel(), s.ravel()
            oo, ss, jj = np.repeat(o, len(j)), np.tile(s, len(o)), np.tile(j, len(o))
            free = free_at(x[oo] + shell(oo, ss)[:, None] * U[jj], r[oo], oo, ss * N_PROBES + jj).reshape(len(o), len(j))
            hit = free.any(axis=1)
            for k, f in zip(o[hit], free[hit].argmax(axis=1)):
                self._free_probe[test[k]] = (int(j[f]), int(s[f]))
            open_[o[hit]] = False
        self.exposed.update(i for i, c in zip(test, open_) if not c)
        self._wall_clear.update(zip(test, wall_clear))
        return [i for i, c in zip(test, open_) if c]

    def write_layer(self):
        """constant/depositCrystals: every deposit crystal, bodies (by id) and archived. Held, the
        file only grows (every deposit crystal is archived, none leaves): the new lines are
        appended, and the solver reads only those."""
        from scaledem.coupling.deposit_file import DepositFile
        if self.held and self.file is not None:
            self.file.append(self._unwritten)
        else:
            self.file = self.file or DepositFile(self.case_dir)
            self.file.rewrite([self._line[i] for i in sorted(self._region)] + list(self._archived_lines.values()))
        self._unwritten = []

    TOUCH_TOL = 1e-6   # a contact: surfaces within this fraction of the radii

    def _count_contacts(self, new):
        """Contacts of the new deposit bodies (deposit neighbours, bodies and archived, and the
        wall touching within TOUCH_TOL x r); each old neighbour of one gains a contact."""
        if not new:
            return
        from scipy.spatial import cKDTree
        ids = list(self._geom)
        _, _, allpos, allrad = self._geometry(ids)
        index = {i: k for k, i in enumerate(ids)}
        newk = np.array([index[i] for i in new])
        tol = 1 + self.TOUCH_TOL
        near = cKDTree(allpos).query_ball_point(allpos[newk], 2 * allrad.max() * tol)
        on_wall = self.wall(allpos[newk], allrad.max()) <= allrad[newk] * tol
        j = np.repeat(np.arange(len(new)), [len(nb) for nb in near])   # (new crystal, neighbour) pairs
        m = np.concatenate([np.asarray(nb, int) for nb in near]) if len(j) else np.zeros(0, int)
        k = newk[j]
        touch = (m != k) & (np.linalg.norm(allpos[m] - allpos[k], axis=1) <= (allrad[m] + allrad[k]) * tol)
        n = np.bincount(j[touch], minlength=len(new))
        fresh = set(new)
        for i, c, w in zip(new, n, on_wall):
            self._touch[i] = int(c) + int(w)
        for mm in m[touch]:
            if mm < len(ids) and ids[mm] not in fresh:
                self._touch[ids[mm]] += 1

    def contact_counts(self):
        """{body id: contacts} of the deposit bodies at the last update (see _count_contacts)."""
        return {i: self._touch[i] for i in self._region}

    # --- checkpoint ----------------------------------------------------------------------------
    def state(self):
        a = list(self.archived.items())
        return dict(archived_ids=np.array([i for i, _ in a], int),
                    archived_pos=np.array([v[0] for _, v in a]).reshape(-1, 3),
                    archived_radius=np.array([v[1] for _, v in a], float),
                    archived_region=np.array([v[2] for _, v in a], int),
                    archived_mass=np.array([v[3] for _, v in a], float))

    def _archive(self, key, x, r, k, m):
        """A crystal out of the DEM, under key, with its line of constant/depositCrystals."""
        from scaledem.coupling.deposit_file import deposit_crystal_lines
        self.archived[key] = (x, r, k, m)
        self._archived_lines[key] = deposit_crystal_lines([key], [x], [2 * r])[0]
        self._unwritten.append(self._archived_lines[key])

    def restore(self, arr, material=None):
        """A checkpoint's archived crystals back (state()); held, they go back to CaptureEngine too,
        on `material` (the crystals'), each anchored to a wall of its region (a region is all that
        an anchor is read for)."""
        self.archived, self._archived_lines = {}, {}
        self.file = None   # the next write_layer rewrites the file whole
        for i, x, r, k, m in zip(arr["archived_ids"], arr["archived_pos"], arr["archived_radius"], arr["archived_region"],
                                 arr["archived_mass"]):
            self._archive(int(i), np.array(x), float(r), int(k), float(m))
            self.regionMass[int(k)] += float(m)   # counted once, here (update counts new captures only)
            self.regionCount[int(k)] += 1
        self.next_key = max(self.archived, default=ARCHIVE_KEY0 - 1) + 1
        if self.held:
            from yade import O
            wall_of = {}
            for w, k in self.wall_region.items():
                wall_of.setdefault(k, w)
            a = list(self.archived.values())
            next(e for e in O.engines if e.label == "capture").setHeld(
                [tuple(x) for x, _, _, _ in a], [r for _, r, _, _ in a], [m for _, _, _, m in a],
                [wall_of.get(k, -1) for _, _, k, _ in a], material)
