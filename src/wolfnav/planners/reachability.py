"""A proof from the robot's own memory that the target cannot be reached.

The memory assumes unseen space free, so what it remembers is a subset of the world's
obstacles, and a path that exists in the world also exists around the remembered obstacles
alone. When even that relaxed problem has no path, no path exists in the world: the robot
can stop and say the target is unreachable, sure of it, without knowing the whole map.

The relaxed problem is decided on the memory's grid, erring only towards "a path may exist":

- An obstacle is a remembered hit point (a point on a real surface; an aligned memory nudges
  it a hair inside the obstacle) or, in a memory aligned cell for cell with a grid map, the
  whole occupied cell. The robot's centre must keep ``radius`` from every obstacle.
- A cell is *surely blocked* when every point of it is within ``radius`` of one obstacle or
  of the arena's bounds, or close enough to the segment between two obstacles nearer to each
  other than the robot's diameter that every point of the cell is within ``radius`` of one
  of them (:func:`open_cells`). Only such cells are closed.
- A continuous path of the centre passes from cell to cell through shared sides or corners;
  a shared corner is a point of both other cells around it, which are then not surely
  blocked. So the cells of any path are joined by sides, and a 4-connected flood fill from
  the robot's cell over the open cells reaches a cell near the target whenever the world has
  a path. When it does not, the target is unreachable.

Lidar noise moves hit points along their beams; ``slack`` (a few noise deviations) is taken
off the radius, so a noisy point cannot close a passage that exists. The proof also assumes
the remembered points are static: a moving obstacle the tracker missed can close a passage
for as long as the memory keeps it (``docs/planner.md``).
"""

from __future__ import annotations

import math

import numpy as np
from scipy import ndimage

from wolfnav._jit import jit
from wolfnav.planners.base import PlannerSpec
from wolfnav.planners.carrot_kernel import chain, sighted_carrot
from wolfnav.planners.field_kernel import whole_search
from wolfnav.sensing.memory import OccupancyMemory
from wolfnav.world.geometry import segment_gap2

# The relaxed problem splits a memory cell until its parts are at most radius / SUB_CELLS
# across: two points closer than the robot's diameter close the cells within
# sqrt(r² - L²/4) of the segment between them, a band that must hold a chain of cells
# across the gap; with parts of r / 8 that holds for gaps up to 0.98 of the diameter
# (with the memory's own cells of r / 2, up to 0.71 only).
SUB_CELLS = 8
# The most cells the relaxed problem may have (the memory's may have up to 2^25).
MAX_RELAXED_CELLS = 1 << 22
_NO_POINTS = np.empty((0, 2))


@jit
def _wholly_within(
    lo_x: float, lo_y: float, cell: float, seg: tuple[float, float, float, float], rho2: float
) -> bool:
    """Whether the cell with lower-left corner (lo_x, lo_y) lies wholly within sqrt(rho2) of
    the segment ``seg``: its farthest corner does, the distance to a segment being convex."""
    ax, ay, bx, by = seg
    far = 0.0
    for qx in (lo_x, lo_x + cell):
        for qy in (lo_y, lo_y + cell):
            far = max(far, segment_gap2(qx, qy, ax, ay, bx, by))
    return far <= rho2


@jit
def _close_near(
    free: np.ndarray,
    x0: float,
    y0: float,
    cell: float,
    seg: tuple[float, float, float, float],
    rho: float,
) -> None:
    """Close every cell of ``free`` that lies wholly within ``rho`` of the segment ``seg`` =
    (ax, ay, bx, by)."""
    ax, ay, bx, by = seg
    height, width = free.shape
    c0 = max(math.floor((min(ax, bx) - rho - x0) / cell), 0)
    c1 = min(math.floor((max(ax, bx) + rho - x0) / cell), width - 1)
    r0 = max(math.floor((min(ay, by) - rho - y0) / cell), 0)
    r1 = min(math.floor((max(ay, by) + rho - y0) / cell), height - 1)
    rho2 = rho * rho
    for r in range(r0, r1 + 1):
        for c in range(c0, c1 + 1):
            if free[r, c] and _wholly_within(x0 + c * cell, y0 + r * cell, cell, seg, rho2):
                free[r, c] = False


