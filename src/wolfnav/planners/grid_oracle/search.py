"""The grid oracle's public side: A* over the tangent visibility graph, and the entry points.

:class:`GridAnyAngle` (the exact any-angle optimum, :mod:`wolfnav.planners.grid_oracle`),
:func:`grid_shortest_path` (what the simulator calls) and the shapely oracle on a grid
(:func:`anyangle_graph`, :func:`anyangle_length`).
"""

from __future__ import annotations

import heapq
import math
from collections.abc import Sequence

import numpy as np
import shapely
from numpy.typing import NDArray
from scipy.sparse import csr_array
from scipy.sparse.csgraph import dijkstra

from wolfnav.errors import ParameterError
from wolfnav.planners.grid_oracle.cones import GridCones
from wolfnav.planners.grid_oracle.geometry import (
    BATCH,
    BATCH_SPAN,
    GOAL_SLACK,
    KAPPA,
    MAX_GROW,
    SCAN,
    TANGENT_TOL,
    TOL,
    pinch_squares,
)
from wolfnav.planners.oracle import OraclePath, VisibilityGraph
from wolfnav.world.maps.grid import OccupancyGrid
from wolfnav.world.maps.octile import SQRT2


def anyangle_graph(grid: OccupancyGrid, radius: float = 0.0) -> VisibilityGraph:
    """Visibility graph of the occupied cells of ``grid`` (closed squares), bounds the grid's."""
    if not isinstance(grid, OccupancyGrid):
        raise ParameterError(f"grid: expected an OccupancyGrid, got {type(grid).__name__}")
    boxes = np.concatenate((grid.blocked_rectangles(), pinch_squares(grid)))
    if boxes.size:
        union = shapely.union_all(shapely.box(boxes[:, 0], boxes[:, 1], boxes[:, 2], boxes[:, 3]))
        obstacles = [union]
    else:
        obstacles = []
    return VisibilityGraph(obstacles, radius=radius, bounds=grid.bounds)


def anyangle_length(
    grid: OccupancyGrid | VisibilityGraph,
    start_point: Sequence[float],
    goal_point: Sequence[float],
    radius: float = 0.0,
) -> float:
    """Continuous shortest path length (metres) among the occupied squares, ``inf`` if none.

    ``grid`` may be a graph from :func:`anyangle_graph` (then ``radius`` is the graph's) to
    reuse it over many queries; a start or goal in an obstacle raises ParameterError.
    """
    graph = grid if isinstance(grid, VisibilityGraph) else anyangle_graph(grid, radius)
    return float(graph.shortest_path(start_point, goal_point).length)


