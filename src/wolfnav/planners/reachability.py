"""A proof from the robot's own memory that the target cannot be reached.

The memory assumes unseen space free, so what it remembers is a subset of the world's
obstacles, and a path that exists in the world also exists around the remembered obstacles
alone. When even that relaxed problem has no path, no path exists in the world: the robot
can stop and say the target is unreachable, sure of it, without knowing the whole map.

The relaxed problem is decided on the memory's grid, erring only towards "a path may exist":

- An obstacle is a remembered hit point (a point on a real surface; an aligned memory nudges
  it a hair inside the obstacle) or, in a memory aligned cell for cell with a grid map, the
  whole occupied cell. The robot's centre must keep ``radius`` from every obstacle.
- A cell is *surely blocked* when every point of it is within ``radius`` of one obstacle
  (the farthest corner is, since the distance to a point or to a square is convex), or within
  ``radius`` of the arena's bounds. Only such cells are closed.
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

from wolfnav._jit import jit
from wolfnav.planners.base import PlannerSpec
from wolfnav.sensing.memory import OccupancyMemory


@jit
def _far(px: float, py: float, x0: float, y0: float, x1: float, y1: float) -> float:
    """Squared distance from the point (px, py) to the farthest corner of the box
    [x0, x1] x [y0, y1]."""
    dx = max(abs(px - x0), abs(px - x1))
    dy = max(abs(py - y0), abs(py - y1))
    return dx * dx + dy * dy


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
    full, else their hit points) and the arena's ``bounds`` (xmin, ymin, xmax, ymax)."""
    height, width = evidence.shape
    x0, y0 = origin[0], origin[1]
    r2 = radius * radius
    free = np.ones((height, width), dtype=np.bool_)
    for r in range(height):
        for c in range(width):
            lo_x, lo_y = x0 + c * cell, y0 + r * cell
            hi_x, hi_y = lo_x + cell, lo_y + cell
            if (
                hi_x <= bounds[0] + radius
                or lo_x >= bounds[2] - radius
                or hi_y <= bounds[1] + radius
                or lo_y >= bounds[3] - radius
            ):
                free[r, c] = False
    reach = math.ceil(radius / cell) + 1
    for r in range(height):
        for c in range(width):
            if evidence[r, c] <= 0:
                continue
            for rr in range(max(r - reach, 0), min(r + reach + 1, height)):
                for cc in range(max(c - reach, 0), min(c + reach + 1, width)):
                    if not free[rr, cc]:
                        continue
                    lo_x, lo_y = x0 + cc * cell, y0 + rr * cell
                    hi_x, hi_y = lo_x + cell, lo_y + cell
                    if whole:
                        # The farthest point of cell (rr, cc) from the square (r, c) is a
                        # corner, at the larger gap between the two boxes on each axis.
                        ox0, oy0 = x0 + c * cell, y0 + r * cell
                        gx = max(max(ox0 - lo_x, hi_x - ox0 - cell), 0.0)
                        gy = max(max(oy0 - lo_y, hi_y - oy0 - cell), 0.0)
                        covered = gx * gx + gy * gy <= r2
                    else:
                        covered = _far(points[r, c, 0], points[r, c, 1], lo_x, lo_y, hi_x, hi_y)
                        covered = covered <= r2
                    if covered:
                        free[rr, cc] = False
    return free


@jit
def reaches(free: np.ndarray, start: int, goals: np.ndarray) -> bool:
    """Whether a 4-connected flood fill over ``free`` from cell ``start`` (row-major) reaches
    one of the cells ``goals``."""
    height, width = free.shape
    flat = free.reshape(free.size)
    target = np.zeros(flat.size, dtype=np.bool_)
    for g in goals:
        target[g] = True
    if not flat[start]:
        return True  # the robot's own cell closed: the proof does not apply (cannot happen)
    seen = np.zeros(flat.size, dtype=np.bool_)
    queue = np.empty(flat.size, dtype=np.int64)
    queue[0] = start
    seen[start] = True
    head, tail = 0, 1
    while head < tail:
        v = queue[head]
        head += 1
        if target[v]:
            return True
        r, c = v // width, v % width
        for dr, dc in ((0, 1), (0, -1), (1, 0), (-1, 0)):
            rr, cc = r + dr, c + dc
            if 0 <= rr < height and 0 <= cc < width:
                b = rr * width + cc
                if flat[b] and not seen[b]:
                    seen[b] = True
                    queue[tail] = b
                    tail += 1
    return False


def proves_unreachable(
    memory: OccupancyMemory,
    bounds: tuple[float, float, float, float],
    radius: float,
    position: np.ndarray,
    goal: np.ndarray,
    tolerance: float,
    slack: float = 0.0,
) -> bool:
    """Whether ``memory`` proves that a robot of ``radius`` at ``position`` cannot bring its
    centre within ``tolerance`` of ``goal`` (module docstring); ``slack`` is taken off the
    radius for sensor noise. False means "not proven", never "reachable"."""
    effective = radius - slack
    if effective <= 0:
        return False
    whole = memory.aligned and abs(memory.cell - memory.map_cell) < 1e-12 * memory.cell
    free = open_cells(
        memory.evidence,
        memory.points,
        whole,
        memory.origin,
        memory.cell,
        np.asarray(bounds, dtype=float),
        effective,
    )
    row, col = memory.cell_of(position)
    # The cells that meet the target disc: those whose nearest point is within tolerance.
    centres = memory.centers(*np.indices(free.shape))
    half = memory.cell / 2
    gap = np.maximum(np.abs(centres - np.asarray(goal, dtype=float)) - half, 0.0)
    goals = np.flatnonzero((gap**2).sum(axis=-1) <= tolerance**2)
    if goals.size == 0:
        return False  # the target lies off the memory's grid: nothing to prove
    return not reaches(free, row * memory.width + col, goals)


# How often (s of simulated time) a planner without a path search of its own tries the proof.
PROOF_PERIOD = 1.0
# The hit points' doubt, in deviations of the lidar's range noise.
NOISE_DEVIATIONS = 4.0


class Unreachability:
    """When a planner may claim the target unreachable: its memory proves it
    (:func:`proves_unreachable`) and the target is a fixed point (``spec.target_moves`` is
    false: a moving target may come out of where it is walled in). :meth:`due` says when a
    planner with no path search of its own should try the proof."""

    def __init__(self, spec: PlannerSpec) -> None:
        self.spec = spec
        self.next_time = 0.0

    def due(self, time: float) -> bool:
        """Whether the periodic proof is due at ``time`` (then the next one is a period on)."""
        if self.spec.target_moves or time < self.next_time:
            return False
        self.next_time = time + PROOF_PERIOD
        return True

    def proven(self, memory: OccupancyMemory, position: np.ndarray, goal: np.ndarray) -> bool:
        """Whether ``memory`` proves ``goal`` unreachable from ``position``."""
        spec = self.spec
        if spec.target_moves:
            return False
        return proves_unreachable(
            memory,
            spec.bounds,
            spec.radius,
            position,
            goal,
            spec.goal_tolerance,
            slack=NOISE_DEVIATIONS * spec.sensor_noise_std,
        )
