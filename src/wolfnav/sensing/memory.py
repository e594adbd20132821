"""What the robot has seen: an occupancy grid built from lidar scans only.

Unseen space is assumed free (the free-space assumption of D* Lite and TangentBug).
Every beam adds evidence: its hit cell becomes more occupied, the cells it crossed become
more free, so a place a moving obstacle has left is not remembered as a wall. Each
occupied cell keeps the exact hit point that marked it, so clearance checks work on real
sensed points rather than on cell centres. A second grid counts, for every cell, the
occupied cells within the robot's inflation radius (the configuration-space obstacle);
it is updated incrementally from the cells that changed.

An *aligned* memory (a grid world, the memory cell a multiple of the map's resolution and
the same lattice) knows that obstacles fill whole cells: a hit is binned a hair beyond the
surface (a hit on a cell's face belongs to the cell behind it, not to the free one in front;
one on a vertex or on the outer boundary is left out), the tracker bins hits the same way,
segments are tested against every cell they cross, and the corners of occupied cells count
as obstacle points too. Sampled hits miss a convex corner by up to the beam spacing over the
sine of the grazing angle, which at grazing incidence is more than any safety margin; the
corner itself closes that gap.
"""

from __future__ import annotations

import math

import numpy as np

from wolfnav.errors import ParameterError
from wolfnav.sensing.evidence import (
    EVIDENCE_CAP,
    HIT_GAIN,
    MISS_LOSS,
    fold_scan,
    hit_cells,
    near_points,
    near_scan_points,
    stamp,
)
from wolfnav.sensing.lidar import Scan, beam_spacing
from wolfnav.sensing.sight import first_blocked

__all__ = ["EVIDENCE_CAP", "HIT_GAIN", "MISS_LOSS", "OccupancyMemory", "cell_for"]

# The largest memory grid, as large as the largest map the readers accept (2^25 cells, e.g.
# 5792 x 5792). The grids start as zeros, which cost no memory until written; a planner that
# computes a cost-to-go over the whole grid has its own, lower bound (planners/geodesic.py).
MAX_GRID_CELLS = 1 << 25


def cell_for(width: float, height: float, cells: int) -> float:
    """The smallest cell size of three significant digits whose grid over ``width`` x
    ``height`` metres has at most ``cells`` cells (a grid has whole cells per side)."""
    cell = math.sqrt(width * height / cells)
    if not (math.isfinite(cell) and cell > 0):
        return cell
    step = 10.0 ** (math.floor(math.log10(cell)) - 2)  # one unit of the third digit
    digits = math.ceil(cell / step)
    for _ in range(1000):
        rounded = float(f"{digits * step:.3g}")
        if math.ceil(width / rounded) * math.ceil(height / rounded) <= cells:
            return rounded
        digits += 1
    return rounded


_NO_CELLS = np.empty(0, dtype=np.intp)  # take_changes' answer when no cell was blocked
_NO_CELLS.setflags(write=False)
# An aligned memory: a hit coordinate this close (in map cells) to a whole number is on a
# lattice line of the map, and is moved this far (in map cells) past it along the beam.
LATTICE_TOL = 1e-6
HIT_NUDGE = 0.01