@jit
def _close_along(
    free: np.ndarray,
    x0: float,
    y0: float,
    cell: float,
    seg: tuple[float, float, float, float],
    rho: float,
) -> None:
    """Close the cells of ``free`` that the segment ``seg`` passes through (sampled every
    half cell: a chain of side- or corner-adjacent cells) and that lie wholly within
    ``rho`` of it: across a gap, that chain is what shuts it; the rest of the band is
    cells beside it, which the discs of its ends mostly close anyway."""
    ax, ay, bx, by = seg
    height, width = free.shape
    n = math.ceil(2.0 * math.hypot(bx - ax, by - ay) / cell) + 1
    rho2 = rho * rho
    for i in range(n + 1):
        t = i / n
        c = math.floor((ax + t * (bx - ax) - x0) / cell)
        r = math.floor((ay + t * (by - ay) - y0) / cell)
        if 0 <= r < height and 0 <= c < width and free[r, c]:
            if _wholly_within(x0 + c * cell, y0 + r * cell, cell, seg, rho2):
                free[r, c] = False


@jit
def _obstacle_points(
    evidence: np.ndarray, points: np.ndarray, whole: bool, x0: float, y0: float, cell: float
) -> np.ndarray:
    """The remembered obstacle points, (k, 2): each occupied cell's hit point and, when
    ``whole`` (occupied cells are obstacles in full), its four corners."""
    height, width = evidence.shape
    per = 5 if whole else 1
    out = np.empty((height * width * per, 2))
    n = 0
    for r in range(height):
        for c in range(width):
            if evidence[r, c] <= 0:
                continue
            out[n, 0], out[n, 1] = points[r, c, 0], points[r, c, 1]
            n += 1
            if whole:
                for i in range(2):
                    for j in range(2):
                        out[n, 0], out[n, 1] = x0 + (c + j) * cell, y0 + (r + i) * cell
                        n += 1
    return out[:n]


