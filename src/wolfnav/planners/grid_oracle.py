"""Full-knowledge oracles on occupancy grids: exact octile length and the any-angle optimum.

* **Octile** (the MovingAI ``.scen`` ``optimal_length``): :class:`OctileGraph` and
  :func:`octile_length`, from :mod:`wolfnav.world.maps.octile` (re-exported here). Lengths are
  in cells; multiply by ``grid.resolution`` for metres.
* **Any-angle, exact and slow**: :func:`anyangle_length` runs
  :class:`~wolfnav.planners.oracle.VisibilityGraph` (shapely) over the merged occupied squares.
  Two occupied cells that touch only at a corner close the gap between them (an ``1e-6·res``
  square is added at the shared corner), as octile moves do. Centre to centre it is never
  longer than ``octile · res``: every octile step is a free segment. Fine up to 32 x 32; the
  shapely visibility tests take minutes on 256 x 256 maps.
* **Any-angle, exact and fast**: :class:`GridAnyAngle` (and :func:`grid_shortest_path`, which
  the simulator calls) computes the same optimum with every geometric test done on the grid.

The fast oracle
---------------
The configuration space is the polygon oracle's: each occupied cell (a closed square) is
grown by the robot radius ``r`` as ``VisibilityGraph`` grows obstacles (a round buffer with 4
segments per quarter circle, circumscribed: ``grow = r / cos(pi/16)``), the grid's box shrinks
by ``r``, and two cells touching only at a corner block that corner (for ``r = 0`` the pinch
point itself). For ``grow < 0.5`` cell (``r < 0.49`` cell, e.g. the default ``0.25·res``) the
grown cells of non-touching cells never meet, so the configuration-space corners are known in
closed form: a convex obstacle corner of the grid (a lattice point with exactly one occupied
cell around it) gives one node for ``r = 0`` and the 5 vertices of its grown quarter arc for
``r > 0``. Shortest paths bend only at such nodes, along lines tangent to the obstacle at both
ends, so the exact optimum is the shortest path of that tangent visibility graph, found by A*:

* **line of sight** of a batch of segments in one NumPy pass: all crossings with the x and the
  y grid lines as ``(K, n)`` arrays give the cells each segment enters (blocked if one is
  occupied; touching is allowed) and the lattice points it passes (blocked at a pinch); a
  segment along a grid line is blocked where both cells beside it are occupied. For ``r > 0``
  the segments that pass are then tested against the grown cells near the cells they visit
  (separating axes of a segment and a grown square: 10 fixed axes and its own normal).
* **which nodes to test**, per expanded node, without testing all of them: square windows of
  half-size 4, 8, 16, ... cells around the node. Inside the first window every candidate is
  tested; a node beyond a window can be visible only along a direction whose ray leaves the
  window unblocked. Those directions form intervals between *critical* directions (the
  visible grazing corners found so far, the border lattice points where an obstacle edge
  meets the window's border, the window's corners, the axes and the node's tangent cone): a
  ray's first hit can only slide out of the window, or jump, at one of them, so all rays of
  one interval leave the window or none does, and one ray per interval (plus one through a
  grazing corner between two closed intervals, for lines that pass exactly between two
  corners) decides which directions stay open. The next ring is searched only inside the
  open cones, row by row, and only for the items whose tangent lines can point that way
  (corners by occupied quadrant, arc vertices by their pi/8 class); a ray or candidate in an
  open interval is tested only beyond the previous window, which its direction already
  crossed freely. The search stops when nothing is open. Visibility lists are cached per
  node and computed for up to 256 nodes at once (the top of the open list, then the nodes
  around the expanded one), so repeated queries on a map get faster.
* **taut paths**: a shortest path turns towards the obstacle it wraps at every node, so
  successors on the other side of the arriving line are skipped.
* **heuristic**: ``max(straight line, (D - 3) / κ - grow)`` with ``D`` the distance on the
  8-connected graph of lattice points (unit edges beside a free cell, diagonals of free cells,
  pinch points removed) from the goal's cell, one ``scipy`` Dijkstra per query, and
  ``κ = sqrt(4 - 2 sqrt 2)`` the largest ratio of an octile to a straight length: a free segment
  between lattice points has a lattice path of octile length along the cells it crosses, so
  ``D / κ`` never exceeds the any-angle distance (3 cells cover the goal's own cell). A* with
  this admissible heuristic (re-opening nodes when a shorter path appears) is exact.

Tolerances: coordinates within ``1e-9`` cell of a grid line count as on it (touching); the
separating-axis tests accept touching within ``1e-9`` cell. ``grid_shortest_path`` falls back
to the shapely oracle for a radius of 0.49 cell or more, or when the world also has shapes.
"""

from __future__ import annotations

import heapq
import math
from collections.abc import Callable, Sequence

import numpy as np
import shapely
from numpy.typing import NDArray
from scipy.sparse import csr_array
from scipy.sparse.csgraph import dijkstra

from wolfnav.errors import ParameterError
from wolfnav.planners.oracle import OraclePath, VisibilityGraph
from wolfnav.world.maps.grid import OccupancyGrid
from wolfnav.world.maps.octile import SQRT2, OctileGraph, octile_length, octile_lengths

__all__ = [
    "GridAnyAngle",
    "OctileGraph",
    "anyangle_graph",
    "anyangle_length",
    "grid_anyangle",
    "grid_shortest_path",
    "octile_length",
    "octile_lengths",
]

_PINCH = 1e-6
# Cell units: how close to a grid line counts as on it, and the touching slack of the tests.
_TOL = 1e-9
_ANGLE_TOL = 1e-10
_TANGENT_TOL = 1e-12
# Largest octile length over straight length, at 22.5 degrees.
_KAPPA = math.sqrt(4.0 - 2.0 * SQRT2)
# Cells of the goal's own cell covered by the heuristic's slack.
_GOAL_SLACK = 3.0
# Half-size (cells) of the first visibility window, and its growth factor per round.
_FIRST_WINDOW = 4
_GROWTH = 2
# Nodes whose visibility is computed together, taken from the first _SCAN * _BATCH entries of
# the open list, then from the corners within _BATCH_SPAN cells of the expanded node.
_BATCH = 256
_SCAN = 4
_BATCH_SPAN = 12
_MAX_GROW = 0.5 - 1e-9
_TWO_PI = 2.0 * math.pi
# Segment normals of the grown square's 16-gon corner: 8 directions (2j + 1)·pi/16.
_CHORD_ANGLES = (2.0 * np.arange(8) + 1.0) * math.pi / 16.0


def _pinch_squares(grid: OccupancyGrid) -> np.ndarray:
    """Tiny boxes at the corners where two occupied cells touch only diagonally."""
    occ = grid.occupied
    a, b = occ[:-1, :-1], occ[1:, 1:]
    c, d = occ[1:, :-1], occ[:-1, 1:]
    pinch = (a & b & ~c & ~d) | (c & d & ~a & ~b)
    rows, cols = np.nonzero(pinch)
    ox, oy = grid.origin
    res = grid.resolution
    x = ox + (cols + 1) * res
    y = oy + (rows + 1) * res
    e = _PINCH * res
    return np.stack((x - e, y - e, x + e, y + e), axis=1)