class GridAnyAngle(GridCones):
    """Exact any-angle shortest paths for a disc robot of ``radius`` (metres) on ``grid``.

    Build once per grid and radius and call :meth:`shortest_path` per query (the module
    docstring gives the method). ParameterError for a radius of 0.49 cell or more (use the
    shapely oracle, :func:`anyangle_graph`, there).
    """

    def _batch(self, u: int, heap: list[tuple[float, int]]) -> NDArray:
        """``u`` and up to ``BATCH - 1`` other nodes without visibility lists, likely next.

        First the open list nearest its top, then the nodes of the corners around ``u`` (the
        search usually runs on along them): computing many at once shares the NumPy call
        overhead, which dominates small batches.
        """
        picked = [u]
        for _, v in heap[: SCAN * BATCH]:
            if len(picked) >= BATCH:
                break
            if self._cache[v] is None:
                picked.append(v)
        if len(picked) < BATCH:
            corner = self._corner_xy[self._node_corner[u]]
            x, y = int(corner[0]), int(corner[1])
            span = BATCH_SPAN
            rect = np.array([[x - span, x + span, y - span, y + span]])
            _, near = self._lookup(self._corner_lookup, self._w + 1, np.zeros(1, np.intp), rect)
            nodes = self._corner_nodes[near].ravel().tolist()
            picked.extend(v for v in nodes if self._cache[v] is None)
        return np.array(list(dict.fromkeys(picked))[:BATCH], dtype=np.intp)

    def _successors(self, nodes: NDArray) -> None:
        """Compute and cache the visibility lists of ``nodes``."""
        owner, node, length = self._visible(self._node_xy[nodes], self._node_arms[nodes])
        order = np.argsort(owner, kind="stable")
        owner, node, length = owner[order], node[order], length[order]
        cuts = np.searchsorted(owner, np.arange(nodes.size + 1))
        for i, u in enumerate(nodes.tolist()):
            self._cache[u] = (node[cuts[i] : cuts[i + 1]], length[cuts[i] : cuts[i + 1]])

    # ----------------------------------------------------------------- heuristic

    def _lattice_graph(self) -> csr_array:
        """8-connected graph of lattice points: unit edges beside a free cell, free diagonals."""
        if self._lattice is not None:
            return self._lattice
        h, w = self._h, self._w
        pad = self.grid.padded
        free = ~self.grid.occupied
        idx = np.arange((h + 1) * (w + 1)).reshape(h + 1, w + 1)
        horiz = ~(pad[: h + 1, 1 : w + 1] & pad[1 : h + 2, 1 : w + 1])
        vert = ~(pad[1 : h + 1, : w + 1] & pad[1 : h + 1, 1 : w + 2])
        src = np.concatenate(
            (idx[:, :-1][horiz], idx[:-1, :][vert], idx[:-1, :-1][free], idx[:-1, 1:][free])
        )
        dst = np.concatenate(
            (idx[:, 1:][horiz], idx[1:, :][vert], idx[1:, 1:][free], idx[1:, :-1][free])
        )
        weight = np.concatenate(
            (np.ones(int(horiz.sum() + vert.sum())), np.full(2 * int(free.sum()), SQRT2))
        )
        pinch = self._pinch.ravel()
        keep = ~(pinch[src] | pinch[dst])
        n = (h + 1) * (w + 1)
        self._lattice = csr_array((weight[keep], (src[keep], dst[keep])), shape=(n, n))
        return self._lattice

    def _heuristic(self, g: NDArray) -> NDArray:
        """Admissible lower bounds (cells) of the distance from every node to the goal ``g``."""
        w = self._w
        cx = min(int(np.floor(g[0])), w - 1)
        cy = min(int(np.floor(g[1])), self._h - 1)
        candidates = [(cx, cy)]
        for ox in (0, -1):
            for oy in (0, -1):
                x, y = int(np.floor(g[0] + ox * 2 * TOL)), int(np.floor(g[1] + oy * 2 * TOL))
                candidates.append((min(max(x, 0), w - 1), min(max(y, 0), self._h - 1)))
        cell = next(((x, y) for x, y in candidates if not self.grid.occupied[y, x]), candidates[0])
        x, y = cell
        sources = [j * (w + 1) + i for i in (x, x + 1) for j in (y, y + 1)]
        sources = [s for s in sources if not self._pinch.ravel()[s]]
        dist = dijkstra(self._lattice_graph(), directed=False, indices=sources, min_only=True)
        corner = self._corner_xy[self._node_corner]
        lattice = dist[(corner[:, 1] * (w + 1) + corner[:, 0]).astype(np.intp)]
        bound = (lattice - GOAL_SLACK) / KAPPA - self._grow
        straight = np.hypot(self._node_xy[:, 0] - g[0], self._node_xy[:, 1] - g[1])
        return np.maximum(straight, bound)

    # ----------------------------------------------------------------- queries

    def shortest_path(self, start: Sequence[float], goal: Sequence[float]) -> OraclePath:
        """Exact shortest free path (metres) from ``start`` to ``goal``; unreachable if none.

        ParameterError if the start or goal is not in the configuration space.
        """
        s = self._to_cells(start)
        g = self._to_cells(goal)
        for p, name in ((s, "start"), (g, "goal")):
            if not self._point_free(p):
                given = np.asarray(start if name == "start" else goal, dtype=float)
                raise ParameterError(
                    f"{name} ({given[0]:.6g}, {given[1]:.6g}) is not in the free space of the "
                    f"grid (robot radius {self.radius:g})"
                )
        direct = float(np.hypot(*(g - s)))
        if direct == 0.0 or self._free(s[None, :], g[None, :])[0]:
            return self._path([s, g], direct)
        n = self._node_xy.shape[0]
        if n == 0:
            return _unreachable()
        h = self._heuristic(g)
        _, g_node, g_len = self._visible(g[None, :], None)
        to_goal = np.full(n, np.inf)
        to_goal[g_node] = g_len
        _, s_node, s_len = self._visible(s[None, :], None)
        cost = np.full(n, np.inf)
        parent = np.full(n, -1, dtype=np.int64)
        xy, arms = self._node_xy, self._node_arms
        heap: list[tuple[float, int]] = []
        for v, length in zip(s_node.tolist(), s_len.tolist(), strict=True):
            if length < cost[v] and math.isfinite(h[v]):
                cost[v] = length
                heapq.heappush(heap, (length + h[v], v))
        best, last = math.inf, -1
        slack = 1e-12 * (1.0 + direct)
        while heap:
            f, u = heapq.heappop(heap)
            if f >= best - slack:
                break
            if f > cost[u] + h[u] + slack:
                continue
            arrive = xy[u] - (s if parent[u] < 0 else xy[parent[u]])
            inward = arms[u, :2] + arms[u, 2:]
            bend = arrive[0] * inward[1] - arrive[1] * inward[0]
            if to_goal[u] < math.inf and cost[u] + to_goal[u] < best:
                leave = g - xy[u]
                if (arrive[0] * leave[1] - arrive[1] * leave[0]) * bend >= -TANGENT_TOL:
                    best, last = cost[u] + to_goal[u], u
            if self._cache[u] is None:
                self._successors(self._batch(u, heap))
            ids, lengths = self._cache[u]  # type: ignore[misc]
            trial = cost[u] + lengths
            better = trial < cost[ids] - slack
            if not better.any():
                continue
            ids, trial = ids[better], trial[better]
            # A shortest path bends towards the obstacle it wraps (or runs straight on).
            leave = xy[ids] - xy[u]
            taut = (arrive[0] * leave[:, 1] - arrive[1] * leave[:, 0]) * bend >= -TANGENT_TOL
            ids, trial = ids[taut], trial[taut]
            cost[ids] = trial
            parent[ids] = u
            for v, c in zip(ids.tolist(), (trial + h[ids]).tolist(), strict=True):
                if c < best:
                    heapq.heappush(heap, (c, v))
        if last < 0:
            return _unreachable()
        chain = [last]
        while parent[chain[-1]] >= 0:
            chain.append(int(parent[chain[-1]]))
        points = [s, *(self._node_xy[k] for k in reversed(chain)), g]
        return self._path(points, best)

    def length(self, start: Sequence[float], goal: Sequence[float]) -> float:
        """Shortest path length in metres (``inf`` if unreachable)."""
        return self.shortest_path(start, goal).length

    def _path(self, points: list[NDArray], length: float) -> OraclePath:
        res = self.grid.resolution
        pts = np.asarray(points, dtype=np.float64) * res + np.asarray(self.grid.origin)
        pts.flags.writeable = False
        return OraclePath(length * res, pts, True)