@jit
def open_cells(
    evidence: np.ndarray,
    points: np.ndarray,
    whole: bool,
    origin: np.ndarray,
    cell: float,
    bounds: np.ndarray,
    radius: float,
    refine: int,
    extra: np.ndarray,
) -> np.ndarray:
    """The cells (height·refine, width·refine) of the memory grid, each memory cell split
    ``refine`` times each way, that are not surely blocked for a disc of ``radius`` among
    the remembered obstacles (``whole``: occupied memory cells are obstacles in full, else
    their hit points), the static points ``extra`` (k, 2) and the arena's ``bounds`` (xmin,
    ymin, xmax, ymax).

    A cell is closed when it lies wholly within ``radius`` of an obstacle point or of the
    bounds, or wholly within ``sqrt(radius² - L²/4)`` of a segment of length ``L < 2·radius``
    between two obstacle points (or a point and its foot on the bounds) and on it: every
    point that close to such a segment is within ``radius`` of one of its ends, so the robot
    cannot pass between two obstacles closer than its diameter even where no single disc
    covers a cell.
    That band is thin for a gap just under the diameter: only cells smaller than it close
    the gap (:data:`SUB_CELLS`)."""
    x0, y0 = origin[0], origin[1]
    height, width = evidence.shape[0] * refine, evidence.shape[1] * refine
    sub = cell / refine
    free = np.ones((height, width), dtype=np.bool_)
    for r in range(height):
        for c in range(width):
            lo_x, lo_y = x0 + c * sub, y0 + r * sub
            if (
                lo_x + sub <= bounds[0] + radius
                or lo_x >= bounds[2] - radius
                or lo_y + sub <= bounds[1] + radius
                or lo_y >= bounds[3] - radius
            ):
                free[r, c] = False
            elif whole and evidence[r // refine, c // refine] > 0:
                free[r, c] = False
    pts = np.concatenate((_obstacle_points(evidence, points, whole, x0, y0, cell), extra))
    order = np.argsort(pts[:, 0])  # pairs closer than 2 r are near in x: a sweep finds them
    span = 2.0 * radius
    r2 = radius * radius
    for i in range(order.shape[0]):
        ax, ay = pts[order[i], 0], pts[order[i], 1]
        _close_near(free, x0, y0, sub, (ax, ay, ax, ay), radius)
        feet = (
            (bounds[0], ay),
            (bounds[2], ay),
            (ax, bounds[1]),
            (ax, bounds[3]),
        )
        for fx, fy in feet:
            gap2 = (fx - ax) ** 2 + (fy - ay) ** 2
            if gap2 < span * span:
                _close_near(free, x0, y0, sub, (ax, ay, fx, fy), math.sqrt(r2 - gap2 / 4))
        for j in range(i + 1, order.shape[0]):
            bx, by = pts[order[j], 0], pts[order[j], 1]
            if bx - ax >= span:
                break
            gap2 = (bx - ax) ** 2 + (by - ay) ** 2
            if gap2 < span * span:
                _close_along(free, x0, y0, sub, (ax, ay, bx, by), math.sqrt(r2 - gap2 / 4))
    return free


def reaches(free: np.ndarray, start: int, goals: np.ndarray) -> bool:
    """Whether the 4-connected region of ``free`` holding cell ``start`` (row-major) holds
    one of the cells ``goals`` (``scipy.ndimage.label``'s default structure is the cross)."""
    labels, _ = ndimage.label(free)
    flat = labels.reshape(-1)
    if flat[start] == 0:
        return True  # the robot's own cell closed: the proof does not apply (cannot happen)
    return bool(np.any(flat[np.asarray(goals, dtype=np.intp)] == flat[start]))


def relaxed_free(
    memory: OccupancyMemory,
    bounds: tuple[float, float, float, float],
    radius: float,
    slack: float = 0.0,
    whole_cells: bool = False,
    extra: np.ndarray | None = None,
    refine: bool = True,
) -> np.ndarray | None:
    """The relaxed problem's open cells (:func:`open_cells`) for a robot of ``radius`` in
    ``memory`` and the static points ``extra`` besides (the current scan's static hits: the
    memory keeps one point per cell, and the scan's denser hits close a gap between two
    corners that the memory's points leave open), ``slack`` taken off the radius for sensor
    noise; ``whole_cells`` says an
    occupied cell of the memory is an occupied map cell in full: true only for a memory
    aligned cell for cell with a grid map whose obstacles are its cells alone, sensed
    without noise (a hit point moved by noise, or one on a small shape, does not fill its
    cell). The cells are the memory's split :func:`refinement` times each way with
    ``refine`` (not when occupied cells are whole obstacles: no gap between them is a
    fraction of a cell).
    None when the slack leaves no radius (nothing can be proved)."""
    effective = radius - slack
    if effective <= 0:
        return None
    whole = whole_cells and abs(memory.cell - memory.map_cell) < 1e-12 * memory.cell
    return open_cells(
        memory.evidence,
        memory.points,
        whole,
        memory.origin,
        memory.cell,
        np.asarray(bounds, dtype=float),
        effective,
        refinement(memory, effective) if refine and not whole else 1,
        _NO_POINTS if extra is None else np.ascontiguousarray(extra, dtype=float).reshape(-1, 2),
    )


def refinement(memory: OccupancyMemory, radius: float) -> int:
    """How many times each way the relaxed problem splits a memory cell: into parts of at
    most ``radius / SUB_CELLS``, at most 4 and within :data:`MAX_RELAXED_CELLS`."""
    wanted = math.ceil(SUB_CELLS * memory.cell / radius - 1e-9)
    room = math.isqrt(MAX_RELAXED_CELLS // max(memory.height * memory.width, 1))
    return max(1, min(wanted, 4, room))


def cell_index(free: np.ndarray, memory: OccupancyMemory, point: np.ndarray) -> int:
    """The row-major index of the relaxed cell of ``free`` holding ``point`` (clipped to the
    grid, as the memory's own cells are)."""
    refine = free.shape[1] // memory.width
    sub = memory.cell / refine
    col = min(max(int((point[0] - memory.origin[0]) // sub), 0), free.shape[1] - 1)
    row = min(max(int((point[1] - memory.origin[1]) // sub), 0), free.shape[0] - 1)
    return row * free.shape[1] + col


def cell_centres(free: np.ndarray, memory: OccupancyMemory, cells: np.ndarray) -> np.ndarray:
    """The centres (k, 2) of the relaxed cells ``cells`` (row-major) of ``free``."""
    sub = memory.cell / (free.shape[1] // memory.width)
    rows, cols = np.divmod(np.asarray(cells), free.shape[1])
    return np.column_stack(
        [memory.origin[0] + (cols + 0.5) * sub, memory.origin[1] + (rows + 0.5) * sub]
    )


def target_cells(
    free: np.ndarray, memory: OccupancyMemory, goal: np.ndarray, tolerance: float
) -> np.ndarray:
    """The relaxed cells of ``free`` (row-major) that meet the target disc: those whose
    nearest point is within ``tolerance`` of ``goal``."""
    half = 0.5 * memory.cell / (free.shape[1] // memory.width)
    centres = cell_centres(free, memory, np.arange(free.size))
    gap = np.maximum(np.abs(centres - np.asarray(goal, dtype=float)) - half, 0.0)
    return np.flatnonzero((gap**2).sum(axis=-1) <= tolerance**2)


def proves_unreachable(
    memory: OccupancyMemory,
    bounds: tuple[float, float, float, float],
    radius: float,
    position: np.ndarray,
    goal: np.ndarray,
    tolerance: float,
    slack: float = 0.0,
    whole_cells: bool = False,
) -> bool:
    """Whether ``memory`` proves that a robot of ``radius`` at ``position`` cannot bring its
    centre within ``tolerance`` of ``goal`` (module docstring; ``slack`` and ``whole_cells``
    as in :func:`relaxed_free`). False means "not proven", never "reachable"."""
    free = relaxed_free(memory, bounds, radius, slack, whole_cells)
    return free is not None and closes(
        free, memory, position, target_cells(free, memory, goal, tolerance)
    )


def closes(
    free: np.ndarray, memory: OccupancyMemory, position: np.ndarray, goals: np.ndarray
) -> bool:
    """Whether the open cells ``free`` of ``memory`` keep every target cell ``goals`` out of
    the region of the robot's cell at ``position`` (none: the target lies off the grid,
    nothing to prove)."""
    if goals.size == 0:
        return False
    return not reaches(free, cell_index(free, memory, position), goals)


# How often (s of simulated time) a planner tries the proof at most (a pass over the grid).
PROOF_PERIOD = 1.0
# How long (s) the proof must hold, tried at least once a period, before it is claimed: the
# tracker takes a moving obstacle it first sees for a static one, until it has seen it move.
PROOF_HOLD = 2.0
# The hit points' doubt, in deviations of the lidar's range noise.
NOISE_DEVIATIONS = 4.0


class Unreachability:
    """The relaxed problem a planner falls back on when its own search finds no path.

    :meth:`claim` says when it may claim the target unreachable: its memory proves it
    (:func:`proves_unreachable`) at every try for :data:`PROOF_HOLD` seconds, tries a
    :data:`PROOF_PERIOD` apart (the proof costs a pass over the grid), and the target is a
    fixed point (``spec.target_moves`` is false: a moving target may come out of where it
    is walled in). :meth:`detour` gives, while nothing is proved, a point to steer at on
    the shortest path through the relaxed problem's open cells: the passage that the
    planner's own, inflated memory closes but that may be open. Going there, the robot
    sees it from near, densely, and either passes it or closes it in the relaxed problem
    too; so a planner that falls back on the detour neither stops in front of a passage it
    may fit through nor wanders: it ends at the target or with the proof.
    """

    def __init__(self, spec: PlannerSpec, refine: bool = True) -> None:
        self.spec = spec
        self.refine = refine  # the finer cells (relaxed_free); off for a planner asking each period
        self.next_time = 0.0
        self.since = math.nan  # when the proof started holding
        self.last = -math.inf  # the last try
        self.whole_cells = spec.cells_only and spec.sensor_noise_std == 0
        self._free: np.ndarray | None = None  # the relaxed open cells of the last try
        self._goals = np.empty(0, dtype=np.intp)  # its target cells, and the target's own
        self._goal_cell = -1
        self._field: tuple[np.ndarray, np.ndarray] | None = None  # its route's pred, dist
        self._grid: np.ndarray | None = None  # the closed cells, padded by one, as counts
        self._kept = _NO_POINTS  # the static hits of earlier tries (_remember), and their keys
        self._kept_keys = np.empty(0, dtype=np.int64)

    def _remember(self, memory: OccupancyMemory, seen: np.ndarray) -> np.ndarray:
        """Add the current scan's static hits ``seen`` to the ones kept from earlier tries,
        one per relaxed cell (the latest); drop those whose memory cell is no longer occupied;
        return them all, (k, 2).

        The memory keeps one point per cell, and which corner of a gap it keeps changes from
        scan to scan: with the current scan's hits alone a gap just under the robot's width
        opened and closed as the robot moved, and its route turned back and forth."""
        seen = np.ascontiguousarray(seen, dtype=float).reshape(-1, 2)
        part = memory.cell / (refinement(memory, self.spec.radius) if self.refine else 1)
        ij = np.floor((seen - memory.origin) / part).astype(np.int64)
        keys = np.concatenate((ij[:, 1] * (1 << 31) + ij[:, 0], self._kept_keys))
        points = np.concatenate((seen, self._kept))
        keys, first = np.unique(keys, return_index=True)  # this scan's hit first, so kept
        points = points[first]
        row, col = memory.cells(points)
        occupied = memory.evidence[row, col] > 0
        self._kept_keys, self._kept = keys[occupied], points[occupied]
        return self._kept

    def _try(
        self, memory: OccupancyMemory, position: np.ndarray, goal: np.ndarray, seen: np.ndarray
    ) -> bool:
        """The relaxed problem now, with the static hits ``seen`` of the current scan and
        those kept from earlier tries (:meth:`_remember`): refresh its open cells; whether
        they prove ``goal`` unreachable from ``position``."""
        spec = self.spec
        free = relaxed_free(
            memory,
            spec.bounds,
            spec.radius,
            slack=NOISE_DEVIATIONS * spec.sensor_noise_std,
            whole_cells=self.whole_cells,
            extra=self._remember(memory, seen),
            refine=self.refine,
        )
        self._free, self._field = free, None
        if free is None:
            return False
        self._goals = target_cells(free, memory, goal, spec.goal_tolerance)
        self._goal_cell = cell_index(free, memory, goal)
        return closes(free, memory, position, self._goals)

    def claim(
        self,
        memory: OccupancyMemory,
        position: np.ndarray,
        goal: np.ndarray,
        time: float,
        seen: np.ndarray = _NO_POINTS,
    ) -> bool:
        """Whether ``memory`` (and the current scan's static hits ``seen``) has proved
        ``goal`` unreachable from where the robot was, at every try since at least
        :data:`PROOF_HOLD` seconds before ``time``. A planner with a path search of its own
        asks when that search finds no path, one without asks every step; either way the
        proof runs at most once a period."""
        spec = self.spec
        if spec.target_moves or time < self.next_time:
            return False
        self.next_time = time + PROOF_PERIOD
        holds = self._try(memory, position, goal, seen)
        if not holds:
            self.since = math.nan
        elif math.isnan(self.since) or time - self.last > PROOF_PERIOD + spec.dt + 1e-9:
            self.since = time  # holds, and did not at the last try or that was too long ago
        self.last = time
        return holds and time - self.since >= PROOF_HOLD - 1e-9

    def detour(
        self, memory: OccupancyMemory, position: np.ndarray, goal: np.ndarray
    ) -> tuple[np.ndarray, float] | None:
        """The point to steer at on the shortest 8-connected path (no corner cutting)
        through the relaxed problem's open cells of the last :meth:`claim`, towards its
        target, and the point's cost-to-go (in cells, as the planners' own); None when there
        is none (no try yet, a moving target, or the robot's cell cannot reach the target in
        it). The target's cells count as open: the robot only has to enter the target disc.
        A moving target gets no route (nothing is tried for it; it may leave the place the
        inflated memory closes, and the planners then steer straight at it as before)."""
        free = self._free
        if free is None:
            return None
        height, width = free.shape
        goal_flat = self._goal_cell
        if self._field is None:
            closed = (~free).astype(np.int32)
            closed.reshape(-1)[self._goals] = 0
            grid = np.pad(closed, 1, constant_values=1)
            dist, pred = whole_search(grid, 1, height, width, goal_flat)
            self._grid = grid
            self._field = (pred, dist)
        pred, dist = self._field
        entry = cell_index(free, memory, position)
        if not math.isfinite(dist[entry]):
            return None
        refine = width // memory.width
        sub = memory.cell / refine
        lookahead = max(2 * self.spec.radius, 5 * self.spec.max_speed * self.spec.dt)
        cells = np.empty(max(2, math.ceil(2 * lookahead / sub)) + 1, dtype=np.intp)
        path = cells[: chain(pred, entry, cells)]
        point = np.empty(2)
        k = sighted_carrot(
            path, position, goal, goal_flat, memory.origin, sub, self._grid, 1, point
        )
        if k < 0:
            k = min(1, path.shape[0] - 1)
            point = cell_centres(free, memory, path[k : k + 1])[0]
        return point, float(dist[path[k]]) / refine
