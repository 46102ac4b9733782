"""What a study writes as it runs, so that an interruption loses nothing: CSV rows flushed one by
one (series.csv, regions.csv, engines.csv), particle VTK files, checkpoints written atomically in
two files, the progress line, and the write faults the fault tests inject."""
import csv
import errno
import json
import math
import os
import signal
import sys
import time
import uuid
import zipfile

import numpy as np

from scaledem.coupling import yadefoam


class CheckpointError(ValueError):
    """A checkpoint that cannot be read back (missing, cut short, corrupted, or its two files of
    different writes)."""


class WriteFaults:
    """Test hooks for the fault tests (tests/test_faults.py), from $SCALEDEM_FAULTS, e.g.
    "enospc_after=20000" (every write of the outputs fails with ENOSPC once that many bytes have been
    written: a full disk), "checkpoint_kill=2:3" (SIGKILL of this process at the 2nd checkpoint,
    after step 3 of its 4: see StudyOutputs.save_checkpoint) or "fluid_kill=2:1" (SIGKILL of the fluid
    solver there). Unset: no fault."""

    def __init__(self, spec=None):
        spec = os.environ.get("SCALEDEM_FAULTS", "") if spec is None else spec
        f = dict(kv.split("=", 1) for kv in spec.split(",") if "=" in kv)
        self.budget = float(f["enospc_after"]) if "enospc_after" in f else math.inf
        self.kill, self.fluid_kill = (tuple(int(x) for x in f[k].split(":")) if k in f else None
                                      for k in ("checkpoint_kill", "fluid_kill"))
        self.written, self.checkpoints = 0, 0

    def wrote(self, n, path):
        """n more bytes written to path: past the budget, the disk is full."""
        self.written += n
        if self.written > self.budget:
            raise OSError(errno.ENOSPC, "No space left on device (SCALEDEM_FAULTS)", path)

    def step(self, k):
        """Step k of the current checkpoint write is done: the kill point, if it is this one."""
        if self.fluid_kill == (self.checkpoints, k):
            for pid in yadefoam.fluid_pids():
                os.kill(pid, signal.SIGKILL)
        if self.kill == (self.checkpoints, k):
            os.kill(os.getpid(), signal.SIGKILL)


class StudyOutputs:
    def __init__(self, folder, resume=False):
        self.folder = os.path.abspath(folder)
        self.ckpt = os.path.join(self.folder, "checkpoint")
        os.makedirs(os.path.join(self.folder, "vtk"), exist_ok=True)
        self.resume = bool(resume)
        self._fields = {}
        self.faults = WriteFaults()

    def _append(self, path, text, mode="a"):
        with open(path, mode) as fh:
            fh.write(text)
        self.faults.wrote(len(text), path)

    # --- time series --------------------------------------------------------------------------
    def csv_path(self, name):
        return os.path.join(self.folder, name + ".csv")

    def row(self, name, values):
        """Appends one row to <name>.csv and flushes it (an interrupted run keeps every row)."""
        path = self.csv_path(name)
        fields = self._fields.get(name)
        if fields is None:
            if os.path.exists(path) and os.path.getsize(path) > 0:
                with open(path) as fh:
                    fields = next(csv.reader(fh))
            else:
                fields = list(values)
                self._append(path, ",".join(fields) + "\n", "w")
            self._fields[name] = fields
        if set(values) != set(fields):
            raise ValueError(f"{name}.csv: columns {sorted(values)} differ from the file's {sorted(fields)}")
        self._append(path, ",".join(repr(float(values[k])) if not isinstance(values[k], str) else values[k]
                                    for k in fields) + "\n")

    def truncate_after(self, t, names, time_key="t"):
        """Drops rows later than t (written after the checkpoint a resumed run restarts from)."""
        for path in [self.csv_path(n) if not os.path.isabs(n) else n for n in names]:
            if not os.path.exists(path):
                continue
            with open(path) as fh:
                rows = list(csv.reader(fh))
            if not rows:
                continue
            k, n = rows[0].index(time_key), len(rows[0])
            # rows after t go; so does a row cut short by the interruption
            keep = [rows[0]] + [r for r in rows[1:] if len(r) == n and float(r[k]) <= t * (1 + 1e-12) + 1e-15]
            tmp = path + ".tmp"
            with open(tmp, "w") as fh:
                fh.writelines(",".join(r) + "\n" for r in keep)
            os.replace(tmp, path)

    # --- particles for ParaView ---------------------------------------------------------------
    def vtk(self, index, points, point_data):
        """vtk/particles_<index>.vtu: points with their data (radius, velocity, region...)."""
        import meshio
        pts = np.asarray(points, float).reshape(-1, 3)
        cells = [("vertex", np.arange(len(pts)).reshape(-1, 1))] if len(pts) else []
        path = os.path.join(self.folder, "vtk", f"particles_{index:06d}.vtu")
        meshio.write(path, meshio.Mesh(pts, cells, point_data={k: np.asarray(v, float) for k, v in point_data.items()}))
        self.faults.wrote(os.path.getsize(path), path)

    # --- checkpoints --------------------------------------------------------------------------
    def save_checkpoint(self, t, arrays, meta):
        """checkpoint.npz (arrays) + checkpoint.json (meta, with t), as one write: both carry the
        write's token, and checkpoint.json is replaced last, so a process killed anywhere leaves a
        pair that load_checkpoint reads back (the new one, or the previous one kept as
        checkpoint.prev.npz while the new arrays replace it). Steps: 1 both written to temporary
        files; 2 the arrays moved to .prev.npz; 3 the new arrays in place; 4 the json in place."""
        self.faults.checkpoints += 1
        token = uuid.uuid4().hex
        npz, prev, js = self.ckpt + ".npz", self.ckpt + ".prev.npz", self.ckpt + ".json"
        with open(npz + ".tmp", "wb") as fh:
            np.savez(fh, token=np.array(token), **arrays)
        self.faults.wrote(os.path.getsize(npz + ".tmp"), npz)
        text = json.dumps(dict(meta, t=t, token=token), indent=1)
        self._append(js + ".tmp", text, "w")
        self.faults.step(1)
        if os.path.exists(npz):
            os.replace(npz, prev)
        self.faults.step(2)
        os.replace(npz + ".tmp", npz)
        self.faults.step(3)
        os.replace(js + ".tmp", js)
        self.faults.step(4)

    def load_checkpoint(self):
        """(meta, arrays) of the last complete checkpoint; CheckpointError if there is none to read."""
        js, npz, prev = self.ckpt + ".json", self.ckpt + ".npz", self.ckpt + ".prev.npz"
        if not os.path.exists(js):
            raise CheckpointError(f"RESUME: no checkpoint in {self.folder} (checkpoint.json); run without RESUME first")
        try:
            with open(js) as fh:
                meta = json.load(fh)
            if not isinstance(meta, dict) or "t" not in meta:
                raise ValueError("no checkpoint time t")
            for path in (npz, prev):
                if os.path.exists(path):
                    arr = dict(np.load(path))
                    if "token" not in meta or str(arr.pop("token", "")) == meta["token"]:
                        return meta, arr
            raise ValueError(f"no arrays of its write ({os.path.basename(npz)} and {os.path.basename(prev)} are of "
                             "other writes, or missing)")
        except (ValueError, KeyError, OSError, EOFError, zipfile.BadZipFile) as e:
            raise CheckpointError(f"RESUME: the checkpoint in {self.folder} cannot be read ({type(e).__name__}: {e}); "
                                  "restore it from a copy, or run again without RESUME") from None


