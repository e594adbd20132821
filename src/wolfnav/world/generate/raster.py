"""The generators' own check of a world: a fine raster of the robot's configuration space,
its connected free regions and a shortest path on it.

It is conservative on purpose: a cell counts as free only when the disc of the robot, grown
as the exact oracle grows it (``radius / cos(pi / 16)``), fits there with half a cell and a
cell's diagonal to spare, so two 4-adjacent free cells are joined by a segment the oracle
also sees as free. A start and goal in one free region are therefore connected for the
oracle too; the converse is not claimed (a gap a few centimetres wider than the robot can
read as closed here). Whether a world is solvable is recorded from the oracle itself, by
``wolfnav generate`` (``wolfnav.cli.generate``).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
import shapely
from scipy import ndimage
from scipy.sparse import csr_array
from scipy.sparse.csgraph import dijkstra

from wolfnav.world.geometry import BBox, Shape

__all__ = ["Raster", "rasterize"]

# The oracle grows obstacles by radius / cos(pi / 16) (planners/oracle.py, quad_segs = 4).
ORACLE_GROWTH = 1.0 / math.cos(math.pi / 16.0)
_CELLS_ALONG = 400


@dataclass(frozen=True, eq=False)
class Raster:
    """Clearance of cell centres from obstacles and walls on a square grid of cell ``h``.

    ``clearance[i, j]`` is at cell centre ``(x0 + (j + 0.5) h, y0 + (i + 0.5) h)``; it
    under-estimates the true distance by at most ``h * sqrt(2) / 2``. ``free`` marks where
    the robot's centre may be (see the module note), ``labels`` its 4-connected regions.
    """

    origin: tuple[float, float]
    h: float
    clearance: np.ndarray
    free: np.ndarray
    labels: np.ndarray
    radius: float

    def cell_of(self, point: np.ndarray) -> tuple[int, int]:
        """``(row, col)`` of the cell holding ``point``, clipped to the grid."""
        rows, cols = self.clearance.shape
        col = int(np.clip((point[0] - self.origin[0]) // self.h, 0, cols - 1))
        row = int(np.clip((point[1] - self.origin[1]) // self.h, 0, rows - 1))
        return row, col

    def centre(self, row: np.ndarray | int, col: np.ndarray | int) -> np.ndarray:
        """Cell centres (..., 2) of rows and columns."""
        x = self.origin[0] + (np.asarray(col) + 0.5) * self.h
        y = self.origin[1] + (np.asarray(row) + 0.5) * self.h
        return np.stack([x, y], axis=-1)

    def region(self, point: np.ndarray) -> int:
        """The free region label of ``point`` (0: not in the free space)."""
        return int(self.labels[self.cell_of(point)])

    def connected(self, a: np.ndarray, b: np.ndarray) -> bool:
        """Whether ``a`` and ``b`` lie in one free region."""
        ra = self.region(a)
        return ra != 0 and ra == self.region(b)

    def path(self, a: np.ndarray, b: np.ndarray) -> np.ndarray:
        """Cell centres (k, 2) of a shortest 8-connected path from ``a`` to ``b`` through free
        cells (corner cutting refused); empty when they are not connected."""
        if not self.connected(a, b):
            return np.empty((0, 2))
        rows, cols = self.free.shape
        region = self.labels == self.region(a)
        ids = np.full(region.shape, -1, dtype=np.int64)
        nodes = np.flatnonzero(region)
        ids.flat[nodes] = np.arange(nodes.size)
        src, dst, weight = [], [], []
        for dr, dc in ((0, 1), (1, 0), (1, 1), (1, -1)):
            r0, r1 = max(0, -dr), rows - max(0, dr)
            c0, c1 = max(0, -dc), cols - max(0, dc)
            here = region[r0:r1, c0:c1]
            there = region[r0 + dr : r1 + dr, c0 + dc : c1 + dc]
            ok = here & there
            if dr and dc:
                ok &= region[r0 + dr : r1 + dr, c0:c1] & region[r0:r1, c0 + dc : c1 + dc]
            src.append(ids[r0:r1, c0:c1][ok])
            dst.append(ids[r0 + dr : r1 + dr, c0 + dc : c1 + dc][ok])
            weight.append(np.full(int(ok.sum()), math.hypot(dr, dc) * self.h))
        s, d, w = np.concatenate(src), np.concatenate(dst), np.concatenate(weight)
        graph = csr_array((w, (s, d)), shape=(nodes.size, nodes.size))
        start = int(ids[self.cell_of(a)])
        goal = int(ids[self.cell_of(b)])
        _, pred = dijkstra(graph, directed=False, indices=start, return_predecessors=True)
        chain = [goal]
        while chain[-1] != start:
            chain.append(int(pred[chain[-1]]))
        flat = nodes[np.array(chain[::-1])]
        return self.centre(flat // cols, flat % cols)


def rasterize(shapes: list[Shape], bounds: BBox, radius: float) -> Raster:
    """The :class:`Raster` of static ``shapes`` inside ``bounds`` for a robot of ``radius``:
    400 cells along the longer side, none smaller than an eighth of the radius."""
    xmin, ymin, xmax, ymax = bounds
    h = max(max(xmax - xmin, ymax - ymin) / _CELLS_ALONG, radius / 8.0)
    cols = max(1, math.ceil((xmax - xmin) / h))
    rows = max(1, math.ceil((ymax - ymin) / h))
    xs = xmin + (np.arange(cols) + 0.5) * h
    ys = ymin + (np.arange(rows) + 0.5) * h
    gx, gy = np.meshgrid(xs, ys)
    occupied = np.zeros((rows, cols), dtype=bool)
    if shapes:
        union = shapely.union_all([s.to_shapely() for s in shapes])
        shapely.prepare(union)
        occupied = shapely.intersects_xy(union, gx, gy)
    padded = np.pad(~occupied, 1, constant_values=False)
    distance = ndimage.distance_transform_edt(padded)[1:-1, 1:-1] * h
    # A free centre's nearest occupied centre lies at most h*sqrt(2)/2 beyond the surface.
    clearance = np.where(occupied, 0.0, distance - h * math.sqrt(0.5))
    wall = np.minimum.reduce([gx - xmin, xmax - gx, gy - ymin, ymax - gy])
    clearance = np.minimum(clearance, wall)
    free = clearance >= radius * ORACLE_GROWTH + 0.5 * h + 1e-6
    labels, _ = ndimage.label(free)
    return Raster((xmin, ymin), h, clearance, free, labels, radius)