def anyangle_graph(grid: OccupancyGrid, radius: float = 0.0) -> VisibilityGraph:
    """Visibility graph of the occupied cells of ``grid`` (closed squares), bounds the grid's."""
    if not isinstance(grid, OccupancyGrid):
        raise ParameterError(f"grid: expected an OccupancyGrid, got {type(grid).__name__}")
    boxes = np.concatenate((grid.blocked_rectangles(), _pinch_squares(grid)))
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


def _tangent(d: NDArray, arms: NDArray) -> NDArray[np.bool_]:
    """Whether the line along ``d`` (n, 2) through a vertex keeps its unit ``arms`` on one side."""
    dx, dy = d[:, 0], d[:, 1]
    c1 = dx * arms[:, 1] - dy * arms[:, 0]
    c2 = dx * arms[:, 3] - dy * arms[:, 2]
    return c1 * c2 >= -_TANGENT_TOL * (dx * dx + dy * dy)


def _grazing(d: NDArray, sign: NDArray) -> NDArray[np.bool_]:
    """Tangency at convex lattice corners: ``sign · dx · dy <= 0`` (``sign`` +1 when the
    occupied cell is south-west or north-east of the corner, -1 otherwise)."""
    dx, dy = d[:, 0], d[:, 1]
    return sign * dx * dy <= _TANGENT_TOL * (dx * dx + dy * dy)


def _ranges(counts: NDArray) -> tuple[NDArray, NDArray]:
    """For counts (n,): the owner index and the 0-based position of each of ``sum(counts)``."""
    counts = np.maximum(counts, 0)
    owner = np.repeat(np.arange(counts.size), counts)
    starts = np.cumsum(counts) - counts
    return owner, np.arange(owner.size) - starts[owner]


def _snap(p: NDArray) -> NDArray:
    """Coordinates within the tolerance of an integer, made that integer."""
    r = np.round(p)
    return np.where(np.abs(p - r) <= _TOL, r, p)


def _angle_gap(a: NDArray, b: NDArray) -> NDArray:
    """Absolute angular distance between angles, in [0, pi]."""
    g = np.abs(a - b) % _TWO_PI
    return np.minimum(g, _TWO_PI - g)


class _Directions:
    """Critical directions around each origin: sorted angles, open intervals and open rays.

    Entry j of an origin is the angle ``angle[j]``; interval j runs from it to the next entry
    (cyclically). ``kind`` 1 marks a visible grazing corner (``target`` its lattice point),
    whose exact ray is open when ``ray_open``; ``prefix`` marks the rays known to leave the
    previous window free.
    """

    def __init__(
        self,
        m: int,
        owner: NDArray,
        angle: NDArray,
        kind: NDArray,
        ray_open: NDArray,
        target: NDArray,
        prefix: NDArray,
    ) -> None:
        order = np.lexsort((angle, owner))
        self.owner = owner[order]
        self.angle = angle[order]
        self.kind = kind[order]
        self.ray_open = ray_open[order]
        self.target = target[order]
        self.prefix = prefix[order]
        self.keys = self.owner * 8.0 + (self.angle + math.pi)
        self.offsets = np.searchsorted(self.owner, np.arange(m + 1))
        self.interval_open = np.zeros(self.owner.size, dtype=bool)

    def neighbours(self, owner: NDArray, angle: NDArray) -> tuple[NDArray, NDArray]:
        """Indices of the entries left and right of ``angle`` around ``owner``."""
        p = np.searchsorted(self.keys, owner * 8.0 + (angle + math.pi), side="right") - 1
        lo, hi = self.offsets[owner], self.offsets[owner + 1]
        left = np.where(p < lo, hi - 1, p)
        right = np.where(left + 1 >= hi, lo, left + 1)
        return left, right

    def following(self) -> NDArray:
        """Index of the next entry of the same origin (cyclically), for every entry."""
        idx = np.arange(self.owner.size) + 1
        last = self.offsets[self.owner + 1] - 1
        return np.where(np.arange(self.owner.size) == last, self.offsets[self.owner], idx)

    def finish(self) -> None:
        """Effective ray status: open itself or beside an open interval."""
        prev = np.empty_like(self.interval_open)
        nxt = self.following()
        prev[nxt] = self.interval_open
        self.ray_effective = self.ray_open | self.interval_open | prev

    def accept(self, owner: NDArray, angle: NDArray) -> NDArray[np.bool_]:
        """Whether a direction may still see beyond the window: open interval or open ray."""
        left, right = self.neighbours(owner, angle)
        near_left = _angle_gap(angle, self.angle[left]) <= _ANGLE_TOL
        near_right = _angle_gap(angle, self.angle[right]) <= _ANGLE_TOL
        return (
            self.interval_open[left]
            | (near_left & self.ray_effective[left])
            | (near_right & self.ray_effective[right])
        )

    def inside_open(self, owner: NDArray, angle: NDArray) -> NDArray[np.bool_]:
        """Whether a direction lies strictly inside an open interval (its ray left the window
        free); a direction on a critical one may differ from the rays beside it."""
        left, right = self.neighbours(owner, angle)
        clear = (_angle_gap(angle, self.angle[left]) > _ANGLE_TOL) & (
            _angle_gap(angle, self.angle[right]) > _ANGLE_TOL
        )
        return self.interval_open[left] & clear

    def subset(self, keep_owner: NDArray) -> _Directions:
        """The entries of the origins flagged in ``keep_owner`` (m,)."""
        pick = keep_owner[self.owner]
        out = _Directions.__new__(_Directions)
        out.owner = self.owner[pick]
        out.angle = self.angle[pick]
        out.kind = self.kind[pick]
        out.ray_open = self.ray_open[pick]
        out.target = self.target[pick]
        out.prefix = self.prefix[pick]
        out.keys = self.keys[pick]
        out.offsets = np.searchsorted(out.owner, np.arange(keep_owner.size + 1))
        out.interval_open = self.interval_open[pick]
        out.ray_effective = self.ray_effective[pick]
        return out


