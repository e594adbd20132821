"""D* Lite (Koenig & Likhachev 2002) on the memory grid, followed under the robot's limits.

**The search** (:class:`DStarLite`) is the optimised D* Lite of Koenig & Likhachev, "D* Lite"
(AAAI 2002), Figure 4, on the 8-connected grid of an
:class:`~wolfnav.sensing.memory.OccupancyMemory`: a cell is blocked when a sensed hit lies
within the robot's inflation radius (``radius + margin``), unseen cells are free (the
free-space assumption), moves cost 1 or sqrt(2) cells and a diagonal move may not cut a
blocked corner (the cost-to-go's eight moves, :mod:`wolfnav.planners.field_kernel`). It searches
from the goal towards the robot with the octile heuristic and the key modifier ``km``:

- ``CalculateKey(s) = [min(g, rhs) + h(s_start, s) + km; min(g, rhs)]``;
- when cells change blocked status, every directed edge whose cost changed is handled as in
  Fig. 4's main loop (``c_old > c_new``: ``rhs(u) = min(rhs(u), c + g(v))``; otherwise, if
  ``rhs(u)`` came through that edge, it is recomputed from ``u``'s successors), after
  ``km += h(s_last, s_start)``; then ``ComputeShortestPath`` repairs only what changed.
  Nothing is ever replanned from scratch while the goal stays in its cell.

The priority queue is a binary heap with lazy deletion (an entry is live while it matches
the vertex's current key); the search runs as compiled loops over arrays
(:mod:`wolfnav.planners.dstar_kernel`). The search is restarted only
when the goal moves to another cell (D* Lite assumes a fixed goal) and is not run at all
while the goal is in plain sight.

**The robot** (:class:`DStarLitePlanner`) walks the grid path from its cell for up to one
sensor range, steers at the farthest path point it can see in a straight line through
unblocked cells (``memory.segments_clear``) and drives there with the baselines' safety
layer (:meth:`~wolfnav.planners.sensed.SensedObstacles.steer`): turn first, speed scaled by
alignment, never a step that brings the disc closer than ``radius + margin / 2`` to a
sensed point. When the robot's cell itself is blocked (a wall seen late) the search starts
from the nearest unblocked cell it can drive to straight, not one beyond the wall.
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np

from wolfnav.planners import dstar_kernel as dk
from wolfnav.planners.base import Action, Observation, Planner, PlannerSpec
from wolfnav.planners.params import optional_non_negative, optional_positive
from wolfnav.planners.sensed import SensedObstacles, open_from, passage_margin, sensing_params

__all__ = ["DStarLite", "DStarLitePlanner"]

INF = math.inf
# Edge costs in micro-cells, as integers: keys are then exact, and the ties of D* Lite's
# termination test (``TopKey() < CalculateKey(s_start)``) are not broken by the rounding
# of ``km`` sums. The diagonal is sqrt(2) to within 0.4 ppm.
UNIT = 1_000_000
DIAGONAL = round(math.sqrt(2.0) * UNIT)
_OFFSETS = (
    (0, 1, UNIT),
    (0, -1, UNIT),
    (1, 0, UNIT),
    (-1, 0, UNIT),
    (1, 1, DIAGONAL),
    (1, -1, DIAGONAL),
    (-1, 1, DIAGONAL),
    (-1, -1, DIAGONAL),
)


class DStarLite:
    """Optimised D* Lite (Koenig & Likhachev 2002, Fig. 4) on an 8-connected grid.

    ``blocked`` is a (height, width) boolean grid; ``start`` and ``goal`` are row-major
    cell indices. The goal cell is never treated as blocked. Costs are reported in cells;
    inside they are integers (``UNIT`` per cell). The grid gets a one-cell blocked
    border, so neighbours need no bounds test. The state lives in arrays (``g``, ``rhs``,
    each cell's queued key, a binary heap of ``(k1, k2, cell)`` entries with lazy deletion)
    and the loops are compiled (:mod:`wolfnav.planners.dstar_kernel`).
    """

    def __init__(self, blocked: np.ndarray, start: int, goal: int) -> None:
        self.height, self.width = blocked.shape
        wide = self.width + 2
        self._wide = wide
        self._goal = self._pad(int(goal))
        self._start = self._pad(int(start))
        self._last = self._start
        self.km = 0
        # (offset, side a, side b): a move is allowed when both ends and, for a diagonal,
        # both cells beside it are free.
        self._moves = np.array(
            [
                (dr * wide + dc, dc if dr and dc else 0, dr * wide if dr and dc else 0)
                for dr, dc, _ in _OFFSETS
            ],
            dtype=np.int64,
        )
        self._costs = np.array([cost for _, _, cost in _OFFSETS], dtype=float)
        self.expansions = 0
        padded = np.ones((self.height + 2, wide), dtype=np.uint8)
        padded[1:-1, 1:-1] = np.asarray(blocked, dtype=bool)
        padded.ravel()[self._goal] = 0
        self._blocked = padded.ravel()
        n = self._blocked.shape[0]
        self._g = np.full(n, INF)
        self._rhs = np.full(n, INF)
        self._rhs[self._goal] = 0.0
        self._key1 = np.zeros(n)
        self._key2 = np.zeros(n)
        self._queued = np.zeros(n, dtype=np.uint8)
        self._hk1, self._hk2 = np.empty(1024), np.empty(1024)
        self._hu = np.empty(1024, dtype=np.int64)
        self._state = np.zeros(8, dtype=np.int64)
        self._state[dk.GOAL] = self._goal
        self._state[dk.WIDE] = wide
        self._sync_start()
        h = self._h(self._goal)
        self._key1[self._goal] = h
        self._queued[self._goal] = 1
        self._state[dk.QUEUED] = 1
        self._hk1[0], self._hk2[0], self._hu[0] = h, 0.0, self._goal
        self._state[dk.SIZE] = 1

    def _pad(self, cell: int) -> int:
        r, c = divmod(cell, self.width)
        return (r + 1) * self._wide + c + 1

    def _unpad(self, cell: int) -> int:
        r, c = divmod(cell, self._wide)
        return (r - 1) * self.width + c - 1

    @property
    def start(self) -> int:
        """The search's start cell (row-major, unpadded)."""
        return self._unpad(self._start)

    @property
    def goal(self) -> int:
        """The goal cell (row-major, unpadded)."""
        return self._unpad(self._goal)

    def _h(self, s: int) -> float:
        """Octile distance from the start to padded cell ``s`` (consistent for these costs)."""
        r, c = divmod(s, self._wide)
        sr, sc = divmod(self._start, self._wide)
        dr, dc = abs(r - sr), abs(c - sc)
        if dr < dc:
            dr, dc = dc, dr
        return float((DIAGONAL - UNIT) * dc + UNIT * dr)

    def _sync_start(self) -> None:
        self._state[dk.START] = self._start
        self._state[dk.START_ROW], self._state[dk.START_COL] = divmod(self._start, self._wide)

    def _room(self, pushes: int) -> None:
        """Heap arrays with room for ``pushes`` more entries."""
        size = int(self._state[dk.SIZE])
        if size + pushes <= self._hu.shape[0]:
            return
        grown = max(2 * self._hu.shape[0], size + pushes)
        for name in ("_hk1", "_hk2", "_hu"):
            old = getattr(self, name)
            new = np.empty(grown, dtype=old.dtype)
            new[:size] = old[:size]
            setattr(self, name, new)

    def _queue(self) -> tuple:
        """The search's state as the compiled loops take it (after the grid and the moves)."""
        return (
            self._g,
            self._rhs,
            self._key1,
            self._key2,
            self._queued,
            self._hk1,
            self._hk2,
            self._hu,
            self._state,
            float(self.km),
        )

    def neighbours(self, u: int) -> list[tuple[int, float]]:
        """Neighbours of cell ``u`` inside the grid with edge costs in cells (row-major)."""
        p = self._pad(int(u))
        b = self._blocked
        out = []
        for (off, sa, sb), cost in zip(self._moves.tolist(), self._costs.tolist(), strict=True):
            v = p + off
            r, c = divmod(v, self._wide)
            if 0 < r <= self.height and 0 < c <= self.width:
                closed = b[p] or b[v] or b[p + sa] or b[p + sb]
                out.append((self._unpad(v), INF if closed else cost / UNIT))
        return out

    def compute_shortest_path(self) -> None:
        """Fig. 4's ComputeShortestPath: expand until the start is locally consistent."""
        while dk.search(self._blocked, self._moves, self._costs, *self._queue()):
            self._room(dk.PUSHES_PER_EXPANSION)
        self.expansions = int(self._state[dk.EXPANSIONS])
        queued = int(self._state[dk.QUEUED])
        if self._state[dk.SIZE] > 4 * queued + 1024:  # drop the stale entries
            cells = np.flatnonzero(self._queued)
            k1, k2 = self._key1[cells], self._key2[cells]
            order = np.lexsort((cells, k2, k1))  # a sorted array is a heap
            self._hk1[:queued], self._hk2[:queued] = k1[order], k2[order]
            self._hu[:queued] = cells[order]
            self._state[dk.SIZE] = queued

    def move_start(self, start: int) -> None:
        """The robot is now at ``start``: ``km += h(s_last, s_start)`` (Fig. 4)."""
        start = self._pad(int(start))
        if start != self._start:
            self._start = start
            self.km += self._h(self._last)
            self._last = start
            self._sync_start()

    def update_cells(self, cells: np.ndarray, blocked: np.ndarray) -> int:
        """Set the blocked status of ``cells`` (flat indices) to ``blocked`` (bools).

        Every directed edge whose cost changes is handled as in Fig. 4 (the optimised
        version); returns how many edges changed. Call :meth:`move_start` first.
        """
        rows, cols = np.divmod(np.asarray(cells, dtype=np.int64), self.width)
        padded = (rows + 1) * self._wide + cols + 1
        self._room(72 * padded.shape[0])
        values = np.asarray(blocked, dtype=bool)
        grid = (self._blocked, padded, values, self.height, self.width, self._moves, self._costs)
        return int(dk.update_cells(*grid, *self._queue()))

    def path(self, limit: int) -> list[int]:
        """Up to ``limit`` cells from the start, each the successor minimising ``c + g``."""
        chain = dk.path(self._blocked, self._moves, self._costs, self._g, self._state, limit)
        rows, cols = np.divmod(chain, self._wide)
        return ((rows - 1) * self.width + cols - 1).tolist()

    def cost_to_goal(self) -> float:
        """``rhs(s_start)`` in cells; ``inf`` means no known path (Fig. 4's Main)."""
        return float(self._rhs[self._start]) / UNIT


class DStarLitePlanner(Planner):
    """D* Lite on the memory grid with path following (module docstring).

    Parameters
    ----------
    safety_margin:
        Clearance (m) beyond the radius: the inflation of the blocked grid is
        ``radius + safety_margin`` and the safety layer keeps it;
        default 0.1 x radius + 0.05 x unit (1 m; on a map, its resolution).
    cell_size:
        Memory cell (m); default as the swarm planner (half the radius, at most 40 000 cells).
    lookahead:
        How far (m) along the path the carrot is searched; default the sensor range.
    """

    def __init__(
        self,
        *,
        safety_margin: float | None = None,
        cell_size: float | None = None,
        lookahead: float | None = None,
    ) -> None:
        self.safety_margin = optional_non_negative("safety_margin", safety_margin)
        self.cell_size = optional_positive("cell_size", cell_size)
        self.lookahead = optional_positive("lookahead", lookahead)
        self.name = "dstar-lite"

    def reset(self, spec: PlannerSpec, rng: np.random.Generator) -> None:
        """Start an episode: empty memory, no search yet."""
        self.spec = spec
        self.rng = rng
        used = self._resolve(spec)
        self.sensing = SensedObstacles(
            spec, used["safety_margin"], used["cell_size"], fine_proof=True
        )
        self.memory = self.sensing.memory
        mem = self.memory
        self._known = np.zeros(mem.height * mem.width, dtype=bool)
        self._stamps = mem.stamps
        self._blocker = -1
        self._path_cells = max(2, math.ceil(used["lookahead"] / mem.cell))
        self._reach = self.sensing.lookahead + self.sensing.limit
        self._passage_margin = passage_margin(spec, self.sensing.margin)
        self.search: DStarLite | None = None
        self.searches = 0
        self.last_carrot: np.ndarray | None = None
        self.last_path = np.empty((0, 2))

    def _resolve(self, spec: PlannerSpec) -> dict[str, Any]:
        """The carrot's look-ahead, the margin and the memory cell under ``spec``."""
        return {
            **sensing_params(spec, self.safety_margin, self.cell_size),
            "lookahead": self.lookahead or spec.sensor_range,
        }

    def sensed_points(self) -> np.ndarray:
        """Every obstacle point in the memory, (k, 2)."""
        return self.memory.occupied_points()

    def _entry(self, position: np.ndarray) -> int:
        """The robot's cell, or the nearest unblocked cell around it that the robot can drive
        to straight keeping its radius and passage margin clear
        (:func:`~wolfnav.planners.sensed.open_from`); -1 if none."""
        mem = self.memory
        cell = self.memory.flat_of(position)
        if not mem.cell_blocked(cell):
            return cell
        row, col = divmod(cell, mem.width)
        reach = max(2, math.ceil(mem.inflation / mem.cell) + 2)
        r0, r1 = max(0, row - reach), min(mem.height, row + reach + 1)
        c0, c1 = max(0, col - reach), min(mem.width, col + reach + 1)
        window = mem.blocked[r0:r1, c0:c1]
        rr, cc = np.nonzero(~window)
        if rr.size == 0:
            return -1
        centres = mem.centers(rr + r0, cc + c0)
        gap = np.linalg.norm(centres - position, axis=1)
        clearance = self.spec.radius + self._passage_margin
        gap[~open_from(mem, position, centres, clearance)] = math.inf
        k = int(np.argmin(gap))
        if not math.isfinite(gap[k]):
            return -1
        return int((rr[k] + r0) * mem.width + cc[k] + c0)

    def _carrot(self, p: np.ndarray, goal: np.ndarray) -> np.ndarray | None:
        """Bring the search up to date and return the point to steer at (None: no path)."""
        mem = self.memory
        goal_cell = self.memory.flat_of(goal)
        start = self._entry(p)
        if start < 0:
            return None
        search = self.search
        if search is None or search.goal != goal_cell:
            blocked = mem.blocked
            search = DStarLite(blocked, start, goal_cell)
            self.search = search
            self.searches += 1
            self._known = blocked.ravel()
            self._stamps = mem.stamps
        else:
            search.move_start(start)
            if mem.stamps != self._stamps:  # the blocked grid changed since it was read
                blocked = mem.blocked.ravel()
                diff = np.flatnonzero(blocked != self._known)
                if diff.size:
                    search.update_cells(diff, blocked[diff])
                    self._known = blocked
                self._stamps = mem.stamps
        search.compute_shortest_path()
        if not math.isfinite(search.cost_to_goal()):
            return None
        chain = np.asarray(search.path(self._path_cells))
        centres = mem.centers(*np.divmod(chain, mem.width))
        if chain[-1] == goal_cell:
            centres[-1] = goal
        self.last_path = centres
        visible = mem.segments_clear(p, centres)
        k = int(np.flatnonzero(visible)[-1]) if visible.any() else min(1, chain.size - 1)
        return centres[k]

    def act(self, obs: Observation) -> Action:
        """Sense, repair the search, steer at the carrot."""
        pose = np.asarray(obs.pose, dtype=float)
        p = pose[:2]
        goal = np.asarray(obs.goal, dtype=float)
        self.sensing.update(obs, self._reach)
        self._blocker = self.memory.sight_blocker(p, goal, self._blocker)
        if self._blocker < 0:
            carrot = goal
        else:
            carrot = self._carrot(p, goal)
        self.last_carrot = carrot
        # Inside the inflated obstacles (its way out of a blocked cell, or the relaxed route)
        # the robot keeps the passage's margin: it is closer than the whole margin already.
        inside = self.memory.cell_blocked(self.memory.flat_of(p))
        margin = self._passage_margin if inside else None
        if carrot is None:  # no path in the inflated memory: the proof, or the relaxed route
            if self.sensing.unreachable(obs):
                return Action(0.0, 0.0, unreachable=True)
            route = self.sensing.verdict.detour(self.memory, p, goal)
            if route is None:
                return Action(0.0, 0.0)
            carrot, margin = route[0], self._passage_margin
            self.last_carrot = carrot
        desired = math.atan2(carrot[1] - p[1], carrot[0] - p[0])
        reach = math.hypot(carrot[0] - p[0], carrot[1] - p[1])
        return self.sensing.steer(pose, desired, margin=margin, reach=reach)
