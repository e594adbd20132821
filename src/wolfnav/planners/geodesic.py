"""Cost-to-go over what the robot has seen: the ``geodesic`` goal term of eq (5).

The field holds, for every memory cell, the length of the shortest 8-connected path (no
corner cutting) to the goal cell through unblocked cells, unseen space assumed free. It is
computed with Dijkstra (compiled loops, :mod:`wolfnav.planners.field_kernel`, which search
only as far as the cells asked about need and go on when asked for more), and it is
*repaired lazily*: it is recomputed only when the memory change invalidates the path the
robot is following (a newly blocked cell on it), when the goal moves to another cell, or
when freed cells have accumulated. Obstacles that appear off the path cannot shorten it
and leave its values exact, so most memory changes cost nothing. A recompute for the same
goal cell *rewinds* the last search to just before it first looked at a changed cell and
goes on from there (:func:`~wolfnav.planners.field_kernel.rewind`), which gives a new
search's field for a fraction of its work.

On an *aligned* memory (a grid world, see :mod:`wolfnav.sensing.memory`) the field is kept
exact instead, and repaired *incrementally*: every newly blocked cell is remembered, and when
the followed path is hit, only the cells whose shortest path ran through a changed cell (the
subtrees of the shortest-path tree below the broken edges) are recomputed, by Dijkstra over
that region seeded from its boundary. The subtrees are found by walking down the tree over
the grid (a cell's children are among its neighbours), so a repair costs the size of its
region, not of the map. Nothing is recomputed for the whole map except when the goal changes
cell or freed cells have accumulated. This is what lets the planner run on 512 x 512 maps,
where one whole-grid Dijkstra costs about a tenth of a second. Shape worlds
keep the lazy whole-grid recompute their committed results were made with
(``docs/design-notes.md``).

The robot does not descend the octile field cell by cell (that would bend a diagonal run
into 45-degree zig-zags). It looks along its path for the farthest cell ``w`` it can see
in a straight line through unblocked cells, and the goal term becomes
``G(p') = |p' - w| + D(w)``: an any-angle estimate that is exact in open space.
"""

from __future__ import annotations

import math

import numpy as np
from scipy.sparse import csr_matrix
from scipy.sparse.csgraph import connected_components, dijkstra

from wolfnav.errors import ParameterError
from wolfnav.planners.carrot_kernel import carrot_path, chain, chain_broken, mark_chain
from wolfnav.planners.field_kernel import WEIGHTS, rewind, search, start_search
from wolfnav.planners.sensed import open_from
from wolfnav.sensing.memory import OccupancyMemory, cell_for

# The eight moves (row and column steps) in the order of the search's (field_kernel.WEIGHTS).
_DR = np.array([0, 0, 1, -1, 1, 1, -1, -1])
_DC = np.array([1, -1, 0, 0, 1, -1, 1, -1])
# A repair walks the subtrees below its cut edges down at most this many levels before it
# labels the whole forest instead (see CostToGo._subtrees).
WALK_LEVELS = 64


# Peak memory of the cost-to-go per cell: a whole-grid search holds 12 bytes (the distances
# and predecessors; its queues hold about the frontier), a repair that labels the whole
# predecessor forest (aligned memories) adds about 36 (SciPy's connected components), and the
# search of a shape world records itself to be rewound (``_Search``): 51 to 79 bytes held and
# up to 111 at the peak, measured on open and cluttered 600 x 600 and 1000 x 1000 grids.
FIELD_BYTES_PER_CELL = 64
RECORDING_BYTES_PER_CELL = 128
FIELD_BUDGET_BYTES = 4 << 30


def _check_field_size(memory: OccupancyMemory) -> None:
    """ParameterError when a cost-to-go over the whole memory grid would need more than
    :data:`FIELD_BUDGET_BYTES`: better at the start than killed for memory mid-episode."""
    per_cell = FIELD_BYTES_PER_CELL if memory.aligned else RECORDING_BYTES_PER_CELL
    need = memory.height * memory.width * per_cell
    if need <= FIELD_BUDGET_BYTES:
        return
    fits = FIELD_BUDGET_BYTES // per_cell
    width, height = memory.width * memory.cell, memory.height * memory.cell
    coarser = cell_for(width, height, fits)
    raise ParameterError(
        f"the cost-to-go over the planner's {memory.width} x {memory.height} memory grid would "
        f"need about {need / 2**30:.1f} GiB (at most {FIELD_BUDGET_BYTES / 2**30:.0f} GiB): use "
        f"cells of at least {coarser:.3g} m (the planners' cell_size parameter) or smaller "
        f"world bounds"
    )