class Progress:
    """One line on stderr: bar, simulated time, wall time, ETA. A study's cost per simulated second
    grows as crystals fill the piece, so the rate since the start promises too early an end (make
    dtb's first lines said 8 s of a 259 s run). The ETA follows the recent growth: wall time W
    against simulated time x (both since the start) as a power law W ~ x^p, p the log-log slope
    over the last WINDOW of the wall time so far (1: a constant rate; clipped to [1, P_MAX]),
    followed to t_end."""
    WINDOW, P_MAX = 0.5, 4.0

    def __init__(self, t0, t_end, width=30, clock=time.time):
        self.t0, self.t_end, self.width, self.clock = t0, t_end, width, clock
        self.wall0 = clock()
        self.samples = []   # (wall since start, simulated time since start), both > 0

    def eta(self, t):
        """Seconds of wall time until t_end (nan before a rate is known)."""
        wall, x, x_end = self.clock() - self.wall0, t - self.t0, self.t_end - self.t0
        if wall > 0 and x > 0:
            self.samples.append((wall, x))
        if not self.samples:
            return float("nan")
        w1, x1 = self.samples[-1]
        older = [k for k, (w, s) in enumerate(self.samples) if w <= (1 - self.WINDOW) * w1 and s < x1]
        p = 1.0
        if older:
            self.samples = self.samples[older[-1]:]   # the window's start only moves on: nothing before it is needed again
            w0, x0 = self.samples[0]
            p = min(max(math.log(w1 / w0) / math.log(x1 / x0), 1.0), self.P_MAX)
        return w1 * (x_end / x1) ** p - w1 if x_end > x1 else 0.0

    def show(self, t, extra=""):
        f = min(1.0, max(0.0, (t - self.t0) / max(self.t_end - self.t0, 1e-300)))
        wall = self.clock() - self.wall0
        eta = self.eta(t)
        bar = "#" * int(f * self.width) + "." * (self.width - int(f * self.width))
        sys.stderr.write(f"\r[{bar}] t = {t:.5g}/{self.t_end:.5g} s  wall {_hms(wall)}  ETA {_hms(eta)}  {extra}   ")
        sys.stderr.flush()

    def done(self):
        sys.stderr.write("\n")


def _hms(s):
    if not np.isfinite(s):
        return "--:--"
    s = int(s)
    return f"{s // 3600}:{s // 60 % 60:02d}:{s % 60:02d}" if s >= 3600 else f"{s // 60:02d}:{s % 60:02d}"
