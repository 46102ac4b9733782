"""Machinery of a long study run (DTB, SSV): time-series CSVs that survive interruption,
particle VTK files, checkpoints for resuming, and a progress line with simulated time, wall
time and ETA. A study is a scene file + a geometry + this; it has no run loop of its own.

    out = StudyOutputs(folder, resume)
    out.row("series", {"t": ..., "dp_Pa": ...})       # appends (header on first use)
    out.save_checkpoint(t, state_dict); out.load_checkpoint()
"""
import csv
import json
import os
import sys
import time

import numpy as np


class StudyOutputs:
    def __init__(self, folder, resume=False):
        self.folder = os.path.abspath(folder)
        self.ckpt = os.path.join(self.folder, "checkpoint")
        os.makedirs(os.path.join(self.folder, "vtk"), exist_ok=True)
        self.resume = bool(resume)
        self._fields = {}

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
                with open(path, "w") as fh:
                    fh.write(",".join(fields) + "\n")
            self._fields[name] = fields
        if set(values) != set(fields):
            raise ValueError(f"{name}.csv: columns {sorted(values)} differ from the file's {sorted(fields)}")
        with open(path, "a") as fh:
            fh.write(",".join(repr(float(values[k])) if not isinstance(values[k], str) else values[k] for k in fields) + "\n")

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
        meshio.write(os.path.join(self.folder, "vtk", f"particles_{index:06d}.vtu"),
                     meshio.Mesh(pts, cells, point_data={k: np.asarray(v, float) for k, v in point_data.items()}))

    # --- checkpoints --------------------------------------------------------------------------
    def save_checkpoint(self, t, arrays, meta):
        """Atomically writes checkpoint.npz (arrays) + checkpoint.json (meta, with t)."""
        tmp = self.ckpt + ".tmp.npz"
        np.savez(tmp, **arrays)
        os.replace(tmp, self.ckpt + ".npz")
        with open(self.ckpt + ".json.tmp", "w") as fh:
            json.dump(dict(meta, t=t), fh, indent=1)
        os.replace(self.ckpt + ".json.tmp", self.ckpt + ".json")

    def load_checkpoint(self):
        if not (os.path.exists(self.ckpt + ".json") and os.path.exists(self.ckpt + ".npz")):
            raise FileNotFoundError(f"RESUME: no checkpoint in {self.folder} (checkpoint.json/.npz); run without RESUME first")
        with open(self.ckpt + ".json") as fh:
            meta = json.load(fh)
        return meta, dict(np.load(self.ckpt + ".npz"))


class Progress:
    """One line on stderr: bar, simulated time, wall time, ETA (from the rate since start)."""

    def __init__(self, t0, t_end, width=30):
        self.t0, self.t_end, self.width, self.wall0 = t0, t_end, width, time.time()

    def show(self, t, extra=""):
        f = min(1.0, max(0.0, (t - self.t0) / max(self.t_end - self.t0, 1e-300)))
        wall = time.time() - self.wall0
        eta = wall * (1 - f) / f if f > 0 else float("nan")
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
