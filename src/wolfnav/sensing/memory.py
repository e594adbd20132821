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
from typing import Any

import numpy as np

from wolfnav.errors import ParameterError
from wolfnav.sensing.lidar import Scan, beam_spacing
from wolfnav.sensing.memory_kernel import (
    FOLD_SCAN,
    HIT_CELLS,
    NEAR_POINTS_AROUND,
    NEAR_POINTS_SCAN,
    STAMP,
)
from wolfnav.sensing.segment_kernel import (
    FIRST_BLOCKED,
    FIRST_BLOCKED_SAMPLED,
    SEGMENT_BLOCKED_SAMPLED,
)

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


HIT_GAIN = 3
MISS_LOSS = 1
EVIDENCE_CAP = 6
_GAIN_LOSS_CAP = np.array((HIT_GAIN, MISS_LOSS, EVIDENCE_CAP))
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
        self._hit_prm = np.array((xmin, ymin, self.cell, self.map_cell, LATTICE_TOL, HIT_NUDGE))
        self._last_scan: Scan | None = None
        self._last_cells: tuple[np.ndarray, np.ndarray, np.ndarray] | None = None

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

    def cell_blocked(self, flat: int) -> bool:
        """Whether the cell with row-major index ``flat`` is blocked."""
        row, col = divmod(flat, self.width)
        return bool(self._blocked[row + self._pad, col + self._pad] > 0)

    def hit_cells(
        self, points: np.ndarray, cos: np.ndarray, sin: np.ndarray
    ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Cells of beam hits ``points`` (n, 2) on beams of directions (cos, sin), and which
        hits say nothing of a cell (n,).

        In an aligned memory a hit on a face of a map cell (one coordinate whole in map
        cells) belongs to the cell behind the face; one on a vertex (both whole) does not
        say which of the cells meeting there is the obstacle, and one on the outer boundary
        belongs to no cell (the outside is wall). Otherwise a hit is in the cell holding it
        (clipped).
        """
        if HIT_CELLS is not None and points.ndim == 2:
            n = points.shape[0]
            row = np.empty(n, dtype=np.intp)
            col = np.empty(n, dtype=np.intp)
            void = np.empty(n, dtype=bool)
            HIT_CELLS(
                points,
                cos,
                sin,
                self._hit_prm,
                self.aligned,
                self.height,
                self.width,
                row,
                col,
                void,
            )
            return row, col, void
        if not self.aligned:
            row, col = self.cells(points)
            return row, col, np.zeros(points.shape[0], dtype=bool)
        lattice = (points - self.origin) / self.map_cell
        on_line = np.abs(lattice - np.rint(lattice)) < LATTICE_TOL
        step = np.empty_like(lattice)
        np.sign(cos, out=step[:, 0])
        np.sign(sin, out=step[:, 1])
        step *= HIT_NUDGE
        lattice += np.where(on_line, step, 0.0)
        ij = np.floor(lattice * (self.map_cell / self.cell)).astype(np.intp)
        col = np.minimum(np.maximum(ij[:, 0], 0), self.width - 1)
        row = np.minimum(np.maximum(ij[:, 1], 0), self.height - 1)
        void = (on_line[:, 0] & on_line[:, 1]) | (col != ij[:, 0]) | (row != ij[:, 1])
        return row, col, void

    def scan_hit_cells(self, scan: Scan) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """:meth:`hit_cells` of every hit of ``scan`` (in beam order), kept for the last scan:
        the tracker and :meth:`update` both need them."""
        if scan is not self._last_scan:
            cos, sin = scan.directions
            self._last_cells = self.hit_cells(scan.points(), cos[scan.hits], sin[scan.hits])
            self._last_scan = scan
        return self._last_cells  # type: ignore[return-value]

    def centers(self, row: np.ndarray, col: np.ndarray) -> np.ndarray:
        """World coordinates of cell centres."""
        xy = np.empty((*np.shape(col), 2))
        xy[..., 0] = col
        xy[..., 1] = row
        xy += 0.5
        xy *= self.cell
        return np.add(self.origin, xy, out=xy)

    def _fold_prm(self, scan: Scan) -> tuple[float, ...]:
        """The scan's origin, the memory's origin and cell, and the scan's beam spacing: the
        parameters of the compiled fold."""
        ox, oy = scan.origin.tolist()
        return (ox, oy, *self._origin_xy, self.cell, beam_spacing(scan.angles))

    def _fold_inputs(self, scan: Scan) -> tuple[Any, ...]:
        """What :func:`~wolfnav.sensing.sense_kernel.track_and_fold_loops` takes of the
        memory to fold ``scan`` into it: its grids (changed in place) and parameters."""
        grids = (self.evidence, self.seen_free, self.appeared, self.points, self._blocked)
        return (
            grids,
            self._hit_prm,
            self.aligned,
            self._fold_prm(scan),
            self._steps(scan),
            _GAIN_LOSS_CAP,
            self._pad,
            self._stamp,
        )

    def _folded(self, fresh: np.ndarray, freed: int, stamps: int) -> None:
        """Book a compiled fold: the cells newly blocked, the count freed, and how many times
        the blocked grid was stamped. (Its hit cells are not kept: :meth:`scan_hit_cells`
        computes them again, the same, if asked.)"""
        self._last_scan = None
        self.stamps += stamps
        if fresh.size:
            self.newly_blocked.append(fresh)
        self.newly_freed += freed

    def update(self, scan: Scan, keep: np.ndarray | None = None) -> None:
        """Fold one scan into the grid.

        ``keep`` (b,) marks the hits to remember as obstacles (the static ones); hits of
        tracked moving obstacles are left out but their cells are not cleared either.
        """
        ranges = scan.ranges
        hits = scan.hits
        cos, sin = scan.directions
        steps = self._steps(scan)
        if FOLD_SCAN is not None:
            r_hit, c_hit, void = self.scan_hit_cells(scan)
            prm = self._fold_prm(scan)
            added, freed = FOLD_SCAN(
                ranges,
                hits,
                hits if keep is None else keep,
                cos,
                sin,
                prm,
                steps,
                scan.points(),
                r_hit,
                c_hit,
                void,
                self.evidence,
                self.seen_free,
                self.appeared,
                self.points,
                _GAIN_LOSS_CAP,
            )
            self._stamp_changes(added, freed)
            return
        ox, oy, _, _, _, spacing = self._fold_prm(scan)
        inv = 1.0 / self.cell
        # Samples one cell apart along every beam, in cell units, up to one cell short
        # of the hit (the hit cell itself is not crossed).
        limit = np.where(hits, ranges * inv - 1.0, ranges * inv)
        beam, sample = np.nonzero(steps[None, :] < limit[:, None])
        k = steps[sample]
        col = ((ox - self.origin[0]) * inv + k * cos[beam]).astype(np.intp)
        row = ((oy - self.origin[1]) * inv + k * sin[beam]).astype(np.intp)
        np.minimum(np.maximum(col, 0, out=col), self.width - 1, out=col)
        np.minimum(np.maximum(row, 0, out=row), self.height - 1, out=row)
        miss = row * self.width + col
        limit *= self.cell

        hit_points = scan.points()
        keep_hits = None if keep is None else keep[hits]
        r_hit, c_hit, void = self.scan_hit_cells(scan)
        if void.any():
            keep_hits = ~void if keep_hits is None else keep_hits & ~void
        hit = r_hit * self.width + c_hit
        if keep_hits is not None:
            hit_points = hit_points[keep_hits]
            hit = hit[keep_hits]

        ev = self.evidence.ravel()
        seen = self.seen_free.ravel()
        seen_before_hit = seen[hit]
        occupied = ev[miss] > 0
        seen[miss[~occupied]] = True
        freed = np.empty(0, dtype=np.intp)
        if occupied.any():
            # A beam only contradicts a remembered point it passes close to (within half
            # the beam spacing, a quarter to half a cell): a beam grazing a wall crosses
            # cells that hold the wall's surface beside its line.
            cand = miss[occupied]
            b = beam[occupied]
            q = self.points.reshape(-1, 2)[cand]
            qx, qy = q[:, 0] - ox, q[:, 1] - oy
            ahead = qx * cos[b] + qy * sin[b]
            perp = np.abs(qx * sin[b] - qy * cos[b])
            tol = np.minimum(np.maximum(0.5 * spacing * ahead, 0.25 * self.cell), 0.5 * self.cell)
            cand = np.unique(cand[(perp < tol) & (ahead < limit[b])])
            if cand.size:
                ev[cand] = np.maximum(ev[cand] - MISS_LOSS, 0)
                freed = cand[ev[cand] == 0]
                self.appeared.ravel()[freed] = False

        before_hit = ev[hit]
        ev[hit] = np.minimum(before_hit + HIT_GAIN, EVIDENCE_CAP)
        self.points.reshape(-1, 2)[hit] = hit_points
        fresh = before_hit == 0
        if fresh.any():
            added, first = np.unique(hit[fresh], return_index=True)
            self.appeared.ravel()[added] = seen_before_hit[fresh][first]
        else:
            added = hit[fresh]
        self._stamp_changes(added, freed[ev[freed] == 0])

    def _stamp_changes(self, added: np.ndarray, freed: np.ndarray) -> None:
        """Stamp the cells that became occupied into the inflated grid, and out those that
        became free."""
        if added.size:
            self._stamp_cells(added, +1)
        if freed.size:
            self._stamp_cells(freed, -1)
            self.newly_freed += int(freed.size)

    def _stamp_cells(self, flat: np.ndarray, sign: int) -> None:
        self.stamps += 1
        if STAMP is not None:
            fresh = np.empty(flat.shape[0] * self._stamp.shape[0], dtype=np.intp)
            m = STAMP(
                flat, self.width, self.height, self._pad, self._stamp, self._blocked, sign, fresh
            )
            if m:
                self.newly_blocked.append(fresh[:m])
            return
        padded_width = self.width + 2 * self._pad
        row, col = np.divmod(flat, self.width)
        centre = (row + self._pad) * padded_width + (col + self._pad)
        idx = (centre[:, None] + self._stamp[None, :]).ravel()
        grid = self._blocked.ravel()
        if sign > 0:
            was_free = grid[idx] == 0
            np.add.at(grid, idx, 1)
            fresh = np.unique(idx[was_free])
            if fresh.size:
                prow, pcol = np.divmod(fresh, padded_width)
                prow -= self._pad
                pcol -= self._pad
                inside = (prow >= 0) & (prow < self.height) & (pcol >= 0) & (pcol < self.width)
                self.newly_blocked.append(prow[inside] * self.width + pcol[inside])
        else:
            np.subtract.at(grid, idx, 1)

    def take_changes(self) -> tuple[np.ndarray, int]:
        """Cells newly blocked and the count of cells freed since the last call; resets both."""
        fresh = self.newly_blocked
        blocked = fresh[0] if len(fresh) == 1 else np.concatenate(fresh) if fresh else _NO_CELLS
        freed = self.newly_freed
        self.newly_blocked = []
        self.newly_freed = 0
        return blocked, freed

    def _window(self, center: np.ndarray, radius: float) -> tuple[int, int, int, int]:
        """Rows ``r0:r1`` and columns ``c0:c1`` of the cells within ``radius`` of ``center``
        (plus a cell), clipped to the grid."""
        reach = math.ceil(radius / self.cell) + 1
        row, col = self.cell_of(center)
        r0, r1 = max(0, row - reach), min(self.height, row + reach + 1)
        c0, c1 = max(0, col - reach), min(self.width, col + reach + 1)
        return r0, r1, c0, c1

    def obstacles_near(
        self,
        center: np.ndarray,
        reach: float,
        reach2: float,
        extra: np.ndarray,
        take: np.ndarray,
        dense2: float = math.inf,
    ) -> np.ndarray:
        """The obstacle points within ``reach`` of ``center``, (k, 2): those of
        :meth:`points_near`, then the points ``extra[take]`` within ``dense``, in that order.

        What the planners test their moves against: the memory keeps one point per cell, and
        the current scan's hits (``extra``) are denser near the robot, where corners matter.
        A point is within a distance when ``dx*dx + dy*dy`` is at most its square, given as
        ``reach2`` and ``dense2`` (squared as the caller squares them).
        """
        px, py = float(center[0]), float(center[1])
        if NEAR_POINTS_AROUND is not None:
            x0, y0 = self._origin_xy
            prm = (px, py, float(reach), float(reach2), float(dense2), x0, y0, self.cell)
            return NEAR_POINTS_AROUND(self.evidence, self.points, self.aligned, prm, extra, take)
        p = np.array((px, py))
        rel = extra - p
        near = take & (np.einsum("ij,ij->i", rel, rel) <= dense2)
        pts = np.concatenate([self.points_near(p, reach), extra[near]])
        keep = np.einsum("ij,ij->i", pts - p, pts - p) <= reach2
        return pts[keep]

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
        ``static`` (b,) and no longer than ``within`` (one compiled call where it can be)."""
        if NEAR_POINTS_SCAN is not None:
            px, py = float(center[0]), float(center[1])
            x0, y0 = self._origin_xy
            prm = (px, py, float(reach), float(reach2), math.inf, x0, y0, self.cell)
            extra, ranges, hits = scan.points(), scan.ranges, scan.hits
            return NEAR_POINTS_SCAN(
                self.evidence, self.points, self.aligned, prm, extra, static, ranges, hits, within
            )
        take = (static & (scan.ranges <= within))[scan.hits]
        return self.obstacles_near(center, reach, reach2, scan.points(), take)

    def points_near(self, center: np.ndarray, radius: float) -> np.ndarray:
        """Remembered obstacle points around ``center``: those of the cells within
        ``radius`` (plus a cell), and for an aligned memory the corners of those cells, (k, 2)."""
        r0, r1, c0, c1 = self._window(center, radius)
        window = self.evidence[r0:r1, c0:c1] > 0
        points = self.points[r0:r1, c0:c1][window]
        if not self.aligned or points.shape[0] == 0:
            return points
        # Lattice corner (i, j), i rows and j columns from the window's lower left, is a
        # corner of an occupied cell; listed in row-major order.
        corner = np.zeros((r1 - r0 + 1, c1 - c0 + 1), dtype=bool)
        corner[:-1, :-1] = window
        corner[1:, :-1] |= window
        corner[:-1, 1:] |= window
        corner[1:, 1:] |= window
        i, j = np.nonzero(corner)
        out = np.empty((points.shape[0] + i.shape[0], 2))
        out[: points.shape[0]] = points
        xy = out[points.shape[0] :]
        xy[:, 0] = j + c0
        xy[:, 1] = i + r0
        xy *= self.cell
        xy += self.origin
        return out

    def occupied_points(self) -> np.ndarray:
        """Every remembered obstacle point, (k, 2)."""
        return self.points[self.evidence > 0]

    def segments_clear(self, start: np.ndarray, ends: np.ndarray) -> np.ndarray:
        """Whether each straight segment ``start`` -> ``ends[i]`` avoids blocked cells, (k,).

        An aligned memory tests every cell a segment passes through (its blocked cells are
        the obstacles themselves, and a line can clip one's corner between two samples);
        otherwise the segment is sampled every half cell (blocked regions are inflated by
        the robot's radius, at least two cells across).
        """
        start = np.asarray(start, dtype=float)
        ends = np.atleast_2d(ends)
        first = self._first_blocked(start, ends)
        if first is not None:
            return first < 0
        row, col = self._segment_cells(start, ends)
        p = self._pad
        return ~(self._blocked[row + p, col + p] > 0).any(axis=1)

    def segment_clear(self, start: np.ndarray, end: np.ndarray) -> bool:
        """:meth:`segments_clear` of the one segment ``start`` -> ``end`` (2,) each (the
        goal-in-sight test of every control step: one compiled call on a memory that is
        not aligned)."""
        start = np.asarray(start, dtype=float)
        end = np.asarray(end, dtype=float)
        if SEGMENT_BLOCKED_SAMPLED is not None and not self.aligned and end.shape == (2,):
            first = SEGMENT_BLOCKED_SAMPLED(
                start, end, self.origin, self.cell, self._blocked, self._pad
            )
            if first != -2:
                return first == -1
        return bool(self.segments_clear(start, end[None, :])[0])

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
        start = np.asarray(start, dtype=float)
        end = np.asarray(end, dtype=float)[None, :]
        first = self._first_blocked(start, end)
        if first is not None:
            return int(first[0])
        row, col = self._segment_cells(start, end)
        row, col = row.ravel(), col.ravel()
        hit = np.flatnonzero(self._blocked[row + self._pad, col + self._pad] > 0)
        return int(row[hit[0]] * self.width + col[hit[0]]) if hit.size else -1

    def _first_blocked(self, start: np.ndarray, ends: np.ndarray) -> np.ndarray | None:
        """The first blocked cell on each segment, or -1, (k,): the compiled walk over the
        cells of :meth:`_segment_cells`; ``None`` without the kernels or for a segment with
        non-finite or astronomically far ends, which the NumPy code answers."""
        walk = FIRST_BLOCKED if self.aligned else FIRST_BLOCKED_SAMPLED
        if walk is None:
            return None
        out = np.empty(ends.shape[0], dtype=np.intp)
        ok = walk(
            start,
            np.asarray(ends, dtype=float),
            self.origin,
            self.cell,
            self._blocked,
            self._pad,
            out,
        )
        return out if ok else None

    def _segment_cells(self, start: np.ndarray, ends: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """The cells :meth:`segments_clear` tests for each segment, (k, m) rows and columns."""
        if self.aligned:
            return self._cells_crossed(start, ends)
        length = np.linalg.norm(ends - start, axis=1)
        n = max(2, math.ceil(float(length.max(initial=0.0)) / (0.5 * self.cell)) + 1)
        frac = np.linspace(0.0, 1.0, n)
        return self.cells(start + frac[None, :, None] * (ends - start)[:, None, :])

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

    def _cells_crossed(self, start: np.ndarray, ends: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Row and column of every cell each segment passes through, (k, m) each (rows padded
        by repeating a cell of the segment). The segment is cut where it crosses the lattice
        lines; the midpoint of every piece lies in one cell of it."""
        a = (start - self.origin) / self.cell
        b = (ends - self.origin) / self.cell
        d = b - a
        lo = np.floor(np.minimum(a, b))
        count = (np.floor(np.maximum(a, b)) - lo).astype(np.intp)
        most = count.max(axis=0, initial=0).tolist()
        # Crossing parameters: 0 and 1, then those of the vertical lines, then of the
        # horizontal ones; unused slots (a segment crossing fewer lines) are 1.
        t = np.ones((b.shape[0], 2 + most[0] + most[1]))
        t[:, 0] = 0.0
        step = np.where(d == 0.0, 1.0, d)  # no line is crossed along an axis with d = 0
        first = 2
        for axis in (0, 1):
            m = most[axis]
            if m == 0:
                continue
            k = np.arange(1, m + 1)
            block = t[:, first : first + m]
            np.subtract(lo[:, axis, None] + k, a[axis], out=block)
            block /= step[:, axis, None]
            block[k > count[:, axis, None]] = 1.0
            first += m
        np.minimum(np.maximum(t, 0.0, out=t), 1.0, out=t)
        t.sort(axis=1)
        mid = 0.5 * (t[:, 1:] + t[:, :-1])
        x = np.floor(a[0] + mid * d[:, 0, None]).astype(np.intp)
        y = np.floor(a[1] + mid * d[:, 1, None]).astype(np.intp)
        col = np.minimum(np.maximum(x, 0, out=x), self.width - 1, out=x)
        row = np.minimum(np.maximum(y, 0, out=y), self.height - 1, out=y)
        return row, col
