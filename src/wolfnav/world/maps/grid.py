"""The occupancy grid shared by every map reader: boolean cells on a regular world lattice.

Conventions (see ``docs/real-maps-formats.md``):

* ``occupied[row, col]`` with **row 0 at the bottom** (world y up) and col 0 at the left, the
  layout of ROS ``OccupancyGrid.data``. Image files (row 0 at the top) and MovingAI maps (first
  line is y = 0, y pointing down) are flipped by their readers: file row ``j`` becomes grid row
  ``H - 1 - j``.
* cell ``(row, col)`` is the closed square ``[ox + col·res, ox + (col + 1)·res] x
  [oy + row·res, oy + (row + 1)·res]``; its centre is ``(ox + (col + 0.5)·res,
  oy + (row + 0.5)·res)`` with ``origin = (ox, oy)``, the lower-left corner of cell (0, 0).
* ``unknown`` marks the cells a ROS map leaves undecided; the reader has already resolved them
  into ``occupied`` by its ``unknown`` rule, the mask is kept for consumers that want their own.
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass, field
from functools import cached_property
from typing import Any

import numpy as np
import shapely

from wolfnav._jit import jit
from wolfnav.errors import ParameterError
from wolfnav.world._util import ArrayEq, readonly

__all__ = ["OccupancyGrid"]

BBox = tuple[float, float, float, float]

# Half-size (cells) of the largest window searched by ``OccupancyGrid.distance``.
CLEARANCE_WINDOW = 16
_SQRT2 = math.sqrt(2.0)


def _bool_grid(value: Any, name: str) -> np.ndarray:
    arr = np.asarray(value)
    if arr.dtype != np.bool_:
        raise ParameterError(f"{name}: expected a boolean array, got dtype {arr.dtype}")
    if arr.ndim != 2 or arr.shape[0] < 1 or arr.shape[1] < 1:
        raise ParameterError(f"{name}: expected a non-empty (H, W) array, got shape {arr.shape}")
    return readonly(np.array(arr, dtype=bool, order="C"))


@dataclass(frozen=True, eq=False)
class OccupancyGrid(ArrayEq):
    """Boolean occupancy on a ``H x W`` lattice of square cells of side ``resolution`` metres.

    ``occupied`` and ``unknown`` are read-only ``(H, W)`` bool arrays, row 0 at the bottom.
    ``values`` optionally keeps the ROS ``OccupancyGrid.data`` numbers (int8: -1 unknown,
    0..100) in the same layout; ``source`` names the file the grid was read from.
    """

    occupied: np.ndarray
    resolution: float = 1.0
    origin: tuple[float, float] = (0.0, 0.0)
    unknown: np.ndarray | None = None
    values: np.ndarray | None = None
    source: str = field(default="", compare=False)

    def __post_init__(self) -> None:
        occ = _bool_grid(self.occupied, "occupied")
        object.__setattr__(self, "occupied", occ)
        if self.unknown is None:
            unknown = readonly(np.zeros(occ.shape, dtype=bool))
        else:
            unknown = _bool_grid(self.unknown, "unknown")
            if unknown.shape != occ.shape:
                raise ParameterError(
                    f"unknown: expected shape {occ.shape} like occupied, got {unknown.shape}"
                )
        object.__setattr__(self, "unknown", unknown)
        if self.values is not None:
            vals = np.asarray(self.values)
            if vals.shape != occ.shape or vals.dtype != np.int8:
                raise ParameterError(
                    f"values: expected an int8 array of shape {occ.shape}, got "
                    f"{vals.dtype} {vals.shape}"
                )
            object.__setattr__(self, "values", readonly(np.array(vals, order="C")))
        res = self.resolution
        if isinstance(res, bool) or not isinstance(res, int | float | np.number):
            raise ParameterError(f"resolution: expected a positive number, got {res!r}")
        if not (math.isfinite(float(res)) and float(res) > 0.0):
            raise ParameterError(f"resolution: expected a positive finite number, got {res!r}")
        object.__setattr__(self, "resolution", float(res))
        try:
            ox, oy = (float(v) for v in self.origin)
        except (TypeError, ValueError):
            raise ParameterError(f"origin: expected (x, y), got {self.origin!r}") from None
        if not (math.isfinite(ox) and math.isfinite(oy)):
            raise ParameterError(f"origin: expected finite (x, y), got {self.origin!r}")
        object.__setattr__(self, "origin", (ox, oy))
        object.__setattr__(self, "source", str(self.source))

    @property
    def shape(self) -> tuple[int, int]:
        """``(H, W)``: rows, columns."""
        return self.occupied.shape  # type: ignore[return-value]

    @property
    def height(self) -> int:
        """Number of rows ``H``."""
        return int(self.occupied.shape[0])

    @property
    def width(self) -> int:
        """Number of columns ``W``."""
        return int(self.occupied.shape[1])

    @property
    def free(self) -> np.ndarray:
        """``~occupied`` (a new array)."""
        return ~self.occupied

    @property
    def bounds(self) -> BBox:
        """``(xmin, ymin, xmax, ymax)`` of the covered area, in metres."""
        ox, oy = self.origin
        return (ox, oy, ox + self.width * self.resolution, oy + self.height * self.resolution)

    def with_unknown(self, rule: str) -> OccupancyGrid:
        """The same grid with the ``unknown`` cells occupied (``"occupied"``) or free."""
        if rule not in ("occupied", "free"):
            raise ParameterError(f"rule: expected 'occupied' or 'free', got {rule!r}")
        occupied = self.occupied & ~self.unknown
        if rule == "occupied":
            occupied |= self.unknown
        return dataclasses.replace(self, occupied=occupied)

    def cell_of(self, points: Any) -> tuple[np.ndarray, np.ndarray]:
        """``(rows, cols)`` (int arrays) of the cells holding ``points`` (shape ``(..., 2)``).

        A point on a shared edge belongs to the cell above / to the right of it. Indices are
        not clipped: points outside :attr:`bounds` give indices outside ``[0, H) x [0, W)``
        (test them with :meth:`in_bounds`).
        """
        pts = np.asarray(points, dtype=float)
        if pts.ndim == 0 or pts.shape[-1] != 2:
            raise ParameterError(f"points: expected shape (..., 2), got {pts.shape}")
        ox, oy = self.origin
        with np.errstate(invalid="ignore"):
            cols = np.floor((pts[..., 0] - ox) / self.resolution)
            rows = np.floor((pts[..., 1] - oy) / self.resolution)
        big = float(max(self.height, self.width) + 1)
        rows = np.nan_to_num(np.clip(rows, -big, big), nan=-1.0).astype(np.int64)
        cols = np.nan_to_num(np.clip(cols, -big, big), nan=-1.0).astype(np.int64)
        return rows, cols

    def center_of(self, rows: Any, cols: Any) -> np.ndarray:
        """World centres ``(..., 2)`` of cells ``(rows, cols)`` (any broadcastable shapes)."""
        r, c = np.broadcast_arrays(np.asarray(rows, dtype=float), np.asarray(cols, dtype=float))
        ox, oy = self.origin
        return np.stack((ox + (c + 0.5) * self.resolution, oy + (r + 0.5) * self.resolution), -1)

    def in_bounds(self, rows: Any, cols: Any) -> np.ndarray:
        """Whether each ``(row, col)`` indexes a cell of the grid."""
        r = np.asarray(rows)
        c = np.asarray(cols)
        return (r >= 0) & (r < self.height) & (c >= 0) & (c < self.width)

    def occupied_at(self, points: Any, *, outside: bool = True) -> np.ndarray:
        """Whether the cell under each point is occupied; points off the grid give ``outside``."""
        rows, cols = self.cell_of(points)
        inside = self.in_bounds(rows, cols)
        out = np.full(rows.shape, bool(outside))
        out[inside] = self.occupied[rows[inside], cols[inside]]
        return out

    @cached_property
    def padded(self) -> np.ndarray:
        """``occupied`` with a ring of occupied cells around it, ``(H + 2, W + 2)``, read-only."""
        return readonly(np.pad(self.occupied, 1, constant_values=True))

    @cached_property
    def _ring_distances(self) -> tuple[np.ndarray, np.ndarray]:
        """Chessboard distances (cells) on the grid padded by one occupied ring.

        ``[0]``: from each cell to the nearest occupied cell (0 on occupied ones); ``[1]``: to
        the nearest free cell (0 on free ones; a large value when there is none).
        """
        # scipy.ndimage costs a third of a second to import: only grid worlds need it.
        from scipy.ndimage import distance_transform_cdt

        padded = self.padded
        to_occupied = distance_transform_cdt(~padded, metric="chessboard")
        if padded.all():
            to_free = np.full(padded.shape, 2 * CLEARANCE_WINDOW, dtype=to_occupied.dtype)
        else:
            to_free = distance_transform_cdt(padded, metric="chessboard")
        return readonly(to_occupied), readonly(to_free)

    def distance(self, points: Any) -> np.ndarray:
        """Signed distance (metres) from ``points`` (``(..., 2)``) to the occupied cells.

        Cells are closed squares and the outside of the grid counts as occupied. Outside the
        occupied cells the value is the exact distance to the nearest one; inside, minus the
        exact distance to the nearest free cell (0 on a boundary); off the grid, minus the
        distance to the grid's box. The search runs in a window of cells around each point,
        sized from a chessboard distance transform (:func:`grid_distance_loops`); values
        beyond ``CLEARANCE_WINDOW - 1`` cells are reported as that many cells.
        """
        pts = np.asarray(points, dtype=float)
        if pts.ndim == 0 or pts.shape[-1] != 2:
            raise ParameterError(f"points: expected shape (..., 2), got {pts.shape}")
        u = np.ascontiguousarray((pts.reshape(-1, 2) - np.asarray(self.origin)) / self.resolution)
        out = np.empty(u.shape[0])
        to_occupied, to_free = self._ring_distances
        cells = (self.occupied, self.padded, to_occupied, to_free)
        grid_distance_loops(u, *cells, CLEARANCE_WINDOW, out)
        return (out * self.resolution).reshape(pts.shape[:-1])

    def nearest_occupied(self, point: Any) -> tuple[int, int, float]:
        """``(row, col, distance)`` of the occupied cell nearest ``point`` within the window.

        ``row``/``col`` are -1 when no occupied cell lies within ``CLEARANCE_WINDOW`` cells.
        """
        u = (np.asarray(point, dtype=float).reshape(2) - np.asarray(self.origin)) / self.resolution
        h, w = self.shape
        k = CLEARANCE_WINDOW
        c0, r0 = (int(v) for v in np.floor(u))
        rows, cols = np.mgrid[r0 - k : r0 + k + 1, c0 - k : c0 + k + 1]
        ok = (rows >= 0) & (rows < h) & (cols >= 0) & (cols < w)
        occ = np.zeros(rows.shape, dtype=bool)
        occ[ok] = self.occupied[rows[ok], cols[ok]]
        if not occ.any():
            return -1, -1, math.inf
        dx = np.maximum(np.maximum(cols - u[0], u[0] - (cols + 1)), 0.0)
        dy = np.maximum(np.maximum(rows - u[1], u[1] - (rows + 1)), 0.0)
        dist = np.where(occ, np.hypot(dx, dy), np.inf)
        i = int(np.argmin(dist))
        return int(rows.flat[i]), int(cols.flat[i]), float(dist.flat[i]) * self.resolution

    def blocked_rectangles(self) -> np.ndarray:
        """Occupied cells merged into disjoint axis-aligned rectangles, ``(k, 4)`` world boxes.

        Each row's runs of occupied cells are merged, then runs spanning the same columns in
        consecutive rows; the rows of the result are ``(xmin, ymin, xmax, ymax)``.
        """
        occ = self.occupied
        h, w = occ.shape
        padded = np.zeros((h, w + 2), dtype=np.int8)
        padded[:, 1:-1] = occ
        step = np.diff(padded, axis=1)
        run_row, run_c0 = np.nonzero(step == 1)
        _, run_c1 = np.nonzero(step == -1)
        if run_row.size == 0:
            return np.empty((0, 4))
        order = np.lexsort((run_row, run_c1, run_c0))
        r, c0, c1 = run_row[order], run_c0[order], run_c1[order]
        new = np.ones(r.size, dtype=bool)
        new[1:] = (c0[1:] != c0[:-1]) | (c1[1:] != c1[:-1]) | (r[1:] != r[:-1] + 1)
        first = np.flatnonzero(new)
        last = np.append(first[1:] - 1, r.size - 1)
        ox, oy = self.origin
        res = self.resolution
        return np.stack(
            (
                ox + c0[first] * res,
                oy + r[first] * res,
                ox + c1[first] * res,
                oy + (r[last] + 1) * res,
            ),
            axis=1,
        )

    def blocked_geometry(self) -> shapely.Geometry:
        """The union of the occupied cells as one shapely (Multi)Polygon (empty if none)."""
        boxes = self.blocked_rectangles()
        if boxes.size == 0:
            return shapely.Polygon()
        return shapely.union_all(shapely.box(boxes[:, 0], boxes[:, 1], boxes[:, 2], boxes[:, 3]))


@jit
def grid_distance_loops(
    u: np.ndarray,
    occupied: np.ndarray,
    padded: np.ndarray,
    to_occupied: np.ndarray,
    to_free: np.ndarray,
    window: int,
    out: np.ndarray,
) -> None:
    """Signed distance in cells from the points ``u`` (n, 2; in cells from the origin) to
    the occupied cells (closed squares; ``padded`` is ``occupied`` in a ring of occupied
    cells, ``to_occupied``/``to_free`` its chessboard distances to the nearest occupied and
    free cell). Each point searches the cells within ``ceil(√2 · chessboard distance) + 1``
    of its own (at most ``window``; farther is reported as ``window - 1``); a point off the
    grid gets minus its distance to the grid's box (a NaN coordinate counts as 0 off)."""
    h, w = occupied.shape
    for n in range(u.shape[0]):
        ux = u[n, 0]
        uy = u[n, 1]
        if not (0.0 <= ux <= w and 0.0 <= uy <= h):
            gx = 0.0 if math.isnan(ux) else max(-ux, ux - w, 0.0)
            gy = 0.0 if math.isnan(uy) else max(-uy, uy - h, 0.0)
            out[n] = -math.hypot(gx, gy)
            continue
        col = min(math.floor(ux), w - 1)
        row = min(math.floor(uy), h - 1)
        blocked = occupied[row, col]
        steps = to_free[row + 1, col + 1] if blocked else to_occupied[row + 1, col + 1]
        k = min(math.ceil(steps * _SQRT2) + 1, window)
        best = window - 1.0
        for r in range(row - k, row + k + 1):
            dy = max(r - uy, uy - (r + 1), 0.0)
            pr = min(max(r + 1, 0), h + 1)
            for c in range(col - k, col + k + 1):
                if padded[pr, min(max(c + 1, 0), w + 1)] != blocked:
                    best = min(best, math.hypot(max(c - ux, ux - (c + 1), 0.0), dy))
        out[n] = -best if blocked else best