def _unreachable() -> OraclePath:
    pts = np.empty((0, 2))
    pts.flags.writeable = False
    return OraclePath(math.inf, pts, False)


_ORACLES: dict[tuple[int, float], tuple[OccupancyGrid, GridAnyAngle]] = {}


def grid_anyangle(grid: OccupancyGrid, radius: float = 0.0) -> GridAnyAngle:
    """The :class:`GridAnyAngle` of ``grid`` and ``radius``, cached (its visibility lists too)."""
    key = (id(grid), float(radius))
    got = _ORACLES.get(key)
    if got is not None and got[0] is grid:
        return got[1]
    oracle = GridAnyAngle(grid, radius)
    if len(_ORACLES) >= 4:
        _ORACLES.pop(next(iter(_ORACLES)))
    _ORACLES[key] = (grid, oracle)
    return oracle


def grid_shortest_path(
    grid: OccupancyGrid,
    start: Sequence[float],
    goal: Sequence[float],
    *,
    radius: float = 0.0,
    shapes: Sequence[shapely.Geometry] = (),
) -> OraclePath:
    """Shortest path (metres) for a disc of ``radius`` among the occupied cells (and ``shapes``).

    The fast :class:`GridAnyAngle` answers when there are no shapes and the radius is under
    0.49 cell; otherwise the shapely :class:`VisibilityGraph` runs over the union (exact too,
    slow on large maps). ParameterError if the start or goal is not free.
    """
    if not shapes and radius / grid.resolution / math.cos(math.pi / 16.0) < MAX_GROW:
        return grid_anyangle(grid, radius).shortest_path(start, goal)
    boxes = np.concatenate((grid.blocked_rectangles(), pinch_squares(grid)))
    geoms = list(shapes)
    if boxes.size:
        geoms.append(
            shapely.union_all(shapely.box(boxes[:, 0], boxes[:, 1], boxes[:, 2], boxes[:, 3]))
        )
    graph = VisibilityGraph(geoms, radius=radius, bounds=grid.bounds)
    return graph.shortest_path(start, goal)