class OccupancyMemory:
    """Evidence grid over ``bounds`` with square cells of side ``cell``.

    ``inflation`` is the radius (m) around an occupied cell within which a cell counts as
    blocked for the robot's centre (normally the robot radius). ``aligned`` says the world's
    obstacles fill whole cells of a map whose lattice is this one or a refinement of it, with
    cells of side ``map_cell`` (default ``cell``; ``cell`` must be a whole multiple of it).
    """

    def __init__(
        self,
        bounds: tuple[float, float, float, float],
        cell: float,
        inflation: float,
        *,
        aligned: bool = False,
        map_cell: float | None = None,
    ) -> None:
        xmin, ymin, xmax, ymax = (float(b) for b in bounds)
        if not (math.isfinite(cell) and cell > 0):
            raise ParameterError(f"memory cell size must be a positive number, got {cell}")
        if not (math.isfinite(inflation) and inflation >= 0):
            raise ParameterError(f"inflation must be a non-negative number, got {inflation}")
        cells = ((xmax - xmin) / cell) * ((ymax - ymin) / cell)
        if not cells <= MAX_GRID_CELLS:
            coarser = cell_for(xmax - xmin, ymax - ymin, MAX_GRID_CELLS)
            fix = (
                f"use cells of at least {coarser:.3g} m (the planners' cell_size parameter) or "
                if math.isfinite(coarser)
                else "use "
            )
            raise ParameterError(
                f"a memory of {cell:.3g} m cells over {xmax - xmin:.3g} x {ymax - ymin:.3g} m "
                f"would have {cells:.3g} cells, more than the {MAX_GRID_CELLS} allowed: "
                f"{fix}smaller world bounds"
            )
        self.origin = np.array([xmin, ymin])
        self.origin.setflags(write=False)
        self._origin_xy: tuple[float, float] = tuple(self.origin.tolist())
        self.cell = float(cell)
        self.width = max(1, math.ceil((xmax - xmin) / cell))
        self.height = max(1, math.ceil((ymax - ymin) / cell))
        self.inflation = float(inflation)
        self.aligned = bool(aligned)
        self.map_cell = self.cell if map_cell is None else float(map_cell)
        if self.aligned and not (
            self.map_cell > 0
            and abs(self.cell / self.map_cell - round(self.cell / self.map_cell)) < 1e-9
        ):
            raise ParameterError(
                f"an aligned memory's cell {cell} must be a whole multiple of its map cell "
                f"{map_cell}"
            )
        self.evidence = np.zeros((self.height, self.width), dtype=np.int8)
        self.points = np.zeros((self.height, self.width, 2))
        self.seen_free = np.zeros((self.height, self.width), dtype=bool)
        self.appeared = np.zeros((self.height, self.width), dtype=bool)
        reach = math.floor(inflation / cell)
        self._pad = reach + 1
        oy, ox = np.mgrid[-reach : reach + 1, -reach : reach + 1]
        keep = np.hypot(ox, oy) * cell <= inflation
        padded_width = self.width + 2 * self._pad
        self._stamp = (oy[keep] * padded_width + ox[keep]).astype(np.intp)
        self._blocked = np.zeros((self.height + 2 * self._pad, padded_width), dtype=np.int32)
        self.newly_blocked: list[np.ndarray] = []
        self._step_cache = np.empty(0)
        self._diagonal = math.hypot(self.width * self.cell, self.height * self.cell)
        self.newly_freed = 0
        self.stamps = 0  # how many times the blocked grid changed (cells stamped in or out)
        self._hit_prm = (xmin, ymin, self.cell, self.map_cell, LATTICE_TOL, HIT_NUDGE)

    @property
    def blocked(self) -> np.ndarray:
        """Boolean (height, width) grid: cells where the robot's centre would touch a wall."""
        p = self._pad
        return self._blocked[p:-p, p:-p] > 0

    @property
    def padded_blocked(self) -> tuple[np.ndarray, int]:
        """The grid of blocking counts padded by ``pad`` cells on every side (a cell is
        blocked when > 0) and ``pad``: what the compiled kernels read."""
        return self._blocked, self._pad

    def _steps(self, scan: Scan) -> np.ndarray:
        """Sample distances 1, 2, ... cells along a beam of the scan's ``max_range``, cached.

        A range longer than the grid's diagonal is cut to the scan's longest beam plus a
        cell: no beam is sampled beyond its own range, so this drops only samples that no
        beam uses, and keeps a huge sensor range from allocating that many samples.
        """
        reach = scan.max_range
        if reach > self._diagonal:
            reach = min(reach, float(scan.ranges.max(initial=0.0)) + self.cell)
        n = max(1, math.ceil(reach / self.cell))
        if self._step_cache.size != n:
            self._step_cache = np.arange(1, n + 1, dtype=float)
        return self._step_cache

    def cells_blocked(self, flat: np.ndarray) -> np.ndarray:
        """Whether the cells with row-major indices ``flat`` are blocked."""
        row, col = np.divmod(flat, self.width)
        return self._blocked[row + self._pad, col + self._pad] > 0

    def cells(self, points: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Row and column indices of the cells holding ``points`` (n, 2), clipped to the grid."""
        ij = np.floor((points - self.origin) / self.cell).astype(np.intp)
        col = np.minimum(np.maximum(ij[..., 0], 0), self.width - 1)
        row = np.minimum(np.maximum(ij[..., 1], 0), self.height - 1)
        return row, col

    def cell_of(self, point: np.ndarray) -> tuple[int, int]:
        """Row and column of the cell holding one point, clipped (:meth:`cells` in plain
        floats, for the many single-point lookups of a control step)."""
        x, y = point[0], point[1]
        ox, oy = self._origin_xy
        col = math.floor((float(x) - ox) / self.cell)
        row = math.floor((float(y) - oy) / self.cell)
        return min(max(row, 0), self.height - 1), min(max(col, 0), self.width - 1)

    def flat_of(self, point: np.ndarray) -> int:
        """The row-major index of the cell holding one point, clipped (:meth:`cell_of`)."""
        row, col = self.cell_of(point)
        return row * self.width + col

    def cell_blocked(self, flat: int) -> bool:
        """Whether the cell with row-major index ``flat`` is blocked."""
        row, col = divmod(flat, self.width)
        return bool(self._blocked[row + self._pad, col + self._pad] > 0)

    def hit_cells(
        self, points: np.ndarray, cos: np.ndarray, sin: np.ndarray
    ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Cells (rows, columns) of beam hits ``points`` (n, 2) on beams of directions
        (cos, sin), and which hits say nothing of a cell (n,): on an aligned memory a hit on a
        face of a map cell belongs to the cell behind the face, one on a vertex or on the outer
        boundary to none (:func:`~wolfnav.sensing.evidence.hit_cells`)."""
        n = points.shape[0]
        row, col = np.empty(n, dtype=np.intp), np.empty(n, dtype=np.intp)
        void = np.empty(n, dtype=bool)
        points = np.ascontiguousarray(points, dtype=np.float64)
        dirs = np.ascontiguousarray(np.stack((cos, sin)), dtype=np.float64)
        shape = (self.height, self.width)
        hit_cells(
            points, np.ones(n, dtype=bool), dirs, self._hit_prm, self.aligned, shape, row, col, void
        )
        return row, col, void

    def scan_hit_cells(self, scan: Scan) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """:meth:`hit_cells` of every hit of ``scan``, in beam order."""
        cos, sin = scan.directions
        return self.hit_cells(scan.points(), cos[scan.hits], sin[scan.hits])

    def centers(self, row: np.ndarray, col: np.ndarray) -> np.ndarray:
        """World coordinates of cell centres."""
        xy = np.empty((*np.shape(col), 2))
        xy[..., 0] = col
        xy[..., 1] = row
        xy += 0.5
        xy *= self.cell
        return np.add(self.origin, xy, out=xy)

    def update(self, scan: Scan, keep: np.ndarray | None = None) -> None:
        """Fold one scan into the grid (:func:`~wolfnav.sensing.evidence.fold_scan`).

        ``keep`` (b,) marks the hits to remember as obstacles (the static ones); hits of
        tracked moving obstacles are left out but their cells are not cleared either.
        """
        fresh, freed, stamps = fold_scan(
            scan.origin,
            scan.ranges,
            scan.hits,
            scan.hits if keep is None else keep,
            scan.directions,
            scan.points(),
            beam_spacing(scan.angles),
            self._steps(scan),
            self._hit_prm,
            self.aligned,
            (self.evidence, self.seen_free, self.appeared, self.points),
            self._blocked,
            self._pad,
            self._stamp,
        )
        self.stamps += stamps
        if fresh.size:
            self.newly_blocked.append(fresh)
        self.newly_freed += freed

    def _stamp_cells(self, flat: np.ndarray, sign: int) -> None:
        """Stamp the cells ``flat`` (row-major) into (+1) or out of (-1) the inflated grid, as
        :meth:`update` does with the cells that became occupied or free."""
        self.stamps += 1
        flat = np.ascontiguousarray(flat, dtype=np.intp)
        fresh = stamp(flat, self.width, self._pad, self._stamp, self._blocked, int(sign))
        if fresh.size:
            self.newly_blocked.append(fresh)

    def take_changes(self) -> tuple[np.ndarray, int]:
        """Cells newly blocked and the count of cells freed since the last call; resets both."""
        fresh = self.newly_blocked
        blocked = fresh[0] if len(fresh) == 1 else np.concatenate(fresh) if fresh else _NO_CELLS
        freed = self.newly_freed
        self.newly_blocked = []
        self.newly_freed = 0
        return blocked, freed

    def obstacles_near(
        self,
        center: np.ndarray,
        reach: float,
        reach2: float,
        extra: np.ndarray,
        take: np.ndarray,
        dense2: float = math.inf,
    ) -> np.ndarray:
        """The obstacle points within ``reach`` of ``center``, (k, 2): the remembered points of
        the cells within ``reach`` (plus a cell) and, for an aligned memory, the corners of
        those cells, then the points ``extra[take]`` within ``dense``, in that order
        (:func:`~wolfnav.sensing.evidence.near_points`).

        What the planners test their moves against: the memory keeps one point per cell, and
        the current scan's hits (``extra``) are denser near the robot, where corners matter.
        A point is within a distance when ``dx*dx + dy*dy`` is at most its square, given as
        ``reach2`` and ``dense2`` (squared as the caller squares them).
        """
        x0, y0 = self._origin_xy
        prm = (float(center[0]), float(center[1]), float(reach), float(reach2), float(dense2))
        extra = np.ascontiguousarray(extra, dtype=np.float64).reshape(-1, 2)
        take = np.ascontiguousarray(take, dtype=bool)
        return near_points(
            self.evidence, self.points, self.aligned, (*prm, x0, y0, self.cell), extra, take
        )

    def obstacles_near_scan(
        self,
        center: np.ndarray,
        reach: float,
        reach2: float,
        scan: Scan,
        static: np.ndarray,
        within: float,
    ) -> np.ndarray:
        """:meth:`obstacles_near` with the hits of ``scan`` added: those of its beams that are
        ``static`` (b,) and no longer than ``within``."""
        x0, y0 = self._origin_xy
        prm = (float(center[0]), float(center[1]), float(reach), float(reach2), math.inf)
        return near_scan_points(
            self.evidence,
            self.points,
            self.aligned,
            (*prm, x0, y0, self.cell),
            scan.points(),
            scan.hits,
            scan.ranges,
            static,
            float(within),
        )

    def points_near(self, center: np.ndarray, radius: float) -> np.ndarray:
        """Remembered obstacle points around ``center``: those of the cells within
        ``radius`` (plus a cell), and for an aligned memory the corners of those cells, (k, 2)."""
        none = np.empty((0, 2))
        return self.obstacles_near(center, radius, math.inf, none, np.empty(0, dtype=bool))

    def occupied_points(self) -> np.ndarray:
        """Every remembered obstacle point, (k, 2)."""
        return self.points[self.evidence > 0]

    def segments_clear(self, start: np.ndarray, ends: np.ndarray) -> np.ndarray:
        """Whether each straight segment ``start`` -> ``ends[i]`` avoids blocked cells, (k,).

        An aligned memory tests every cell a segment passes through (its blocked cells are
        the obstacles themselves, and a line can clip one's corner between two samples);
        otherwise the segment is sampled every half cell (blocked regions are inflated by
        the robot's radius, at least two cells across): :mod:`wolfnav.sensing.sight`.
        """
        return self._first_blocked(start, np.atleast_2d(ends)) < 0

    def segment_clear(self, start: np.ndarray, end: np.ndarray) -> bool:
        """:meth:`segments_clear` of the one segment ``start`` -> ``end`` (2,) each (the
        goal-in-sight test of every control step)."""
        return bool(self._first_blocked(start, np.reshape(end, (1, 2)))[0] < 0)

    def sight_blocker(self, start: np.ndarray, end: np.ndarray, hint: int = -1) -> int:
        """:meth:`blocked_on`, trying first ``hint`` (the answer for an earlier segment): on
        an aligned memory, while that cell is still blocked and this segment crosses its
        interior, it is the answer without walking the whole line (hundreds of cells to a
        far goal on a large map)."""
        if hint >= 0 and self.aligned and self.cell_blocked(hint):
            if self.crosses_cell(start, end, hint):
                return hint
        return self.blocked_on(start, end)

    def blocked_on(self, start: np.ndarray, end: np.ndarray) -> int:
        """A blocked cell (row-major index) the segment ``start`` -> ``end`` passes through,
        or -1 when it is clear (the test of :meth:`segments_clear`)."""
        return int(self._first_blocked(start, np.reshape(end, (1, 2)))[0])

    def _first_blocked(self, start: np.ndarray, ends: np.ndarray) -> np.ndarray:
        """The first blocked cell on each segment ``start`` -> ``ends[i]``, or -1, (k,)."""
        out = np.empty(ends.shape[0], dtype=np.intp)
        start = np.ascontiguousarray(start, dtype=np.float64)
        ends = np.ascontiguousarray(ends, dtype=np.float64)
        first_blocked(
            start, ends, self.origin, self.cell, self._blocked, self._pad, self.aligned, out
        )
        return out

    def crosses_cell(self, start: np.ndarray, end: np.ndarray, flat: int) -> bool:
        """Whether the segment ``start`` -> ``end`` passes through the interior of cell
        ``flat`` (a slab test: then every exact test of the segment's cells finds it)."""
        row, col = divmod(int(flat), self.width)
        ox, oy = self._origin_xy
        ax, ay = (float(start[0]) - ox) / self.cell, (float(start[1]) - oy) / self.cell
        dx = (float(end[0]) - ox) / self.cell - ax
        dy = (float(end[1]) - oy) / self.cell - ay
        enter, leave = -math.inf, math.inf
        for lo, ai, di in ((col, ax, dx), (row, ay, dy)):
            if di == 0.0:
                if not lo < ai < lo + 1:
                    return False
                continue
            t0, t1 = (lo - ai) / di, (lo + 1 - ai) / di
            enter, leave = max(enter, min(t0, t1)), min(leave, max(t0, t1))
        return enter < leave and enter < 1.0 and leave > 0.0
