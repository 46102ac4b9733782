"""What a checkpoint holds, so that a resumed run continues the same run: the crystals (base), then
one Part per component, each saving and restoring its own state. Adding a component to the
checkpoint is adding one Part to PARTS; a checkpoint without a part's arrays is of an older
version and refused by name. Parts restore in PARTS' order, after the crystals are back with
their ids and the engines are built (the order the contacts, the tracker and the engines were
restored in before the parts existed: a resumed run is the same run)."""
import os

import numpy as np

from scaledem.study.captured_deposit import CapturedDeposit
from scaledem.study.dem_setup import DEPOSIT_MASK
from scaledem.study.rested_deposit import RestedDeposit

# the crystals: rows of Study.crystals(), and which of them are static
CRYSTAL_ARRAYS = ("ids", "pos", "vel", "angVel", "radius", "static")


class Part:
    """A component's share of a checkpoint: arrays (by crystal index, see Checkpointing) and meta."""
    arrays = ()   # the arrays state() writes

    def state(self, s, index):
        """(arrays, meta) of study s; index maps a body id to its row among the crystals."""
        return {}, {}

    def restore(self, s, arr, meta, restored):
        """Back from a checkpoint; restored[k] is the body id of crystal row k."""


class Seams(Part):
    """A sector's seam crossings (SectorSeams' counters)."""

    def state(self, s, index):
        return {}, dict(seams=s._seams_state())

    def restore(self, s, arr, meta, restored):
        if s._seams():
            s._seams().nCrossed, s._seams().massCrossed = meta["seams"]["nCrossed"], meta["seams"]["massCrossed"]


class Contacts(Part):
    """The contacts among crystals and with walls: pair, shear force, largest overlap, sliding,
    rolling moment (a wall is -1 - its id)."""
    arrays = ("contact_pairs", "contact_shear", "contact_state", "contact_roll")

    def state(self, s, index):
        from yade import O
        walls = set(s.wall_ids)
        pairs, shear, extra, roll = [], [], [], []
        for I in O.interactions:
            if not I.isReal:
                continue
            a = [index.get(j, -1 - j if j in walls else None) for j in (I.id1, I.id2)]
            if None in a:
                continue
            pairs.append(a)
            shear.append(tuple(I.phys.shearForce))
            extra.append((I.phys.maxOverlap, float(I.phys.sliding)))
            roll.append(tuple(I.phys.rollMoment))
        return dict(contact_pairs=np.array(pairs, int).reshape(-1, 2), contact_shear=np.array(shear).reshape(-1, 3),
                    contact_state=np.array(extra).reshape(-1, 2), contact_roll=np.array(roll).reshape(-1, 3)), {}

    def restore(self, s, arr, meta, restored):
        from yade import utils
        for (a, b), fs, (u_max, sliding), mr in zip(arr["contact_pairs"], arr["contact_shear"], arr["contact_state"],
                                                   arr["contact_roll"]):
            i1, i2 = [int(restored[k]) if k >= 0 else int(-1 - k) for k in (a, b)]
            I = utils.createInteraction(i1, i2)
            I.phys.shearForce = tuple(fs)
            I.phys.maxOverlap = float(u_max)
            I.phys.sliding = bool(sliding)
            I.phys.rollMoment = tuple(mr)


class Rest(Part):
    """The deposit tracker's frozen crystals (with their held force) and rest windows."""
    arrays = ("frozen", "frozen_force", "rest_index", "rest_time", "rest_pos", "since_check")

    def state(self, s, index):
        frozen_ids, frozen_force = s.tracker.frozenState()
        rest_ids, rest_t, rest_x, since_check = s.tracker.restState()
        rest = [(index[i], t, x) for i, t, x in zip(rest_ids, rest_t, rest_x) if i in index]
        return dict(frozen=np.array([index[i] for i in frozen_ids if i in index], int),
                    frozen_force=np.array([f for i, f in zip(frozen_ids, frozen_force) if i in index]).reshape(-1, 3),
                    rest_index=np.array([k for k, _, _ in rest], int), rest_time=np.array([t for _, t, _ in rest], float),
                    rest_pos=np.array([x for _, _, x in rest]).reshape(-1, 3), since_check=np.array(since_check)), {}

    def restore(self, s, arr, meta, restored):
        s.tracker.restoreFrozen([restored[i] for i in arr["frozen"]], [tuple(f) for f in arr["frozen_force"]])
        s.tracker.restoreRest([restored[i] for i in arr["rest_index"]], [float(t) for t in arr["rest_time"]],
                              [tuple(x) for x in arr["rest_pos"]], int(arr["since_check"]))


class RestedLayer(Part):
    """The full law's wall layer (scaledem/study/rested_deposit.py): out of the coupling again, and the layer's file."""

    def state(self, s, index):
        return (s.tracker.state() if isinstance(s.tracker, RestedDeposit) else {}), {}

    def restore(self, s, arr, meta, restored):
        if isinstance(s.tracker, RestedDeposit):
            s.tracker.restore(arr)


class Injector(Part):
    """The injector's random state and the mass it owes; it keeps, by its own rule, those still
    in its slab as recent insertions."""
    arrays = ("injector_rng", "injector_debt")

    def state(self, s, index):
        return dict(injector_rng=np.array(s.injector.rngState()), injector_debt=np.array(s.injector.massDebt)), {}

    def restore(self, s, arr, meta, restored):
        s.injector.restoreState(str(arr["injector_rng"]), restored)
        s.injector.massDebt = float(arr["injector_debt"])


