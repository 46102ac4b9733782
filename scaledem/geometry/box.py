"""Axis-aligned rectangular duct (test beds, settling columns): flow along x, patches inlet
(x = 0), outlet (x = lx) and wall (the four sides), uniform cells."""
import numpy as np

from scaledem.foamio.polymesh import write_conduit_mesh


class Box:
    def __init__(self, size, cells):
        self.size = np.asarray(size, float)
        self.cells = np.asarray(cells, int)
        if self.size.shape != (3,) or not np.all(self.size > 0):
            raise ValueError(f"Box: size must be three lengths > 0, got {size}")
        if self.cells.shape != (3,) or not np.all(self.cells >= 1):
            raise ValueError(f"Box: cells must be three counts >= 1, got {cells}")
        nx, ny, nz = self.cells
        axes = [np.linspace(0, L, n + 1) for L, n in zip(self.size, self.cells)]
        X, Y, Z = np.meshgrid(*axes, indexing="ij")
        self.points = np.stack([X.ravel(), Y.ravel(), Z.ravel()], 1)
        pid = np.arange(len(self.points)).reshape(nx + 1, ny + 1, nz + 1)
        i, j, k = [a.ravel() for a in np.meshgrid(np.arange(nx), np.arange(ny), np.arange(nz), indexing="ij")]
        # bottom quad in the y-z plane at x_i, top quad at x_{i+1}: the hex axis is the flow axis
        b = np.stack([pid[i, j, k], pid[i, j + 1, k], pid[i, j + 1, k + 1], pid[i, j, k + 1]], 1)
        t = np.stack([pid[i + 1, j, k], pid[i + 1, j + 1, k], pid[i + 1, j + 1, k + 1], pid[i + 1, j, k + 1]], 1)
        self.hexes = np.concatenate([b, t], 1)

    @property
    def n_cells(self):
        return len(self.hexes)

    @property
    def cell_size(self):
        return self.size / self.cells

    def write_polymesh(self, folder):
        x, tol = self.points[:, 0], 1e-12 * self.size[0]
        self.inlet_face_centres, self.inlet_face_areas = write_conduit_mesh(
            folder, self.points, self.hexes, lambda ids: np.all(np.abs(x[ids]) < tol),
            lambda ids: np.all(np.abs(x[ids] - self.size[0]) < tol))

    def cell_centres(self):
        return self.points[self.hexes].mean(axis=1)