class GridAnyAngle:
    """Exact any-angle shortest paths for a disc robot of ``radius`` (metres) on ``grid``.

    Build once per grid and radius and call :meth:`shortest_path` per query (the module
    docstring gives the method). ParameterError for a radius of 0.49 cell or more (use the
    shapely oracle, :func:`anyangle_graph`, there).
    """

    def __init__(self, grid: OccupancyGrid, radius: float = 0.0) -> None:
        if not isinstance(grid, OccupancyGrid):
            raise ParameterError(f"grid: expected an OccupancyGrid, got {type(grid).__name__}")
        radius = float(radius)
        if not (math.isfinite(radius) and radius >= 0.0):
            raise ParameterError(f"radius must be finite and >= 0, got {radius!r}")
        self.grid = grid
        self.radius = radius
        res = grid.resolution
        self._r = radius / res
        self._grow = self._r / math.cos(math.pi / 16.0) if self._r > 0.0 else 0.0
        if self._grow >= _MAX_GROW:
            raise ParameterError(
                f"radius {radius:g} is {self._r:.3g} cells; the grid oracle needs less than 0.49 "
                f"cell (the shapely oracle anyangle_graph handles larger robots)"
            )
        h, w = grid.shape
        self._h, self._w = h, w
        self._stride = w + 2
        self._flat = grid.padded.ravel()
        inner = np.zeros((h + 2, w + 2), dtype=bool)
        inner[1:-1, 1:-1] = grid.occupied
        self._inner_flat = inner.ravel()
        pad = grid.padded
        sw, se, nw, ne = pad[:-1, :-1], pad[:-1, 1:], pad[1:, :-1], pad[1:, 1:]
        self._lattice_counts = sw.astype(np.int8) + se + nw + ne
        pinch = (sw & ne & ~se & ~nw) | (se & nw & ~sw & ~ne)
        self._pinch = pinch
        self._pinch_flat = pinch.ravel()
        corner = self._lattice_counts == 1
        cj, ci = np.nonzero(corner)
        self._corner_xy = np.stack((ci, cj), axis=1).astype(np.float64)
        self._corner_key = (cj * (w + 1) + ci).astype(np.float64)
        west = (sw | nw)[corner]
        south = (sw | se)[corner]
        ax = np.where(west, -1.0, 1.0)
        by = np.where(south, -1.0, 1.0)
        zero = np.zeros(cj.size)
        self._corner_arms = np.stack((ax, zero, zero, by), axis=1)
        self._corner_sign = ax * by
        if self._grow == 0.0:
            self._node_xy = self._corner_xy
            self._node_arms = self._corner_arms
            self._node_key = self._corner_key
            self._node_corner = np.arange(cj.size)
            self._corner_nodes = self._node_corner[:, None]
        else:
            self._build_arc_nodes(ax, by)
        self._cache: list[tuple[NDArray, NDArray] | None] = [None] * len(self._node_xy)
        self._lattice: csr_array | None = None
        self._build_classes()

    def _build_classes(self) -> None:
        """Candidate lookups split by the lines that can be tangent at the item.

        A convex lattice corner is tangent only to lines of angle (mod pi) in [0, pi/2] or in
        [pi/2, pi] (by its occupied quadrant); an arc vertex only to lines within pi/16 of
        ``c·pi/8``. Items are sorted by (class, row, column) so that a cone of directions
        only looks up the classes its lines can have.
        """
        h, w = self._h, self._w
        corner_class = (self._corner_sign > 0).astype(np.int64)
        lo = np.array([0.0, 0.5 * math.pi])
        self._corner_lookup = self._class_lookup(
            corner_class, self._corner_key, (h + 1) * (w + 1), lo, lo + 0.5 * math.pi
        )
        if self._grow == 0.0:
            self._node_lookup = self._corner_lookup
            return
        a = self._node_arms
        line = np.arctan2(a[:, 1] - a[:, 3], a[:, 0] - a[:, 2]) % math.pi
        node_class = np.round(line / (math.pi / 8.0)).astype(np.int64) % 8
        centre = np.arange(8) * (math.pi / 8.0)
        self._node_lookup = self._class_lookup(
            node_class, self._node_key, h * w, centre - math.pi / 16.0, centre + math.pi / 16.0
        )

    @staticmethod
    def _class_lookup(
        cls: NDArray, key: NDArray, size: int, lo: NDArray, hi: NDArray
    ) -> tuple[NDArray, NDArray, int, NDArray, NDArray]:
        """(sorted class keys, item of each sorted position, class stride, class line ranges)."""
        full = cls * float(size) + key
        order = np.argsort(full, kind="stable")
        return full[order], order, size, lo, hi

    def _build_arc_nodes(self, ax: NDArray, by: NDArray) -> None:
        """The 5 vertices of each convex corner's grown quarter arc, with their arms."""
        # The arc spans the quadrant opposite the occupied cell: its start angle.
        start = np.where(
            ax < 0, np.where(by < 0, 0.0, 1.5 * math.pi), np.where(by < 0, 0.5 * math.pi, math.pi)
        )
        phi = start[:, None] + np.arange(5) * (math.pi / 8.0)
        g = self._grow
        xy = self._corner_xy[:, None, :] + g * np.stack((np.cos(phi), np.sin(phi)), axis=-1)
        back = np.empty_like(xy)
        ahead = np.empty_like(xy)
        back[:, 1:] = xy[:, :-1] - xy[:, 1:]
        ahead[:, :-1] = xy[:, 1:] - xy[:, :-1]
        back[:, 0] = np.stack((np.sin(phi[:, 0]), -np.cos(phi[:, 0])), axis=-1)
        ahead[:, 4] = np.stack((-np.sin(phi[:, 4]), np.cos(phi[:, 4])), axis=-1)
        xy = xy.reshape(-1, 2)
        back /= np.hypot(back[..., 0], back[..., 1])[..., None]
        ahead /= np.hypot(ahead[..., 0], ahead[..., 1])[..., None]
        self._node_xy = xy
        self._node_arms = np.concatenate((back, ahead), axis=-1).reshape(-1, 4)
        self._node_corner = np.repeat(np.arange(self._corner_xy.shape[0]), 5)
        cells = np.floor(xy)
        key = cells[:, 1] * self._w + cells[:, 0]
        order = np.argsort(key, kind="stable")
        self._node_xy = xy[order]
        self._node_arms = self._node_arms[order]
        self._node_corner = self._node_corner[order]
        self._node_key = key[order]
        self._corner_nodes = np.empty((self._corner_xy.shape[0], 5), dtype=np.intp)
        rank = np.argsort(self._node_corner, kind="stable")
        self._corner_nodes[:] = rank.reshape(-1, 5)

    # ----------------------------------------------------------------- line of sight

    def _crossings(self, a: NDArray, b: NDArray) -> tuple[NDArray, NDArray, NDArray, NDArray]:
        """Cells entered and lattice points passed by segments not lying on a grid line.

        Returns padded flat cell indices ``(K, n)`` with a validity mask (row 0: the cell
        right after ``a``) and lattice indices ``(Kx, n)`` with a mask.
        """
        s = self._stride
        d = b - a
        cells: list[NDArray] = []
        masks: list[NDArray] = []
        lat_idx = np.zeros((0, a.shape[0]), dtype=np.intp)
        lat_mask = np.zeros((0, a.shape[0]), dtype=bool)
        start = np.empty((2, a.shape[0]))
        for axis in (0, 1):
            u, v, du, dv, bu = a[:, axis], a[:, 1 - axis], d[:, axis], d[:, 1 - axis], b[:, axis]
            start[axis] = np.where(u == np.floor(u), u - (du < 0.0), np.floor(u))
            step = np.sign(du)
            count = np.where(
                step > 0.0,
                np.ceil(bu) - np.floor(u) - 1.0,
                np.where(step < 0.0, np.ceil(u) - np.floor(bu) - 1.0, 0.0),
            )
            k = np.arange(int(max(count.max(initial=0.0), 0.0)), dtype=np.float64)[:, None]
            ok = k < count
            lines = np.where(step > 0.0, np.floor(u) + 1.0, np.ceil(u) - 1.0) + step * k
            with np.errstate(divide="ignore", invalid="ignore"):
                t = np.where(ok, (lines - u) / du, 0.0)
            across = v + t * dv
            near = np.round(across)
            lattice = ok & (np.abs(across - near) <= _TOL)
            across_cell = np.where(lattice, near - (dv < 0.0), np.floor(across))
            line_cell = lines - (step < 0.0)
            if axis == 0:
                flat = (across_cell + 1.0) * s + (line_cell + 1.0)
                lat_idx = np.where(lattice, near * (self._w + 1) + lines, 0.0).astype(np.intp)
                lat_mask = lattice
            else:
                flat = (line_cell + 1.0) * s + (across_cell + 1.0)
            cells.append(np.where(ok, flat, 0.0).astype(np.intp))
            masks.append(ok)
        first = ((start[1] + 1.0) * s + (start[0] + 1.0)).astype(np.intp)[None, :]
        cell = np.concatenate([first, *cells])
        mask = np.concatenate([np.ones_like(first, dtype=bool), *masks])
        return cell, mask, lat_idx, lat_mask

    def _on_line(
        self, a: NDArray, b: NDArray, axis: int
    ) -> tuple[NDArray, NDArray, NDArray, NDArray, NDArray]:
        """Segments along a grid line ``axis`` = const: cells beside each unit piece and pinches.

        Returns flat indices of the cells on both sides ``(K, n)`` each, a mask, and the lattice
        indices of interior lattice points with their mask.
        """
        s = self._stride
        fixed = a[:, 1 - axis]
        lo = np.minimum(a[:, axis], b[:, axis])
        hi = np.maximum(a[:, axis], b[:, axis])
        count = np.ceil(hi) - np.floor(lo)
        k = np.arange(int(count.max(initial=0.0)), dtype=np.float64)[:, None]
        ok = k < count
        piece = np.floor(lo) + k
        inner = (k >= 1.0) & (k < count)
        if axis == 0:
            side_a = fixed * s + (piece + 1.0)
            side_b = (fixed + 1.0) * s + (piece + 1.0)
            lat = fixed * (self._w + 1) + piece
        else:
            side_a = (piece + 1.0) * s + fixed
            side_b = (piece + 1.0) * s + (fixed + 1.0)
            lat = piece * (self._w + 1) + fixed
        zero = np.zeros_like(side_a)
        return (
            np.where(ok, side_a, zero).astype(np.intp),
            np.where(ok, side_b, zero).astype(np.intp),
            ok,
            np.where(inner, lat, zero).astype(np.intp),
            inner,
        )

    def _split(self, a: NDArray, b: NDArray) -> tuple[NDArray, NDArray, NDArray]:
        """Masks of segments along a horizontal line, along a vertical line, and the others."""
        d = b - a
        length = np.abs(d).sum(axis=1) > 0.0
        horiz = length & (d[:, 1] == 0.0) & (a[:, 1] == np.floor(a[:, 1]))
        vert = length & (d[:, 0] == 0.0) & (a[:, 0] == np.floor(a[:, 0]))
        return horiz, vert, length & ~horiz & ~vert

    def _free0(self, a: NDArray, b: NDArray) -> NDArray[np.bool_]:
        """Whether the segments ``a -> b`` (cell units) avoid the occupied interiors and pinches."""
        a = _snap(a)
        b = _snap(b)
        out = np.ones(a.shape[0], dtype=bool)
        if a.shape[0] == 0:
            return out
        horiz, vert, general = self._split(a, b)
        for axis, pick in ((0, horiz), (1, vert)):
            if pick.any():
                side_a, side_b, ok, lat, inner = self._on_line(a[pick], b[pick], axis)
                blocked = (self._flat[side_a] & self._flat[side_b] & ok).any(axis=0)
                blocked |= (self._pinch_flat[lat] & inner).any(axis=0)
                out[pick] = ~blocked
        for pick in self._length_groups(a, b, general):
            cell, mask, lat, lat_mask = self._crossings(a[pick], b[pick])
            blocked = (self._flat[cell] & mask).any(axis=0)
            blocked |= (self._pinch_flat[lat] & lat_mask).any(axis=0)
            out[pick] = ~blocked
        return out

    @staticmethod
    def _length_groups(a: NDArray, b: NDArray, pick: NDArray) -> list[NDArray]:
        """Indices of the picked segments, split by length only where padding would dominate.

        The crossing arrays are ``(K, n)`` with K the longest segment's count: segments are
        sorted by length and cut in two while the padded size exceeds twice the useful one.
        """
        idx = np.flatnonzero(pick)
        if idx.size == 0:
            return []
        span = np.abs(b[idx] - a[idx]).sum(axis=1) + 2.0
        order = np.argsort(span, kind="stable")
        idx, span = idx[order], span[order]
        groups, todo = [], [(0, idx.size)]
        while todo:
            lo, hi = todo.pop()
            useful = span[lo:hi].sum()
            if hi - lo < 64 or (hi - lo) * span[hi - 1] <= 2.0 * useful + 20000.0:
                groups.append(idx[lo:hi])
            else:
                mid = lo + int(np.searchsorted(span[lo:hi], 0.5 * span[hi - 1]))
                mid = min(max(mid, lo + 1), hi - 1)
                todo.extend(((lo, mid), (mid, hi)))
        return groups

    def _visited(self, a: NDArray, b: NDArray) -> tuple[NDArray, NDArray]:
        """Padded flat indices ``(K, n)`` of cells each segment passes through or runs beside."""
        horiz, vert, general = self._split(a, b)
        n = a.shape[0]
        parts: list[tuple[NDArray, NDArray, NDArray]] = []
        for axis, pick in ((0, horiz), (1, vert)):
            if pick.any():
                _, side_b, ok, _, _ = self._on_line(a[pick], b[pick], axis)
                parts.append((np.flatnonzero(pick), side_b, ok))
        if general.any():
            cell, mask, _, _ = self._crossings(a[general], b[general])
            parts.append((np.flatnonzero(general), cell, mask))
        point = ~(horiz | vert | general)
        if point.any():
            c = np.floor(a[point])
            cell = ((c[:, 1] + 1.0) * self._stride + (c[:, 0] + 1.0)).astype(np.intp)[None, :]
            parts.append((np.flatnonzero(point), cell, np.ones_like(cell, dtype=bool)))
        k = max(p[1].shape[0] for p in parts)
        cells = np.zeros((k, n), dtype=np.intp)
        mask = np.zeros((k, n), dtype=bool)
        for idx, cell, ok in parts:
            cells[: cell.shape[0], idx] = cell
            mask[: cell.shape[0], idx] = ok
        return cells, mask

    def _free_grown(self, a: NDArray, b: NDArray) -> NDArray[np.bool_]:
        """Whether the segments avoid the interiors of the grown occupied cells (``r > 0``)."""
        n = a.shape[0]
        out = np.ones(n, dtype=bool)
        if n == 0:
            return out
        cells, mask = self._visited(a, b)
        s = self._stride
        offsets = (np.array([-s, 0, s])[:, None] + np.array([-1, 0, 1])[None, :]).ravel()
        near = (cells[None, :, :] + offsets[:, None, None]).reshape(-1, n)
        valid = np.tile(mask, (9, 1))
        near = np.where(valid, near, 0)
        occ = self._inner_flat[near] & valid
        kk, seg = np.nonzero(occ)
        if seg.size == 0:
            return out
        flat = near[kk, seg]
        centre = np.stack((flat % s - 0.5, flat // s - 0.5), axis=1)
        blocked = self._overlaps(a[seg], b[seg], centre)
        out[np.unique(seg[blocked])] = False
        return out

    def _overlaps(self, a: NDArray, b: NDArray, centre: NDArray) -> NDArray[np.bool_]:
        """Separating-axis test: segment ``a -> b`` meets the open grown cell at ``centre``."""
        g, r = self._grow, self._r
        angles = np.concatenate(([0.0, 0.5 * math.pi], _CHORD_ANGLES))
        axes = np.stack((np.cos(angles), np.sin(angles)), axis=1)
        half = 0.5 * (np.abs(axes[:, 0]) + np.abs(axes[:, 1])) + np.concatenate(
            ([g, g], np.full(8, r))
        )
        pa, pb, pc = a @ axes.T, b @ axes.T, centre @ axes.T
        lo, hi = np.minimum(pa, pb), np.maximum(pa, pb)
        separated = ((hi <= pc - half + _TOL) | (lo >= pc + half - _TOL)).any(axis=1)
        d = b - a
        length = np.hypot(d[:, 0], d[:, 1])
        has = length > 0.0
        m = np.stack((-d[:, 1], d[:, 0]), axis=1) / np.where(has, length, 1.0)[:, None]
        delta = np.abs(
            (np.arctan2(m[:, 1], m[:, 0]) + math.pi / 16.0) % (math.pi / 8.0) - math.pi / 16.0
        )
        reach = 0.5 * (np.abs(m[:, 0]) + np.abs(m[:, 1])) + g * np.cos(delta)
        gap = np.abs(np.einsum("ij,ij->i", a - centre, m))
        separated |= has & (gap >= reach - _TOL)
        return ~separated

    def _free(self, a: NDArray, b: NDArray) -> NDArray[np.bool_]:
        """Line of sight in the configuration space (cell units)."""
        out = self._free0(a, b)
        if self._grow > 0.0 and out.any():
            idx = np.flatnonzero(out)
            out[idx] = self._free_grown(a[idx], b[idx])
        return out

    def is_free(self, point: Sequence[float]) -> bool:
        """Whether a point (metres) lies in the configuration space (touching allowed)."""
        u = self._to_cells(point)
        return bool(self._point_free(u))

    def _point_free(self, u: NDArray) -> bool:
        w, h = self._w, self._h
        m = self._r
        if not (m - _TOL <= u[0] <= w - m + _TOL and m - _TOL <= u[1] <= h - m + _TOL):
            return False
        p = _snap(u)
        ix, iy = p[0] == np.floor(p[0]), p[1] == np.floor(p[1])
        if self._grow > 0.0:
            return bool(self._free_grown(p[None, :], p[None, :])[0])
        x, y = int(np.floor(p[0])), int(np.floor(p[1]))
        pad = self.grid.padded
        if ix and iy:
            return not (self._lattice_counts[y, x] == 4 or self._pinch[y, x])
        if ix:
            return not (pad[y + 1, x] and pad[y + 1, x + 1])
        if iy:
            return not (pad[y, x + 1] and pad[y + 1, x + 1])
        return not pad[y + 1, x + 1]

    def _to_cells(self, point: Sequence[float]) -> NDArray:
        p = np.asarray(point, dtype=np.float64)
        if p.shape != (2,) or not np.isfinite(p).all():
            raise ParameterError(f"point must be a finite (x, y) pair, got {point!r}")
        return (p - np.asarray(self.grid.origin)) / self.grid.resolution

    # ----------------------------------------------------------------- visibility

    @staticmethod
    def _in_rects(
        keys: NDArray,
        stride: int,
        owner: NDArray,
        rects: NDArray,
        shift: NDArray | None = None,
    ) -> tuple[NDArray, NDArray]:
        """Items (sorted ``keys = shift + y·stride + x``) inside inclusive integer rectangles.

        ``rects`` is (q, 4): ``x_lo, x_hi, y_lo, y_hi``; ``shift`` (q,) offsets each one's
        keys (a class block). Returns (owner, position in ``keys``) pairs.
        """
        rows = rects[:, 3] - rects[:, 2] + 1
        rid, pos = _ranges(rows)
        y = rects[rid, 2] + pos
        base = y * stride if shift is None else y * stride + shift[rid]
        lo = np.searchsorted(keys, base + rects[rid, 0], side="left")
        hi = np.searchsorted(keys, base + rects[rid, 1], side="right")
        which, offset = _ranges(hi - lo)
        return owner[rid[which]], lo[which] + offset

    def _lookup(
        self,
        table: tuple[NDArray, NDArray, int, NDArray, NDArray],
        stride: int,
        owner: NDArray,
        rects: NDArray,
        lo: NDArray | None = None,
        hi: NDArray | None = None,
    ) -> tuple[NDArray, NDArray]:
        """Items of the classes whose tangent lines meet each rectangle's cone ``[lo, hi]``.

        Without a cone every class is looked up. Returns (owner, item) pairs.
        """
        keys, order, size, c_lo, c_hi = table
        n_cls = c_lo.size
        if lo is None or hi is None:
            ok = np.ones((rects.shape[0], n_cls), dtype=bool)
        else:
            ok = np.zeros((rects.shape[0], n_cls), dtype=bool)
            for k in (-2.0, -1.0, 0.0, 1.0, 2.0):
                start = np.maximum(lo[:, None], c_lo[None, :] + k * math.pi)
                end = np.minimum(hi[:, None], c_hi[None, :] + k * math.pi)
                ok |= start <= end + 1e-9
        rid, cls = np.nonzero(ok)
        own, pos = self._in_rects(keys, stride, owner[rid], rects[rid], cls * float(size))
        return own, order[pos]

    def _exit(self, o: NDArray, direction: NDArray, win: NDArray) -> tuple[NDArray, NDArray]:
        """Where rays from ``o`` leave their lattice windows ``x0, x1, y0, y1``, and whether
        through a side on the grid's border (the outside is wall: such rays are closed)."""
        dx, dy = direction[:, 0], direction[:, 1]
        with np.errstate(divide="ignore", invalid="ignore"):
            tx = np.where(
                dx > 0,
                (win[:, 1] - o[:, 0]) / dx,
                np.where(dx < 0, (win[:, 0] - o[:, 0]) / dx, np.inf),
            )
            ty = np.where(
                dy > 0,
                (win[:, 3] - o[:, 1]) / dy,
                np.where(dy < 0, (win[:, 2] - o[:, 1]) / dy, np.inf),
            )
        via_x = tx <= ty
        via_y = ty <= tx
        end = o + np.minimum(tx, ty)[:, None] * direction
        end[:, 0] = np.where(via_x, np.where(dx > 0, win[:, 1], win[:, 0]), end[:, 0])
        end[:, 1] = np.where(via_y, np.where(dy > 0, win[:, 3], win[:, 2]), end[:, 1])
        border_x = ((dx > 0) & (win[:, 1] == self._w)) | ((dx < 0) & (win[:, 0] == 0))
        border_y = ((dy > 0) & (win[:, 3] == self._h)) | ((dy < 0) & (win[:, 2] == 0))
        return end, (via_x & border_x) | (via_y & border_y)

    def _sector_rows(
        self,
        origins: NDArray,
        dirs: _Directions,
        win_all: NDArray,
        prev_all: NDArray,
        shrink: int,
        strip: tuple[float, float],
    ) -> tuple[NDArray, NDArray, NDArray, NDArray]:
        """Row rectangles covering the new ring of each window inside its open directions.

        The open intervals (and isolated open rays) of ``dirs`` are cones from the origin,
        widened by a hair; each is cut by the rows of items (lattice points, ``strip`` =
        (-0.5, 0.5), or cells, (0, 1), with ``shrink`` = 1 on the window's upper bounds) and
        each row keeps the items within the x-range of the cone over the strip, clipped to the
        ring. Returns (owner, rects ``x_lo, x_hi, y, y``, the cone's angles ``lo``, ``hi``);
        a cone may list an item twice.
        """
        nxt = dirs.following()
        idx = np.arange(dirs.owner.size)
        prev_open = np.empty_like(dirs.interval_open)
        prev_open[nxt] = dirs.interval_open
        lone = dirs.ray_effective & ~dirs.interval_open & ~prev_open
        upper = np.where(nxt <= idx, dirs.angle[nxt] + _TWO_PI, dirs.angle[nxt])
        # Runs of consecutive open intervals within one quadrant make one cone each.
        opened = dirs.interval_open
        quadrant = np.floor((0.5 * (dirs.angle + upper) + math.pi) / (0.5 * math.pi))
        after = np.zeros(idx.size, dtype=bool)
        after[1:] = (
            opened[:-1] & (dirs.owner[1:] == dirs.owner[:-1]) & (quadrant[1:] == quadrant[:-1])
        )
        first = opened & ~after
        run = np.cumsum(first) - 1
        last = np.zeros(int(first.sum()), dtype=np.intp)
        last[run[opened]] = idx[opened]
        begin = idx[first]
        owner = np.concatenate((dirs.owner[begin], dirs.owner[lone]))
        lo_angle = np.concatenate((dirs.angle[begin], dirs.angle[lone])) - 1e-9
        hi_angle = np.concatenate((upper[last], dirs.angle[lone])) + 1e-9
        if owner.size == 0:
            empty = np.zeros(0)
            return owner, np.zeros((0, 4), dtype=np.int64), empty, empty
        o = origins[owner]
        d1 = np.stack((np.cos(lo_angle), np.sin(lo_angle)), axis=1)
        d2 = np.stack((np.cos(hi_angle), np.sin(hi_angle)), axis=1)
        box = win_all[owner].astype(np.float64)
        ys = [o[:, 1], self._exit(o, d1, win_all[owner])[0][:, 1]]
        ys.append(self._exit(o, d2, win_all[owner])[0][:, 1])
        for cx, cy in ((0, 2), (1, 2), (0, 3), (1, 3)):
            c = np.stack((box[:, cx], box[:, cy]), axis=1) - o
            inside = (d1[:, 0] * c[:, 1] - d1[:, 1] * c[:, 0] >= 0) & (
                c[:, 0] * d2[:, 1] - c[:, 1] * d2[:, 0] >= 0
            )
            ys.append(np.where(inside, box[:, cy], o[:, 1]))
        y_lo = np.min(ys, axis=0)
        y_hi = np.max(ys, axis=0)
        item = win_all[owner] - np.array([0, shrink, 0, shrink])
        inner = prev_all[owner] - np.array([0, shrink, 0, shrink])
        first = np.maximum(np.ceil(y_lo - strip[1]) - 1, item[:, 2]).astype(np.int64)
        last = np.minimum(np.floor(y_hi - strip[0]) + 1, item[:, 3]).astype(np.int64)
        sec, pos = _ranges(last - first + 1)
        row = first[sec] + pos
        xs_lo, xs_hi = [], []
        for off in strip:
            dy = row + off - o[sec, 1]
            a, b = d1[sec], d2[sec]
            lo = np.full(row.size, -np.inf)
            hi = np.full(row.size, np.inf)
            with np.errstate(divide="ignore", invalid="ignore"):
                lim1 = a[:, 0] * dy / a[:, 1]
                lim2 = dy * b[:, 0] / b[:, 1]
            hi = np.where(a[:, 1] > 0, np.minimum(hi, lim1), hi)
            lo = np.where(a[:, 1] < 0, np.maximum(lo, lim1), lo)
            lo = np.where(b[:, 1] > 0, np.maximum(lo, lim2), lo)
            hi = np.where(b[:, 1] < 0, np.minimum(hi, lim2), hi)
            empty = ((a[:, 1] == 0) & (a[:, 0] * dy < 0)) | ((b[:, 1] == 0) & (-dy * b[:, 0] < 0))
            empty |= lo > hi
            xs_lo.append(np.where(empty, np.inf, lo + o[sec, 0]))
            xs_hi.append(np.where(empty, -np.inf, hi + o[sec, 0]))
        x_lo = np.minimum(xs_lo[0], xs_lo[1])
        x_hi = np.maximum(xs_hi[0], xs_hi[1])
        apex = (o[sec, 1] >= row + strip[0]) & (o[sec, 1] <= row + strip[1])
        x_lo = np.where(apex, np.minimum(x_lo, o[sec, 0]), x_lo)
        x_hi = np.where(apex, np.maximum(x_hi, o[sec, 0]), x_hi)
        keep = x_lo <= x_hi
        sec, row, x_lo, x_hi = sec[keep], row[keep], x_lo[keep], x_hi[keep]
        if shrink:
            lo_i, hi_i = np.floor(x_lo), np.floor(x_hi)
        else:
            lo_i, hi_i = np.ceil(x_lo - _TOL), np.floor(x_hi + _TOL)
        lo_i = np.maximum(lo_i, item[sec, 0]).astype(np.int64)
        hi_i = np.minimum(hi_i, item[sec, 1]).astype(np.int64)
        mid_row = (row >= inner[sec, 2]) & (row <= inner[sec, 3])
        left_hi = np.where(mid_row, np.minimum(hi_i, inner[sec, 0] - 1), hi_i)
        right_lo = np.maximum(lo_i, inner[sec, 1] + 1)
        rects = np.concatenate(
            (
                np.stack((lo_i, left_hi, row, row), axis=1),
                np.stack((right_lo, hi_i, row, row), axis=1)[mid_row],
            )
        )
        owners = np.concatenate((owner[sec], owner[sec][mid_row]))
        cone_lo = np.concatenate((lo_angle[sec], lo_angle[sec][mid_row]))
        cone_hi = np.concatenate((hi_angle[sec], hi_angle[sec][mid_row]))
        ok = rects[:, 0] <= rects[:, 1]
        return owners[ok], rects[ok], cone_lo[ok], cone_hi[ok]

    def _seen(
        self,
        origins: NDArray,
        owner: NDArray,
        target: NDArray,
        inside: NDArray,
        prev: NDArray | None,
    ) -> NDArray[np.bool_]:
        """Line of sight (no grown cells) from ``origins[owner]`` to ``target``.

        For targets flagged ``inside`` (their direction lies in an open interval of the
        previous window, whose rays all leave it free) only the part beyond that window is
        tested.
        """
        o = origins[owner]
        begin = o.copy()
        if prev is not None and inside.any():
            idx = np.flatnonzero(inside)
            begin[idx] = self._exit(o[idx], target[idx] - o[idx], prev[owner[idx]])[0]
        return self._free0(begin, target)

    def _rays_open(
        self,
        origins: NDArray,
        owner: NDArray,
        direction: NDArray,
        win: NDArray,
        prev: NDArray | None,
        prefix: NDArray,
    ) -> NDArray[np.bool_]:
        """Whether rays from ``origins[owner]`` along ``direction`` leave window ``win`` free.

        Rays flagged in ``prefix`` are known to leave the previous window ``prev`` free, so
        only their part between the two windows is tested.
        """
        o = origins[owner]
        end, closed = self._exit(o, direction, win)
        begin = o.copy()
        if prev is not None and prefix.any():
            idx = np.flatnonzero(prefix)
            begin[idx] = self._exit(o[idx], direction[idx], prev[idx])[0]
        out = ~closed
        if out.any():
            idx = np.flatnonzero(out)
            out[idx] = self._free0(begin[idx], end[idx])
        return out

    @staticmethod
    def _cone(cone: NDArray | None, owner: NDArray, d: NDArray) -> NDArray[np.bool_]:
        """Directions along lines tangent at each origin's vertex (all without ``cone``)."""
        if cone is None:
            return np.ones(owner.size, dtype=bool)
        return _tangent(d, cone[owner])

    def _candidates(
        self,
        cone: NDArray | None,
        dirs: _Directions | None,
        owner: NDArray,
        d: NDArray,
        shape_test: Callable[[NDArray, NDArray], NDArray],
        shape: NDArray,
    ) -> tuple[NDArray[np.bool_], NDArray[np.bool_]]:
        """Which candidates (offsets ``d`` from their owners' origins) pass the cone, their
        own test (``shape_test(d, shape)``, e.g. grazing or tangent), a non-zero length and,
        with ``dirs``, its accepted directions; and which of them lie inside its open
        sectors."""
        keep = self._cone(cone, owner, d)
        keep[keep] = shape_test(d[keep], shape[keep])
        keep &= np.abs(d).sum(axis=1) > 1e-9
        inside = np.zeros(owner.size, dtype=bool)
        if dirs is not None:
            keep[keep] = dirs.accept(owner[keep], np.arctan2(d[keep, 1], d[keep, 0]))
            inside[keep] = dirs.inside_open(owner[keep], np.arctan2(d[keep, 1], d[keep, 0]))
        return keep, inside

    def _border_points(self, owner: NDArray, win: NDArray) -> tuple[NDArray, NDArray]:
        """Window corners and border lattice points where an obstacle edge meets the border.

        Only there can a ray's first hit slide out of the window, so these (with the visible
        grazing corners) split the directions into intervals of equal exit status.
        """
        x0, x1, y0, y1 = win.T
        pad = self.grid.padded
        parts_o = [np.repeat(owner, 4)]
        corners = np.stack((x0, y0, x1, y0, x0, y1, x1, y1), axis=1).reshape(-1, 2)
        parts_xy = [corners.astype(np.float64)]
        # Along each side, the inside cells next to it: (first, count, fixed, horizontal).
        for first, count, fixed, horizontal in (
            (x0 + 1, x1 - x0 - 1, y0, True),
            (x0 + 1, x1 - x0 - 1, y1 - 1, True),
            (y0 + 1, y1 - y0 - 1, x0, False),
            (y0 + 1, y1 - y0 - 1, x1 - 1, False),
        ):
            rid, pos = _ranges(count)
            along = first[rid] + pos
            at = fixed[rid]
            if horizontal:
                change = pad[at + 1, along] != pad[at + 1, along + 1]
                border = y0[rid] if fixed is y0 else y1[rid]
                xy = np.stack((along, border), axis=1)
            else:
                change = pad[along, at + 1] != pad[along + 1, at + 1]
                border = x0[rid] if fixed is x0 else x1[rid]
                xy = np.stack((border, along), axis=1)
            parts_o.append(owner[rid[change]])
            parts_xy.append(xy[change].astype(np.float64))
        return np.concatenate(parts_o), np.concatenate(parts_xy)

    def _visible(self, origins: NDArray, arms: NDArray | None) -> tuple[NDArray, NDArray, NDArray]:
        """Nodes seen from each origin (cell units) on lines tangent at the node.

        With ``arms`` (m, 4) the line must also be tangent at the origin's vertex. Returns
        ``(owner, node, length)``.
        """
        cone = arms
        m = origins.shape[0]
        w, h = self._w, self._h
        arc = self._grow > 0.0
        fx = np.floor(origins[:, 0]).astype(np.int64)
        fy = np.floor(origins[:, 1]).astype(np.int64)
        found: list[tuple[NDArray, NDArray, NDArray]] = []
        active = np.arange(m)
        dirs: _Directions | None = None
        prev: NDArray | None = None
        half = _FIRST_WINDOW
        while active.size:
            win = np.stack(
                (
                    np.maximum(0, fx[active] - half),
                    np.minimum(w, fx[active] + 1 + half),
                    np.maximum(0, fy[active] - half),
                    np.minimum(h, fy[active] + 1 + half),
                ),
                axis=1,
            )
            win_all = np.zeros((m, 4), dtype=np.int64)
            win_all[active] = win
            # Convex corners of the new ring: the critical directions (and nodes for r = 0).
            if dirs is None:
                c_own, c_id = self._lookup(self._corner_lookup, w + 1, active, win)
            else:
                r_own, rects, lo, hi = self._sector_rows(
                    origins, dirs, win_all, prev, 0, (-0.5, 0.5)
                )
                c_own, c_id = self._lookup(self._corner_lookup, w + 1, r_own, rects, lo, hi)

            d = self._corner_xy[c_id] - origins[c_own]
            keep, c_inside = self._candidates(
                cone, dirs, c_own, d, _grazing, self._corner_sign[c_id]
            )
            c_own, c_id, d, c_inside = c_own[keep], c_id[keep], d[keep], c_inside[keep]
            if not arc:
                seen = self._seen(origins, c_own, self._corner_xy[c_id], c_inside, prev)
                c_own, c_id, d = c_own[seen], c_id[seen], d[seen]
                found.append((c_own, c_id, np.hypot(d[:, 0], d[:, 1])))
            else:
                if dirs is None:
                    n_own, n_id = self._lookup(
                        self._node_lookup, w, active, win - np.array([0, 1, 0, 1])
                    )
                else:
                    r_own, rects, lo, hi = self._sector_rows(
                        origins, dirs, win_all, prev, 1, (0.0, 1.0)
                    )
                    n_own, n_id = self._lookup(self._node_lookup, w, r_own, rects, lo, hi)

                dn = self._node_xy[n_id] - origins[n_own]
                keep, n_inside = self._candidates(
                    cone, dirs, n_own, dn, _tangent, self._node_arms[n_id]
                )
                n_own, n_id, dn, n_inside = n_own[keep], n_id[keep], dn[keep], n_inside[keep]
                target = self._node_xy[n_id]
                # One line-of-sight pass for the corners and the nodes of the ring.
                seen = self._seen(
                    origins,
                    np.concatenate((c_own, n_own)),
                    np.concatenate((self._corner_xy[c_id], target)),
                    np.concatenate((c_inside, n_inside)),
                    prev,
                )
                ok = seen[c_own.size :]
                seen = seen[: c_own.size]
                c_own, c_id, d = c_own[seen], c_id[seen], d[seen]
                if ok.any():
                    idx = np.flatnonzero(ok)
                    ok[idx] = self._free_grown(origins[n_own[idx]], target[idx])
                found.append((n_own[ok], n_id[ok], np.hypot(dn[ok, 0], dn[ok, 1])))
            c_angle = np.arctan2(d[:, 1], d[:, 0])
            # The critical directions of this window and which of them stay open.
            b_own, b_xy = self._border_points(active, win)
            db = b_xy - origins[b_own]
            b_angle = np.arctan2(db[:, 1], db[:, 0])
            keep = self._cone(cone, b_own, db)
            if dirs is not None:
                keep &= dirs.accept(b_own, b_angle)
            parts = [
                (
                    b_own[keep],
                    b_angle[keep],
                    np.zeros(int(keep.sum()), np.int8),
                    np.zeros(int(keep.sum()), bool),
                    np.full((int(keep.sum()), 2), np.nan),
                    np.zeros(int(keep.sum()), bool),
                ),
                (
                    c_own,
                    c_angle,
                    np.ones(c_own.size, np.int8),
                    np.ones(c_own.size, bool),
                    self._corner_xy[c_id],
                    c_inside,
                ),
            ]
            if dirs is None:
                base = [0.0, 0.5 * math.pi, math.pi, -0.5 * math.pi]
                own = np.repeat(active, 4)
                ang = np.tile(base, active.size)
                if cone is not None:
                    # The lines of the origin's two arms bound its tangent cone.
                    a = arms[active]
                    ax, ay, bx, by = a[:, 0], a[:, 1], a[:, 2], a[:, 3]
                    xs = np.stack((ax, -ax, bx, -bx), axis=1).ravel()
                    ys = np.stack((ay, -ay, by, -by), axis=1).ravel()
                    own = np.concatenate((own, np.repeat(active, 4)))
                    ang = np.concatenate((ang, np.arctan2(ys, xs)))
                parts.append(
                    (
                        own,
                        ang,
                        np.zeros(own.size, np.int8),
                        np.zeros(own.size, bool),
                        np.full((own.size, 2), np.nan),
                        np.zeros(own.size, bool),
                    )
                )
            else:
                parts.append(
                    (
                        dirs.owner,
                        dirs.angle,
                        dirs.kind,
                        dirs.ray_open & (dirs.kind == 1),
                        dirs.target,
                        np.ones(dirs.owner.size, bool),
                    )
                )
            new = _Directions(
                m,
                np.concatenate([p[0] for p in parts]),
                np.concatenate([p[1] for p in parts]),
                np.concatenate([p[2] for p in parts]),
                np.concatenate([p[3] for p in parts]),
                np.concatenate([p[4] for p in parts]),
                np.concatenate([p[5] for p in parts]),
            )
            nxt = new.following()
            lo_ang = new.angle
            hi_ang = np.where(nxt <= np.arange(nxt.size), new.angle[nxt] + _TWO_PI, new.angle[nxt])
            mid = 0.5 * (lo_ang + hi_ang)
            mid = np.where(mid > math.pi, mid - _TWO_PI, mid)
            md = np.stack((np.cos(mid), np.sin(mid)), axis=1)
            test = self._cone(cone, new.owner, md)
            prefix_mid = np.zeros(new.owner.size, dtype=bool)
            if dirs is not None:
                test &= dirs.accept(new.owner, mid)
                prefix_mid[test] = dirs.inside_open(new.owner[test], mid[test])
            idx = np.flatnonzero(test)
            owners = new.owner[idx]
            new.interval_open[idx] = self._rays_open(
                origins,
                owners,
                md[idx],
                win_all[owners],
                None if prev is None else prev[owners],
                prefix_mid[idx],
            )
            # The exact ray through a grazing corner beside an open interval is open (the
            # limit of free rays, touching the corner); between two closed intervals it is
            # tested, for lines that pass exactly between two corners.
            before = np.empty_like(new.interval_open)
            before[nxt] = new.interval_open
            ray = new.ray_open & (new.kind == 1)
            beside = new.interval_open | before
            new.ray_open = ray & beside
            idx = np.flatnonzero(ray & ~beside)
            if idx.size:
                owners = new.owner[idx]
                new.ray_open[idx] = self._rays_open(
                    origins,
                    owners,
                    new.target[idx] - origins[owners],
                    win_all[owners],
                    None if prev is None else prev[owners],
                    new.prefix[idx],
                )
            new.finish()
            full = (win[:, 0] == 0) & (win[:, 1] == w) & (win[:, 2] == 0) & (win[:, 3] == h)
            alive_flags = np.zeros(m, dtype=bool)
            alive_flags[active] = ~full
            any_open = np.zeros(m, dtype=bool)
            any_open[new.owner[new.interval_open | new.ray_open]] = True
            alive_flags &= any_open
            if prev is None:
                prev = np.zeros((m, 4), dtype=np.int64)
            prev[active] = win
            active = np.flatnonzero(alive_flags)
            dirs = new.subset(alive_flags) if active.size else None
            half *= _GROWTH
        owner = np.concatenate([f[0] for f in found])
        node = np.concatenate([f[1] for f in found])
        length = np.concatenate([f[2] for f in found])
        return owner, node, length

    def _batch(self, u: int, heap: list[tuple[float, int]]) -> NDArray:
        """``u`` and up to ``_BATCH - 1`` other nodes without visibility lists, likely next.

        First the open list nearest its top, then the nodes of the corners around ``u`` (the
        search usually runs on along them): computing many at once shares the NumPy call
        overhead, which dominates small batches.
        """
        picked = [u]
        for _, v in heap[: _SCAN * _BATCH]:
            if len(picked) >= _BATCH:
                break
            if self._cache[v] is None:
                picked.append(v)
        if len(picked) < _BATCH:
            corner = self._corner_xy[self._node_corner[u]]
            x, y = int(corner[0]), int(corner[1])
            span = _BATCH_SPAN
            rect = np.array([[x - span, x + span, y - span, y + span]])
            _, near = self._lookup(self._corner_lookup, self._w + 1, np.zeros(1, np.intp), rect)
            nodes = self._corner_nodes[near].ravel().tolist()
            picked.extend(v for v in nodes if self._cache[v] is None)
        return np.array(list(dict.fromkeys(picked))[:_BATCH], dtype=np.intp)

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
                x, y = int(np.floor(g[0] + ox * 2 * _TOL)), int(np.floor(g[1] + oy * 2 * _TOL))
                candidates.append((min(max(x, 0), w - 1), min(max(y, 0), self._h - 1)))
        cell = next(((x, y) for x, y in candidates if not self.grid.occupied[y, x]), candidates[0])
        x, y = cell
        sources = [j * (w + 1) + i for i in (x, x + 1) for j in (y, y + 1)]
        sources = [s for s in sources if not self._pinch.ravel()[s]]
        dist = dijkstra(self._lattice_graph(), directed=False, indices=sources, min_only=True)
        corner = self._corner_xy[self._node_corner]
        lattice = dist[(corner[:, 1] * (w + 1) + corner[:, 0]).astype(np.intp)]
        bound = (lattice - _GOAL_SLACK) / _KAPPA - self._grow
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
                if (arrive[0] * leave[1] - arrive[1] * leave[0]) * bend >= -_TANGENT_TOL:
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
            taut = (arrive[0] * leave[:, 1] - arrive[1] * leave[:, 0]) * bend >= -_TANGENT_TOL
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
    if not shapes and radius / grid.resolution / math.cos(math.pi / 16.0) < _MAX_GROW:
        return grid_anyangle(grid, radius).shortest_path(start, goal)
    boxes = np.concatenate((grid.blocked_rectangles(), _pinch_squares(grid)))
    geoms = list(shapes)
    if boxes.size:
        geoms.append(
            shapely.union_all(shapely.box(boxes[:, 0], boxes[:, 1], boxes[:, 2], boxes[:, 3]))
        )
    graph = VisibilityGraph(geoms, radius=radius, bounds=grid.bounds)
    return graph.shortest_path(start, goal)