class _Search:
    """The cost-to-go's whole-grid Dijkstra from ``source`` over ``memory`` as it is now, run
    on demand (:func:`~wolfnav.planners.field_kernel.search`): :meth:`settle` pops
    cells, in the order of one whole run, until the one asked for is final. It searches a
    copy of the memory's grid, so that the memory's changes do not reach a search under way.
    A ``record``-ing search can be :meth:`rewind`-ed to the memory as it is later (its
    ``dist`` and ``pred`` are then changed in place)."""

    def __init__(self, memory: OccupancyMemory, source: int, record: bool = False) -> None:
        blocked, pad = memory.padded_blocked
        self.source = source
        self._grid = (blocked.copy(), pad, memory.height, memory.width, source, WEIGHTS)
        self.dist, self.pred, self._queues, self._log, self._at = start_search(
            memory.height, memory.width, source, record
        )
        self.done = False
        self._next = self._next_key()

    def settle(self, cell: int) -> None:
        """Search on until ``cell`` is settled, or to the end (``cell = -1``)."""
        if cell >= 0 and self._settled(cell):
            return  # what the search's first test would find, without the call
        self._queues, self._log, self.done = search(
            self._grid, self.dist, self.pred, self._queues, self._log, self._at, cell
        )
        self._next = self._next_key()

    def _settled(self, cell: int) -> bool:
        """Whether the paused search has settled ``cell``: its distance is at most the next
        key (kept from the last call, which alone moves it)."""
        return self._next is not None and bool(self.dist[cell] <= self._next)

    def _next_key(self) -> float | None:
        """The paused search's next key, the smallest of its queues that are not empty
        (a cell is settled when its distance is at most it: the search's own test), or None
        when both are empty (then the search itself finds out that it is over)."""
        head0, tail0, head1, tail1 = self._at[:4].tolist()
        if head0 >= tail0 and head1 >= tail1:
            return None
        keys0, _, keys1, _, _ = self._queues
        key = float(keys0[head0]) if head0 < tail0 else math.inf
        if head1 < tail1 and keys1[head1] < key:
            key = float(keys1[head1])
        return key

    def rewind(self, memory: OccupancyMemory) -> None:
        """Become the search a new one over ``memory`` would be (same ``dist`` and ``pred``
        arrays, changed in place), redoing only the part the memory's changes reach
        (:func:`~wolfnav.planners.field_kernel.rewind`)."""
        blocked, _ = memory.padded_blocked
        if rewind(self._grid, blocked, self.dist, self.pred, self._log, self._at):
            self.done = False
            self._next = self._next_key()


