"""The exact octile length on an occupancy grid (the MovingAI ``.scen`` ``optimal_length``).

8-connected moves between cell centres, straight step 1, diagonal step ``sqrt(2)``, **no corner
cutting** (a diagonal step needs both orthogonal neighbours passable, i.e. the whole 2 x 2 block
free). Lengths are in cell units; multiply by ``grid.resolution`` for metres.
:class:`OctileGraph` builds the grid graph once (vectorised, CSR) and answers many queries with
one multi-source ``scipy.sparse.csgraph.dijkstra`` call per batch of distinct start cells. It lives
in the world layer because scenario loading derives step limits from it;
:mod:`wolfnav.planners.grid_oracle` re-exports it.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from typing import Any

import numpy as np
from scipy.sparse import csr_array
from scipy.sparse.csgraph import connected_components, dijkstra

from wolfnav.errors import ParameterError
from wolfnav.world.maps.grid import OccupancyGrid

__all__ = ["SQRT2", "OctileGraph", "octile_length", "octile_lengths"]

SQRT2 = math.sqrt(2.0)
# Distance rows kept in memory at once by a batched query (float64 values).
_BATCH_VALUES = 1 << 22


def _occupancy(grid: OccupancyGrid | np.ndarray) -> np.ndarray:
    if isinstance(grid, OccupancyGrid):
        return grid.occupied
    arr = np.asarray(grid)
    if arr.dtype != np.bool_ or arr.ndim != 2 or arr.size == 0:
        raise ParameterError(
            f"grid: expected an OccupancyGrid or a non-empty 2-D bool array, got "
            f"{arr.dtype} {arr.shape}"
        )
    return arr


class OctileGraph:
    """The 8-connected, no-corner-cutting graph of the free cells of one grid.

    Node ``row * W + col`` is cell ``(row, col)``; blocked cells are isolated nodes.
    """

    def __init__(self, grid: OccupancyGrid | np.ndarray) -> None:
        occ = _occupancy(grid)
        self.occupied = occ
        h, w = occ.shape
        self.shape = (h, w)
        free = ~occ
        idx = np.arange(h * w, dtype=np.int64).reshape(h, w)
        horiz = free[:, :-1] & free[:, 1:]
        vert = free[:-1, :] & free[1:, :]
        block = vert[:, :-1] & vert[:, 1:]
        src = np.concatenate(
            (idx[:, :-1][horiz], idx[:-1, :][vert], idx[:-1, :-1][block], idx[:-1, 1:][block])
        )
        dst = np.concatenate(
            (idx[:, 1:][horiz], idx[1:, :][vert], idx[1:, 1:][block], idx[1:, :-1][block])
        )
        straight = int(horiz.sum() + vert.sum())
        weight = np.full(src.size, SQRT2)
        weight[:straight] = 1.0
        self.graph = csr_array((weight, (src, dst)), shape=(h * w, h * w))

    def _nodes(self, cells: Any, name: str) -> np.ndarray:
        arr = np.asarray(cells)
        if arr.ndim == 0 or arr.shape[-1] != 2 or not np.issubdtype(arr.dtype, np.integer):
            raise ParameterError(f"{name}: expected integer (row, col) cells, got {cells!r}")
        arr = arr.reshape(-1, 2).astype(np.int64)
        h, w = self.shape
        rows, cols = arr[:, 0], arr[:, 1]
        outside = (rows < 0) | (rows >= h) | (cols < 0) | (cols >= w)
        if outside.any():
            r, c = arr[int(np.argmax(outside))]
            raise ParameterError(
                f"{name}: cell (row, col) = ({r}, {c}) is outside the {h} x {w} grid"
            )
        blocked = self.occupied[rows, cols]
        if blocked.any():
            r, c = arr[int(np.argmax(blocked))]
            raise ParameterError(f"{name}: cell (row, col) = ({r}, {c}) is blocked")
        return rows * w + cols

    def lengths_from(self, start_cells: Any, *, limit: float = math.inf) -> np.ndarray:
        """Octile distances ``(k, H, W)`` from each of ``k`` start cells to every cell.

        Unreachable cells (and those farther than ``limit``) are ``inf``.
        """
        nodes = self._nodes(start_cells, "start_cells")
        dist = dijkstra(self.graph, directed=False, indices=nodes, limit=limit)
        return dist.reshape(nodes.size, *self.shape)

    def lengths(self, starts: Any, goals: Any, *, limit: float = math.inf) -> np.ndarray:
        """Octile lengths ``(n,)`` of the pairs ``starts[i] -> goals[i]`` (cells ``(row, col)``).

        Dijkstra runs once per distinct start (or goal, if there are fewer), in batches;
        pairs longer than ``limit`` (and unreachable pairs) give ``inf``.
        """
        a = self._nodes(starts, "starts")
        b = self._nodes(goals, "goals")
        if a.size != b.size:
            raise ParameterError(f"starts and goals: got {a.size} starts and {b.size} goals")
        if np.unique(b).size < np.unique(a).size:
            a, b = b, a
        sources, inverse = np.unique(a, return_inverse=True)
        out = np.full(a.size, math.inf)
        batch = max(1, _BATCH_VALUES // max(1, self.graph.shape[0]))
        for lo in range(0, sources.size, batch):
            hi = min(lo + batch, sources.size)
            dist = dijkstra(self.graph, directed=False, indices=sources[lo:hi], limit=limit)
            pick = (inverse >= lo) & (inverse < hi)
            out[pick] = dist[inverse[pick] - lo, b[pick]]
        return out

    def connected(self, a: int, b: int) -> bool:
        """Whether nodes ``a`` and ``b`` (row-major cell indices) are joined by a path."""
        _, labels = connected_components(self.graph, directed=False)
        return bool(labels[a] == labels[b])

    def length(self, start_cell: Sequence[int], goal_cell: Sequence[int]) -> float:
        """Octile length of one pair (``inf`` if the goal cannot be reached)."""
        return float(self.lengths([start_cell], [goal_cell])[0])


def octile_length(
    grid: OccupancyGrid | np.ndarray, start_cell: Sequence[int], goal_cell: Sequence[int]
) -> float:
    """Exact octile length in cell units between cells ``(row, col)`` of ``grid``.

    ``grid`` is an :class:`OccupancyGrid` or a bool array (True = blocked). Builds the graph
    each call: reuse an :class:`OctileGraph` for many queries.
    """
    return OctileGraph(grid).length(start_cell, goal_cell)


def octile_lengths(
    grid: OccupancyGrid | np.ndarray, starts: Any, goals: Any, *, limit: float = math.inf
) -> np.ndarray:
    """Octile lengths of many pairs of cells on one grid (see :meth:`OctileGraph.lengths`)."""
    return OctileGraph(grid).lengths(starts, goals, limit=limit)