class Landing(Part):
    """Where each adhered crystal was first seen adhered (its travel since: CaptureSide._post_capture)."""
    arrays = ("capture_index", "capture_pos")

    def state(self, s, index):
        return dict(capture_index=np.array([index[i] for i in s.capture if i in index], int),
                    capture_pos=np.array([s.capture[i] for i in s.capture if i in index]).reshape(-1, 3)), {}

    def restore(self, s, arr, meta, restored):
        s.capture = {restored[k]: np.array(x) for k, x in zip(arr["capture_index"], arr["capture_pos"])}


class Capture(Part):
    """The capture model: its static deposit, the crystals' wall anchors, the deposit's own state
    (scaledem/study/captured_deposit.py), the agglomerates in flight and the engine's counters."""
    arrays = ("anchor_index", "anchor_wall", "group_index", "group_number")

    def state(self, s, index):
        cap = s._capture_engine()
        groups = [(index[i], g) for g, members in enumerate(cap.groups() if cap else []) for i in members if i in index]
        anchors = cap.anchors() if cap else {}
        deposit = s.tracker.state() if isinstance(s.tracker, CapturedDeposit) else {}
        return dict(anchor_index=np.array([index[i] for i in anchors if i in index], int),
                    anchor_wall=np.array([w for i, w in anchors.items() if i in index], int), **deposit,
                    group_index=np.array([k for k, _ in groups], int), group_number=np.array([g for _, g in groups], int)), \
            dict(capture=self.counters(s))

    @staticmethod
    def counters(s):
        """The capture engine's counters (the engine's own list, CaptureEngine.counterNames()), the
        sizes of its captures and its random state (empty for the full law)."""
        if s.contact_model != "capture":
            return {}
        c = s._capture_engine()
        return dict({k: getattr(c, k) for k in c.counterNames()}, sizes={str(k): v for k, v in c.capturedSizes().items()},
                    rng=c.rngState())

    def restore(self, s, arr, meta, restored):
        from yade import O
        if s.contact_model != "capture":
            return
        for k in arr["static"]:
            O.bodies[restored[k]].dynamic = False
            O.bodies[restored[k]].groupMask = DEPOSIT_MASK
        cap = s._capture_engine()
        cap.setAnchors({restored[k]: int(w) for k, w in zip(arr["anchor_index"], arr["anchor_wall"])})
        s.tracker.restore(arr, material=s.mat)
        members = {}
        for k, g in zip(arr["group_index"], arr["group_number"]):
            members.setdefault(int(g), []).append(restored[k])
        s.resumed_groups = list(members.values())
        cap.setGroups(s.resumed_groups)
        for key, v in meta.get("capture", {}).items():
            if key == "sizes":
                cap.setCapturedSizes({int(n): int(c) for n, c in v.items()})
            elif key == "rng":
                cap.restoreRng(v)
            else:
                setattr(cap, key, v)


PARTS = (Seams(), Contacts(), Rest(), RestedLayer(), Injector(), Landing(), Capture())
REQUIRED = CRYSTAL_ARRAYS + tuple(k for p in PARTS for k in p.arrays)


class Checkpointing:
    """A Study's checkpoint: state() for StudyOutputs.save_checkpoint, restore_bodies() before the
    fluid starts, restore() after the engines are built (scaledem/study/study.py)."""

    def state(self):
        """(arrays, meta) of everything a resumed run needs."""
        bs = self.crystals()
        index = {int(i): k for k, i in enumerate(bs["ids"])}
        arrays = dict(ids=bs["ids"], pos=bs["pos"], vel=bs["vel"], angVel=bs["angVel"], radius=bs["radius"],
                      static=np.flatnonzero(~bs["dynamic"]).astype(int))
        meta = dict(scene=os.path.abspath(self.params["scene"]), scene_data=self.scene, scale=self.params["scale"], n_procs=self.params["n_procs"],
                    ledger=self.ledger_state())
        for p in PARTS:
            a, m = p.state(self, index)
            arrays.update(a)
            meta.update(m)
        return arrays, meta

    def missing(self, arr):
        """The arrays a checkpoint of this version holds that arr lacks."""
        return [k for k in REQUIRED if k not in arr]

    def restore_bodies(self, arr, meta):
        """The crystals back with their ids (the fluid's per-id history, the contact order and the
        deposit ledger then continue as in an uninterrupted run), and the ledger; returns their ids."""
        from yade import O, utils
        restored = [O.bodies.insertAtId(utils.sphere(tuple(x), float(r), material=self.mat), int(i))
                    for x, r, i in zip(arr["pos"], arr["radius"], arr["ids"])]
        for i, b in enumerate(restored):
            O.bodies[b].state.vel = tuple(arr["vel"][i])
            O.bodies[b].state.angVel = tuple(arr["angVel"][i])
        self.ledger.restore(meta["ledger"], restored)
        return restored

    def restore(self, arr, meta, restored):
        for p in PARTS:
            p.restore(self, arr, meta, restored)

    def ledger_state(self):
        L = self.ledger
        return dict(injectedCount=L.injectedCount, injectedMass=L.injectedMass, addedCount=L.addedCount,
                    addedMass=L.addedMass, removedCount=L.removedCount,
                    removedMass=L.removedMass, lostReasons=list(L.lostReasons), lostCounts=list(L.lostCounts),
                    lostMasses=list(L.lostMasses))
