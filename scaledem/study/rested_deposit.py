"""The deposit of a full-law run with [deposit] model = "wallLayer" (issue 14's morphological factor
for the full law). The full law has no capture event: a crystal becomes deposit when it comes to
rest in a wall's adhesive range (the plugin's DepositTracker: within restFraction of its radius of
one place for restDuration), and here that is for good (no thaw: like the capture model, no
detachment). From then on the fluid feels it as part of the porous wall layer (it leaves the
coupling's particle list; constant/depositCrystals, PROTOCOL.md §7) while it stays a static YADE
body that crystals in flight still meet with the full law (they can stop on it).

The morphological factor M: each crystal that comes to rest adds M - 1 crystal volumes to the layer
(the fractional part carried to the next), spread uniformly by area over its wall region (a segment
and side of the coil), not stacked on it: the deposit per region grows M times faster in deposit
time while the crystals in flight stay as many as the flow brings (agglomeration and stopping rates
stay true). Copies exist only in the layer, never in YADE, so the ledger counts them as added and
archived (injected + added = present + removed + lost + archived). A copy's place is drawn from a
generator seeded by the run's seed and the crystal's id, so a resumed run rebuilds the same layer.
Same attributes and calls as the DepositTracker it wraps (the study uses either)."""
import numpy as np

# copies are written to constant/depositCrystals under keys from here on (YADE body ids stay below)
COPY_KEY0 = 2 * 10 ** 9


class RestedDeposit:
    def __init__(self, engine, wall_tris, region_of, seed):
        """engine: the DepositTracker (freeze on; its thaw is switched off here); wall_tris (N, 3, 3)
        outward triangles with region_of their region names (as given to setRegion)."""
        engine.thawFactor = 1e300   # deposit for good
        self.engine = engine
        self.seed = int(seed)
        self.morphFactor = 1.0
        self._tris, self._region_of = np.asarray(wall_tris, float), np.asarray(region_of)
        self._walls = None    # region index -> its wall triangles
        self.fc = self.case_dir = self.file = None
        self.in_layer = {}    # body id -> (region index, copies, centre, radius, mass): deposit for good
        self._debt = 0.0      # the fractional copies owed
        self._n_copies = 0
        self._unwritten = []   # lines not yet in the file (all of them before its first write)
        self.copiesMass = 0.0
        self._copies_region = None
        self.just_archived = ()   # (the study's interface: no deposit body leaves YADE here)

    def __getattr__(self, name):   # regionNames, nFrozen, bodyRegion, adheredIds, frozenState, restState, ...
        return getattr(self.__dict__["engine"], name)

    def attach(self, fc):
        self.fc = fc

    def _wall_table(self):
        """The regions' walls by the tracker's region index (after every setRegion)."""
        if self._walls is None:
            self._walls = {}
            for k, r in enumerate(self.engine.regionNames):
                m = self._region_of == r
                if k and m.any():
                    self._walls[k] = self._tris[m]
            self._copies_region = np.zeros(len(self.engine.regionNames))
        return self._walls

    @property
    def regionMass(self):
        self._wall_table()
        return list(np.asarray(self.engine.regionMass) + self._copies_region)

    @property
    def adheredMass(self):
        return self.engine.adheredMass + self.copiesMass

    @property
    def archivedMass(self):   # the copies: in the layer only
        return self.copiesMass

    def update(self):
        """The tracker's update, then each crystal frozen since the last update joins the layer with
        its copies; the file gets the new lines."""
        from yade import O
        self.engine.update()
        new = [int(i) for i in self.engine.frozenState()[0] if int(i) not in self.in_layer]
        for i in new:
            b = O.bodies[i]
            k = max(int(self.engine.bodyRegion(i)), 0)
            owed = self.morphFactor - 1.0 + self._debt
            n = int(owed)
            self._debt = owed - n
            self._join(i, k, n, np.array(b.state.pos), float(b.shape.radius), float(b.state.mass))
        if new and self.case_dir is not None:
            self.write_layer()

    def _join(self, i, k, n, x, r, m):
        from scaledem.coupling.deposit_file import deposit_crystal_lines
        self._wall_table()
        if self.fc is not None:
            self.fc.eraseId(i)
        self.in_layer[i] = (k, n, x, r, m)
        self.copiesMass += n * m
        self._copies_region[k] += n * m
        lines = deposit_crystal_lines([i], [x], [2 * r])
        if n:
            first = COPY_KEY0 + self._n_copies
            self._n_copies += n
            lines += deposit_crystal_lines(range(first, first + n), self._copy_centres(i, k, n, x, r), np.full(n, 2 * r))
        self._unwritten += lines

    def _copy_centres(self, i, k, n, x, r):
        """n centres touching the wall, uniform by area over region k's wall (at the crystal itself
        where it has no region)."""
        from scaledem.geometry.interface import points_on_walls
        if k not in self._walls:
            return np.repeat(x[None, :], n, axis=0)
        return points_on_walls(self._walls[k], n, np.random.default_rng([self.seed, i]), offset=r)

    def write_layer(self):
        """constant/depositCrystals: the file only grows (appended: the solver reads only the new lines)."""
        from scaledem.coupling.deposit_file import DepositFile
        if self.file is None:
            self.file = DepositFile(self.case_dir)
            self.file.rewrite(self._unwritten)
        else:
            self.file.append(self._unwritten)
        self._unwritten = []

    def state(self):
        """Checkpoint arrays: the crystals in the layer (id, region, copies) and the copies owed."""
        ids = list(self.in_layer)
        return dict(layer_ids=np.array(ids, int), layer_region=np.array([self.in_layer[i][0] for i in ids], int),
                    layer_copies=np.array([self.in_layer[i][1] for i in ids], int), layer_debt=np.array(self._debt))

    def restore(self, arr):
        """A checkpoint's layer back (the crystals are YADE bodies again, with their ids, frozen by
        restoreFrozen): each leaves the coupling again and its copies are drawn again, the same."""
        from yade import O
        self.in_layer, self._unwritten = {}, []
        self.copiesMass, self._n_copies = 0.0, 0
        self._copies_region = np.zeros(len(self.engine.regionNames))
        for i, k, n in zip(arr["layer_ids"], arr["layer_region"], arr["layer_copies"]):
            b = O.bodies[int(i)]
            self._join(int(i), int(k), int(n), np.array(b.state.pos), float(b.shape.radius), float(b.state.mass))
        self._debt = float(arr["layer_debt"])
        self.file = None
        if self.case_dir is not None:
            self.write_layer()
