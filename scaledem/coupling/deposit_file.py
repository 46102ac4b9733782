"""The deposit crystals the fluid feels without YADE (coupling/PROTOCOL.md section 7): the
file <case>/constant/depositCrystals (or depositHistory for a replay), written atomically or
appended to as the deposit grows."""
import os

import numpy as np


def write_deposit_crystals(case_dir, ids, centres, diameters, times=None):
    """The deposit crystals the fluid feels without YADE (coupling/PROTOCOL.md §7): crystals taken
    out of the DEM, at rest, each with its YADE id (the solver tracks per-particle history by id),
    centre [m] and diameter [m]. Written atomically to <case>/constant/depositCrystals; the solver
    reads it again at its next exchange after it changes. With times (non-decreasing, [s]): a
    deposit history for a replay, <case>/constant/depositHistory, read once at the solver's start,
    each crystal joining the deposit at its time."""
    ids, centres, d = np.asarray(ids, int), np.asarray(centres, float).reshape(-1, 3), np.asarray(diameters, float)
    if not (len(ids) == len(centres) == len(d)) or (times is not None and len(times) != len(ids)):
        raise ValueError(f"write_deposit_crystals: {len(ids)} ids, {len(centres)} centres, {len(d)} diameters"
                         + ("" if times is None else f", {len(times)} times"))
    if len(d) and not (d > 0).all():
        raise ValueError("write_deposit_crystals: diameters must be > 0")
    if times is not None and len(times) > 1 and (np.diff(times) < 0).any():
        raise ValueError("write_deposit_crystals: times must not decrease")
    lines = deposit_crystal_lines(ids, centres, d)
    if times is not None:
        lines = [f"{float(t)!r} {line}" for t, line in zip(times, lines)]
    return write_deposit_lines(case_dir, lines, "depositCrystals" if times is None else "depositHistory")


def deposit_crystal_lines(ids, centres, diameters):
    """The lines of constant/depositCrystals for these crystals (a caller that rewrites the file as
    the deposit grows keeps each crystal's line: it never changes)."""
    return [f"{i} {x!r} {y!r} {z!r} {dd!r}\n" for i, (x, y, z), dd in
            zip(np.asarray(ids, int), np.asarray(centres, float).reshape(-1, 3), np.asarray(diameters, float))]


def write_deposit_lines(case_dir, lines, name="depositCrystals", header=None):
    """Writes <case>/constant/<name> (the header, by default the count, then the lines)
    atomically; returns its path."""
    path = os.path.join(case_dir, "constant", name)
    tmp = path + ".tmp"
    with open(tmp, "w") as fh:
        fh.write(header if header is not None else f"{len(lines)}\n")
        fh.write("".join(lines))
    os.replace(tmp, path)
    return path


def read_deposit_file(path):
    """(count, lines) of a deposit crystal file: the header's count (either header form of
    DepositFile) and its first `count` crystal lines."""
    with open(path) as fh:
        n = int(fh.readline().split()[0])
        return n, [line for _, line in zip(range(n), fh)]


class DepositFile:
    """<case>/constant/depositCrystals for a deposit that only grows (PROTOCOL.md §7): new crystals
    are appended, and the header "N G" (fixed width, rewritten in place after the lines) tells the
    solver it may read on from where it stopped, as long as G is the generation it read before.
    A rewrite (a deposit crystal removed or moved, a resume) is atomic and starts a new G. Appending
    keeps each rewrite's cost to the new crystals on both sides (re-reading the whole file at every
    change made the fluid's cost per step grow with the deposit)."""
    WIDTH = 20

    def __init__(self, case_dir, name="depositCrystals"):
        self.case_dir, self.name = case_dir, name
        self.path = os.path.join(case_dir, "constant", name)
        self.count = None   # crystals in the file as written by this object (None: not yet)
        # generations unique across processes: a resumed run never reuses its predecessor's
        self.gen = int.from_bytes(os.urandom(6), "little")

    def _header(self):
        return f"{self.count:>{self.WIDTH}d} {self.gen:>{self.WIDTH}d}\n"

    def rewrite(self, lines):
        self.gen = (self.gen + 1) % 10 ** 15
        self.count = len(lines)
        write_deposit_lines(self.case_dir, lines, self.name, self._header())

    def append(self, lines):
        """The lines after those written: the lines first, then the count (a run killed between
        the two leaves a file whose header counts complete lines only)."""
        if self.count is None or not os.path.isfile(self.path):
            raise RuntimeError(f"DepositFile.append: {self.path} was not written by rewrite() first")
        if not lines:
            return
        with open(self.path, "r+") as fh:
            fh.seek(0, 2)
            fh.write("".join(lines))
            fh.flush()
            self.count += len(lines)
            fh.seek(0)
            fh.write(self._header())