class CostToGo:
    """Cost-to-go field on an :class:`OccupancyMemory`, with carrot lookup (module docstring).

    ``lookahead`` (m) bounds how far along the path the carrot is searched;
    ``repair_after_freed`` is how many freed cells trigger a recompute (freed space can
    only shorten paths, so it is safe to wait); ``clearance`` (m, default the memory's
    inflation) is what the robot's moves keep from obstacles, for the way out of a blocked
    cell. The field is repaired incrementally and kept exact when the memory is aligned
    with a map, lazily recomputed otherwise.
    """

    def __init__(
        self,
        memory: OccupancyMemory,
        lookahead: float,
        repair_after_freed: int = 50,
        clearance: float | None = None,
    ) -> None:
        self.memory = memory
        self.clearance = memory.inflation if clearance is None else float(clearance)
        _check_field_size(memory)
        self.lookahead_cells = max(2, math.ceil(lookahead / memory.cell))
        self.repair_after_freed = repair_after_freed
        self.incremental = memory.aligned
        self._dist: np.ndarray | None = None
        self._pred: np.ndarray | None = None
        self._search: _Search | None = None
        self._goal_cell = -1
        self._on_path = np.zeros(memory.height * memory.width, dtype=bool)
        self._freed = 0
        self._pending: list[np.ndarray] = []
        self._blocker = -1
        self.recomputes = 0
        self.repairs = 0

    @property
    def dist(self) -> np.ndarray | None:
        """Cost-to-go of every cell (``inf`` where unreachable), or None before the first
        recompute. The field's own array, which later recomputes change in place: copy it
        to keep it."""
        self._settle(-1)
        return self._dist

    @property
    def pred(self) -> np.ndarray | None:
        """The next cell towards the goal from every cell (-9999 where none); the field's
        own array, as :attr:`dist` is."""
        self._settle(-1)
        return self._pred

    def _settle(self, cell: int) -> None:
        """Run the pending search until ``cell`` is settled (``-1``: to the end)."""
        if self._search is not None and not self._search.done:
            self._search.settle(cell)

    def _recompute(self, goal_cell: int) -> None:
        """A new field: on a shape world, searched only as far as the cells it is asked about
        (the robot's, then its path's) need, which gives their values as a whole search
        would, and for the same goal cell rewound from the last search rather than started
        anew; an incremental field is searched to the end (its repairs need all of it)."""
        search = self._search
        if not self.incremental and search is not None and search.source == goal_cell:
            search.rewind(self.memory)
        else:
            self._search = search = _Search(self.memory, goal_cell, not self.incremental)
        self._dist, self._pred = search.dist, search.pred
        if self.incremental:
            self._settle(-1)
        self._goal_cell = goal_cell
        self._on_path[:] = False
        self._freed = 0
        self._pending = []
        self.recomputes += 1

    def _edges_ok(self, a: np.ndarray, b: np.ndarray) -> np.ndarray:
        """Whether the grid moves a[i] -> b[i] (neighbours) are open in the memory: both cells
        and, for a diagonal, both cells beside it unblocked (the goal cell counts as free)."""
        w = self.memory.width
        ra, ca = np.divmod(a, w)
        rb, cb = np.divmod(b, w)
        cells = np.stack([a, b, ra * w + cb, rb * w + ca])
        return ~(self.memory.cells_blocked(cells) & (cells != self._goal_cell)).any(axis=0)

    def _repair(self, goal_cell: int) -> None:
        """Make the field exact again after cells were blocked (module docstring)."""
        mem = self.memory
        h, w = mem.height, mem.width
        dist, pred = self.dist, self.pred
        roots = np.unique(np.concatenate(self._pending))
        self._pending = []
        self._on_path[:] = False
        self.repairs += 1
        # A blocked cell breaks the tree edges into it and the diagonal ones beside it.
        row, col = np.divmod(roots, w)
        rr = (row[:, None] + np.append(_DR, 0)).ravel()
        cc = (col[:, None] + np.append(_DC, 0)).ravel()
        inside = (rr >= 0) & (rr < h) & (cc >= 0) & (cc < w)
        cand = np.unique(rr[inside] * w + cc[inside])
        cand = cand[pred[cand] >= 0]
        cut = cand[~self._edges_ok(cand, pred[cand])]
        if cut.size == 0:
            return
        region = self._subtrees(cut, goal_cell)
        k = region.size
        # Dijkstra over the region, from a virtual source k joined to every region cell by
        # the best path out of it through an unaffected neighbour.
        row, col = np.divmod(region, w)
        nr, nc = row[:, None] + _DR, col[:, None] + _DC
        inside = (nr >= 0) & (nr < h) & (nc >= 0) & (nc < w)
        nb = np.where(inside, nr * w + nc, 0)
        open_ = inside & self._edges_ok(np.broadcast_to(region[:, None], nb.shape), nb)
        at = np.minimum(np.searchsorted(region, nb), k - 1)
        nb_local = np.where(region[at] == nb, at, -1)  # index in region, or -1 outside it
        internal = open_ & (nb_local >= 0)
        via = np.where(open_ & (nb_local < 0), dist[nb] + WEIGHTS, np.inf)
        best = via.argmin(axis=1)
        seed = via[np.arange(k), best]
        seeded = np.flatnonzero(np.isfinite(seed))
        src_i, src_j = np.nonzero(internal)
        graph = csr_matrix(
            (
                np.concatenate([WEIGHTS[src_j], seed[seeded]]),
                (
                    np.concatenate([src_i, np.full(seeded.size, k)]),
                    np.concatenate([nb_local[src_i, src_j], seeded]),
                ),
            ),
            shape=(k + 1, k + 1),
        )
        d, p = dijkstra(graph, directed=True, indices=k, return_predecessors=True)
        dist[region] = d[:k]
        p = p[:k]
        outer = nb[np.arange(k), best]
        new_pred = np.where(p == k, outer, region[np.where(p < k, np.maximum(p, 0), 0)])
        pred[region] = np.where(np.isfinite(d[:k]), new_pred, -9999)

    def _subtrees(self, cut: np.ndarray, goal_cell: int) -> np.ndarray:
        """The cells whose shortest path runs through a cell of ``cut`` (those included),
        sorted: the region a repair recomputes.

        A cell's children are among its 8 neighbours, so the subtrees are walked down level
        by level over the grid, which costs only their size. Past ``WALK_LEVELS`` levels (a
        large region) they are found at once instead, as the components of the predecessor
        forest without the cut edges that do not hold the goal.
        """
        h, w = self.memory.height, self.memory.width
        pred = self.pred
        parts = [cut]
        frontier = cut
        for _ in range(WALK_LEVELS):
            row, col = np.divmod(frontier, w)
            nr, nc = row[:, None] + _DR, col[:, None] + _DC
            inside = (nr >= 0) & (nr < h) & (nc >= 0) & (nc < w)
            nb = (nr * w + nc)[inside]
            parent = np.broadcast_to(frontier[:, None], inside.shape)[inside]
            frontier = nb[pred[nb] == parent]
            if frontier.size == 0:
                return np.unique(np.concatenate(parts))
            parts.append(frontier)
        # One edge per cell: to its predecessor, or to itself when it has none or its edge
        # is cut.
        n = h * w
        linked = pred >= 0
        linked[cut] = False
        parent = np.where(linked, pred, np.arange(n))
        forest = csr_matrix((np.ones(n), parent, np.arange(n + 1)), shape=(n, n))
        _, labels = connected_components(forest, directed=False)
        return np.flatnonzero(np.isfinite(self.dist) & (labels != labels[goal_cell]))

    def _chain(self, start: int, limit: int) -> np.ndarray:
        """The cells from ``start`` along the field's path, at most ``limit`` moves."""
        cells = np.empty(limit + 1, dtype=np.intp)
        return cells[: chain(self._pred, start, cells)]  # a settled cell's path is settled

    def _broken(self, path: np.ndarray) -> bool:
        """Whether a move of ``path`` is no longer open in the memory."""
        blocked, pad = self.memory.padded_blocked
        return chain_broken(path, blocked, pad, self._goal_cell, self.incremental)

    def _entry(self, position: np.ndarray) -> int:
        """The robot's cell, or, when it is blocked, the nearest reachable cell around it that
        the robot can drive to straight keeping :attr:`clearance`
        (:func:`~wolfnav.planners.sensed.open_from`: not the room beyond the wall it is close
        to, nor through a gap too narrow for it); -1 when there is none."""
        cell = self.memory.flat_of(position)
        self._settle(cell)  # a cell the search cannot reach runs it to the end
        if math.isfinite(self._dist[cell]):
            return cell
        mem = self.memory
        row, col = divmod(cell, mem.width)
        reach = max(2, math.ceil(mem.inflation / mem.cell) + 2)
        r0, r1 = max(0, row - reach), min(mem.height, row + reach + 1)
        c0, c1 = max(0, col - reach), min(mem.width, col + reach + 1)
        window = self.dist.reshape(mem.height, mem.width)[r0:r1, c0:c1]
        rr, cc = np.nonzero(np.isfinite(window))
        if rr.size == 0:
            return -1
        centres = mem.centers(rr + r0, cc + c0)
        rank = np.linalg.norm(centres - position, axis=1) + window[rr, cc]
        rank[~open_from(mem, position, centres, self.clearance)] = math.inf
        k = int(np.argmin(rank))
        if not math.isfinite(rank[k]):
            return -1
        return int((rr[k] + r0) * mem.width + cc[k] + c0)

    def _refresh(self, goal_cell: int) -> None:
        """Bring the field up to date with the memory: repaired or recomputed."""
        if self.incremental and self._pending and self._dist is not None:
            if goal_cell == self._goal_cell and self._freed < self.repair_after_freed:
                self._repair(goal_cell)
                return
        self._recompute(goal_cell)

    def _goal_in_sight(self, position: np.ndarray, goal: np.ndarray) -> bool:
        """Whether the straight line to the goal avoids blocked cells.

        On an aligned memory the blocked cell found last time is tried first: while it is
        still blocked and the line still passes through it, the answer is the same without
        walking the whole line (hundreds of cells on a large map).
        """
        mem = self.memory
        if not self.incremental:
            return mem.segment_clear(position, goal)
        self._blocker = mem.sight_blocker(position, goal, self._blocker)
        return self._blocker < 0

    def carrot(self, position: np.ndarray, goal: np.ndarray) -> tuple[np.ndarray, float]:
        """The point ``w`` to steer at and its cost-to-go ``D(w)``; (goal, 0) in plain sight.

        Returns a non-finite cost when the goal cannot be reached through what is known.
        """
        mem = self.memory
        new_blocked, freed = mem.take_changes()
        self._freed += freed
        if self.incremental and new_blocked.size:
            self._pending.append(new_blocked)
        if self._goal_in_sight(position, goal):
            return goal, 0.0
        goal_cell = self.memory.flat_of(goal)
        stale = (
            self._dist is None
            or goal_cell != self._goal_cell
            or (new_blocked.size and self._on_path[new_blocked].any())
            or self._freed >= self.repair_after_freed
        )
        if stale:
            self._refresh(goal_cell)
        entry = self._entry(position)
        if entry < 0:
            return goal, math.inf
        if not self.incremental:
            return self._carrot_compiled(position, goal, goal_cell, entry, stale)
        path = self._chain(entry, self.lookahead_cells)
        if not stale and self._broken(path):
            self._refresh(goal_cell)
            stale = True
            entry = self._entry(position)
            if entry < 0:
                return goal, math.inf
            path = self._chain(entry, self.lookahead_cells)
        if stale:
            mark_chain(self._pred, entry, self._on_path)
        else:
            self._on_path[path] = True
        return self._carrot_on(path, position, goal, goal_cell)

    def _carrot_on(
        self, chain: np.ndarray, position: np.ndarray, goal: np.ndarray, goal_cell: int
    ) -> tuple[np.ndarray, float]:
        """The carrot on the path ``chain`` (cells) and its cost-to-go: the last of its
        cells' centres (the goal for the goal cell) in straight sight of the memory."""
        mem = self.memory
        centres = mem.centers(*np.divmod(chain, mem.width))
        if chain[-1] == goal_cell:
            centres[-1] = goal
        visible = mem.segments_clear(position, centres)
        k = int(np.flatnonzero(visible)[-1]) if visible.any() else 0
        return centres[k], float(self._dist[chain[k]])

    def _carrot_compiled(
        self, position: np.ndarray, goal: np.ndarray, goal_cell: int, entry: int, stale: bool
    ) -> tuple[np.ndarray, float]:
        """The rest of :meth:`carrot` on a memory that is not aligned, from the robot's
        ``entry`` cell, as one compiled call
        (:func:`~wolfnav.planners.carrot_kernel.carrot_path`), made again after a
        refresh when it finds the path broken."""
        mem = self.memory
        blocked, pad = mem.padded_blocked
        point = np.empty(2)
        rest = (blocked, pad, goal_cell, position, goal, mem.origin, mem.cell, self._on_path, point)
        k, cell = carrot_path(self._pred, entry, self.lookahead_cells, stale, *rest)
        if k == -2:  # a cell of the path is blocked now: a new field
            self._refresh(goal_cell)
            entry = self._entry(position)
            if entry < 0:
                return goal, math.inf
            k, cell = carrot_path(self._pred, entry, self.lookahead_cells, True, *rest)
        if k >= 0:
            return point, float(self._dist[cell])
        return self._carrot_on(self._chain(entry, self.lookahead_cells), position, goal, goal_cell)
