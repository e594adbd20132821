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


@jit
def _segment_gap2(qx: float, qy: float, ax: float, ay: float, bx: float, by: float) -> float:
    """Squared distance from the point (qx, qy) to the segment from (ax, ay) to (bx, by)."""
    dx, dy = bx - ax, by - ay
    length2 = dx * dx + dy * dy
    t = 0.0
    if length2 > 0:
        t = min(max(((qx - ax) * dx + (qy - ay) * dy) / length2, 0.0), 1.0)
    ex, ey = qx - ax - t * dx, qy - ay - t * dy
    return ex * ex + ey * ey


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
    (ax, ay, bx, by): its farthest corner does, the distance to a segment being convex."""
    ax, ay, bx, by = seg
    height, width = free.shape
    c0 = max(math.floor((min(ax, bx) - rho - x0) / cell), 0)
    c1 = min(math.floor((max(ax, bx) + rho - x0) / cell), width - 1)
    r0 = max(math.floor((min(ay, by) - rho - y0) / cell), 0)
    r1 = min(math.floor((max(ay, by) + rho - y0) / cell), height - 1)
    rho2 = rho * rho
    for r in range(r0, r1 + 1):
        for c in range(c0, c1 + 1):
            if not free[r, c]:
                continue
            lo_x, lo_y = x0 + c * cell, y0 + r * cell
            far = 0.0
            for qx in (lo_x, lo_x + cell):
                for qy in (lo_y, lo_y + cell):
                    far = max(far, _segment_gap2(qx, qy, ax, ay, bx, by))
            if far <= rho2:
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
) -> np.ndarray:
    """The cells (height, width) of the memory grid that are not surely blocked for a disc of
    ``radius`` among the remembered obstacles (``whole``: occupied cells are obstacles in
    full, else their hit points) and the arena's ``bounds`` (xmin, ymin, xmax, ymax).

    A cell is closed when it lies wholly within ``radius`` of an obstacle point or of the
    bounds, or wholly within ``sqrt(radius² - L²/4)`` of a segment of length ``L < 2·radius``
    between two obstacle points (or a point and its foot on the bounds): every point that
    close to such a segment is within ``radius`` of one of its ends, so the robot cannot pass
    between two obstacles closer than its diameter even where no single disc covers a cell."""
    height, width = evidence.shape
    x0, y0 = origin[0], origin[1]
    free = np.ones((height, width), dtype=np.bool_)
    for r in range(height):
        for c in range(width):
            lo_x, lo_y = x0 + c * cell, y0 + r * cell
            if (
                lo_x + cell <= bounds[0] + radius
                or lo_x >= bounds[2] - radius
                or lo_y + cell <= bounds[1] + radius
                or lo_y >= bounds[3] - radius
            ):
                free[r, c] = False
            elif whole and evidence[r, c] > 0:
                free[r, c] = False
    pts = _obstacle_points(evidence, points, whole, x0, y0, cell)
    order = np.argsort(pts[:, 0])  # pairs closer than 2 r are near in x: a sweep finds them
    span = 2.0 * radius
    r2 = radius * radius
    for i in range(order.shape[0]):
        ax, ay = pts[order[i], 0], pts[order[i], 1]
        _close_near(free, x0, y0, cell, (ax, ay, ax, ay), radius)
        feet = (
            (bounds[0], ay),
            (bounds[2], ay),
            (ax, bounds[1]),
            (ax, bounds[3]),
        )
        for fx, fy in feet:
            gap2 = (fx - ax) ** 2 + (fy - ay) ** 2
            if gap2 < span * span:
                _close_near(free, x0, y0, cell, (ax, ay, fx, fy), math.sqrt(r2 - gap2 / 4))
        for j in range(i + 1, order.shape[0]):
            bx, by = pts[order[j], 0], pts[order[j], 1]
            if bx - ax >= span:
                break
            gap2 = (bx - ax) ** 2 + (by - ay) ** 2
            if gap2 < span * span:
                _close_near(free, x0, y0, cell, (ax, ay, bx, by), math.sqrt(r2 - gap2 / 4))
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
) -> np.ndarray | None:
    """The relaxed problem's open cells (:func:`open_cells`) for a robot of ``radius`` in
    ``memory``, ``slack`` taken off the radius for sensor noise; ``whole_cells`` says an
    occupied cell of the memory is an occupied map cell in full: true only for a memory
    aligned cell for cell with a grid map whose obstacles are its cells alone, sensed
    without noise (a hit point moved by noise, or one on a small shape, does not fill its
    cell). None when the slack leaves no radius (nothing can be proved)."""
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
    )


def target_cells(memory: OccupancyMemory, goal: np.ndarray, tolerance: float) -> np.ndarray:
    """The memory cells (row-major) that meet the target disc: those whose nearest point
    is within ``tolerance`` of ``goal``."""
    centres = memory.centers(*np.indices((memory.height, memory.width)))
    half = memory.cell / 2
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
        free, memory, position, target_cells(memory, goal, tolerance)
    )


def closes(
    free: np.ndarray, memory: OccupancyMemory, position: np.ndarray, goals: np.ndarray
) -> bool:
    """Whether the open cells ``free`` of ``memory`` keep every target cell ``goals`` out of
    the region of the robot's cell at ``position`` (none: the target lies off the grid,
    nothing to prove)."""
    if goals.size == 0:
        return False
    row, col = memory.cell_of(position)
    return not reaches(free, row * memory.width + col, goals)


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

    def __init__(self, spec: PlannerSpec) -> None:
        self.spec = spec
        self.next_time = 0.0
        self.since = math.nan  # when the proof started holding
        self.last = -math.inf  # the last try
        self.whole_cells = spec.cells_only and spec.sensor_noise_std == 0
        self._free: np.ndarray | None = None  # the relaxed open cells of the last try
        self._goals = np.empty(0, dtype=np.intp)  # its target cells, and the target's own
        self._goal_cell = -1
        self._field: tuple[np.ndarray, np.ndarray] | None = None  # its route's pred, dist
        self._grid: np.ndarray | None = None  # the closed cells, padded by one, as counts

    def _try(self, memory: OccupancyMemory, position: np.ndarray, goal: np.ndarray) -> bool:
        """The relaxed problem now: refresh its open cells; whether they prove ``goal``
        unreachable from ``position``."""
        spec = self.spec
        free = relaxed_free(
            memory,
            spec.bounds,
            spec.radius,
            slack=NOISE_DEVIATIONS * spec.sensor_noise_std,
            whole_cells=self.whole_cells,
        )
        self._free, self._field = free, None
        if free is None:
            return False
        self._goals = target_cells(memory, goal, spec.goal_tolerance)
        row, col = memory.cell_of(goal)
        self._goal_cell = row * memory.width + col
        return closes(free, memory, position, self._goals)

    def claim(
        self, memory: OccupancyMemory, position: np.ndarray, goal: np.ndarray, time: float
    ) -> bool:
        """Whether ``memory`` has proved ``goal`` unreachable from where the robot was, at
        every try since at least :data:`PROOF_HOLD` seconds before ``time``. A planner with
        a path search of its own asks when that search finds no path, one without asks every
        step; either way the proof runs at most once a period."""
        spec = self.spec
        if spec.target_moves or time < self.next_time:
            return False
        self.next_time = time + PROOF_PERIOD
        holds = self._try(memory, position, goal)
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
        row, col = memory.cell_of(position)
        entry = row * width + col
        if not math.isfinite(dist[entry]):
            return None
        lookahead = max(2 * self.spec.radius, 5 * self.spec.max_speed * self.spec.dt)
        cells = np.empty(max(2, math.ceil(2 * lookahead / memory.cell)) + 1, dtype=np.intp)
        path = cells[: chain(pred, entry, cells)]
        point = np.empty(2)
        k = sighted_carrot(
            path, position, goal, goal_flat, memory.origin, memory.cell, self._grid, 1, point
        )
        if k < 0:
            k = min(1, path.shape[0] - 1)
            point = memory.centers(*np.divmod(path[k : k + 1], width))[0]
        return point, float(dist[path[k]])
