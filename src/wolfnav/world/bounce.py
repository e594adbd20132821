"""Bouncing: a translating shape that reflects off the walls and the static obstacles.

A bouncing shape moves in straight lines at constant speed; when it would touch something
static (a wall of the bounds, a static circle, rectangle or polygon, an occupied cell of the
world's grid) its velocity is reflected about the contact normal, like a billiard ball
without spin. The shape itself takes part exactly, without rotating: a circle by its disc,
a rectangle or polygon by its edges and vertices (vertex on edge, either way round). The
path is a piecewise-linear function of time, computed event by event from t = 0
(:func:`bounce_loops`) and stored as the times, offsets and velocities after each
reflection; :class:`Track` extends it on demand (recomputing from t = 0, so every query of
a time sees the same events whatever was asked before).

Exact simultaneous contacts (a corner) reflect about each normal in turn. A shape that fits
exactly between parallel obstacles and pushes into them slides along them; one pinched
between obstacles meeting at a sharp angle (more than 64 reflections at one instant) stops.
Moving shapes do not bounce off each other.
"""

from __future__ import annotations

import math
from collections.abc import Sequence

import numpy as np

from wolfnav._jit import jit
from wolfnav.errors import ParameterError
from wolfnav.world._util import fmt, readonly
from wolfnav.world.geometry import Circle, Polygon, Rectangle, Shape
from wolfnav.world.maps.grid import OccupancyGrid

__all__ = ["MAX_BOUNCES", "Arena", "Track", "body_arrays", "box_body"]

BBox = tuple[float, float, float, float]

# The most reflections one track may hold: more within an episode means a shape rattling
# in a gap barely wider than itself, and a track of this size is 4 MB.
MAX_BOUNCES = 100_000
# Reflections at one instant before the shape counts as pinched (slides or stops): between
# two obstacles at an angle a the reflections end after about pi / a of them.
_WEDGE = 64
_INF = math.inf


def _ccw_edges(points: np.ndarray) -> np.ndarray:
    """The closed ring's edges ``[x1, y1, x2, y2]`` (k, 4), counter-clockwise: the outside
    of the polygon is on the right of each edge."""
    x, y = points[:, 0], points[:, 1]
    area2 = float(np.sum(x * np.roll(y, -1) - np.roll(x, -1) * y))
    ring = points if area2 > 0 else points[::-1]
    return np.hstack([ring, np.roll(ring, -1, axis=0)])


def body_arrays(shape: Shape | None, point: np.ndarray | None = None) -> tuple[np.ndarray, ...]:
    """The moving shape as the kernels take it: discs (k, 3) and outward edges (e, 4).

    A circle is one disc, a rectangle or polygon its counter-clockwise edges, and with
    ``shape`` None the point ``point`` is a disc of radius 0."""
    if shape is None:
        assert point is not None
        return np.array([[float(point[0]), float(point[1]), 0.0]]), np.empty((0, 4))
    if isinstance(shape, Circle):
        disc = np.array([[float(shape.center[0]), float(shape.center[1]), shape.radius]])
        return disc, np.empty((0, 4))
    points = shape.corners() if isinstance(shape, Rectangle) else shape.points
    return np.empty((0, 3)), np.ascontiguousarray(_ccw_edges(np.asarray(points, dtype=float)))


def box_body(extent: BBox) -> tuple[np.ndarray, ...]:
    """A box ``(xmin, ymin, xmax, ymax)`` (a point when both sides are 0) as a body."""
    x0, y0, x1, y1 = extent
    if x0 == x1 and y0 == y1:
        return body_arrays(None, np.array([x0, y0]))
    corners = np.array([[x0, y0], [x1, y0], [x1, y1], [x0, y1]], dtype=float)
    return np.empty((0, 3)), np.hstack([corners, np.roll(corners, -1, axis=0)])


class Arena:
    """What a bouncing shape reflects off: the walls of ``bounds``, static ``shapes`` and the
    occupied cells of ``grid`` (merged into rectangles), as discs, one-sided edges (the free
    side on the right) and their end points."""

    def __init__(
        self, bounds: BBox, shapes: Sequence[Shape] = (), grid: OccupancyGrid | None = None
    ) -> None:
        xmin, ymin, xmax, ymax = bounds
        # Clockwise: the inside of the bounds is on the right of each wall.
        walls = np.array([[xmin, ymax], [xmax, ymax], [xmax, ymin], [xmin, ymin]], dtype=float)
        edges = [np.hstack([walls, np.roll(walls, -1, axis=0)])]
        discs = []
        for shape in shapes:
            if isinstance(shape, Circle):
                discs.append([float(shape.center[0]), float(shape.center[1]), shape.radius])
            elif isinstance(shape, Rectangle):
                edges.append(_ccw_edges(shape.corners()))
            elif isinstance(shape, Polygon):
                edges.append(_ccw_edges(np.asarray(shape.points, dtype=float)))
        if grid is not None:  # each merged rectangle's four edges, counter-clockwise
            x0, y0, x1, y1 = grid.blocked_rectangles().T
            corners = np.stack([[x0, y0], [x1, y0], [x1, y1], [x0, y1]]).transpose(2, 0, 1)
            ring = np.concatenate([corners, np.roll(corners, -1, axis=1)], axis=2)
            edges.append(ring.reshape(-1, 4))
        self.bounds = bounds
        # Writable (a read-only array is another type to Numba: another compile).
        self.circles = np.array(discs, dtype=float).reshape(-1, 3)
        self.segments = np.ascontiguousarray(np.concatenate(edges))
        self.points = np.ascontiguousarray(self.segments[:, :2])
        scale = max(1.0, *(abs(v) for v in bounds))
        self.tol = 1e-9 * scale
        self.grid, self.starts, self.items = _buckets(self.circles, self.segments, self.points)


def _buckets(
    circles: np.ndarray, segments: np.ndarray, points: np.ndarray
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """A uniform grid of buckets over the primitives, about one primitive per bucket (at
    most 1024 a side): ``grid`` = (x0, y0, cell x, cell y, columns, rows) and, per kind
    (circles, segments, points), ``starts[k, b]:starts[k, b + 1]`` the slice of
    ``items[k]`` that lists the primitives whose boxes meet bucket b."""
    boxes = [
        (circles[:, :2] - circles[:, 2:], circles[:, :2] + circles[:, 2:]),
        (
            np.minimum(segments[:, :2], segments[:, 2:]),
            np.maximum(segments[:, :2], segments[:, 2:]),
        ),
        (points, points),
    ]
    lo = np.min([b[0].min(axis=0) for b in boxes if b[0].size], axis=0)
    hi = np.max([b[1].max(axis=0) for b in boxes if b[1].size], axis=0)
    side = int(min(max(math.isqrt(segments.shape[0]), 1), 1024))
    cell = np.maximum((hi - lo) / side, 1e-9 * max(1.0, float(np.abs(hi).max())))
    grid = np.array([lo[0], lo[1], cell[0], cell[1], side, side], dtype=float)
    buckets = side * side
    lists = []
    for low, high in boxes:
        i0 = np.clip(np.floor((low - lo) / cell).astype(np.intp), 0, side - 1)
        i1 = np.clip(np.floor((high - lo) / cell).astype(np.intp), 0, side - 1)
        width = i1[:, 0] - i0[:, 0] + 1
        count = width * (i1[:, 1] - i0[:, 1] + 1)
        owner = np.repeat(np.arange(low.shape[0], dtype=np.intp), count)
        local = np.arange(owner.size, dtype=np.intp) - np.repeat(np.cumsum(count) - count, count)
        bucket = (i0[owner, 1] + local // width[owner]) * side + i0[owner, 0] + local % width[owner]
        order = np.argsort(bucket, kind="stable")
        start = np.zeros(buckets + 1, dtype=np.intp)
        start[1:] = np.cumsum(np.bincount(bucket, minlength=buckets))
        lists.append((start, owner[order]))
    longest = max(items.size for _, items in lists)
    starts = np.stack([start for start, _ in lists])
    items = np.zeros((3, max(longest, 1)), dtype=np.intp)
    for k, (_, kind_items) in enumerate(lists):
        items[k, : kind_items.size] = kind_items
    return grid, starts, items


class Track:
    """The piecewise-linear path of one bouncing shape: ``velocity`` from its t = 0 place,
    reflected off ``arena``; ``body`` is :func:`body_arrays` of the shape at t = 0, and
    ``where`` (``"obstacles[2].motion"``) names it in the error of a rattling shape.

    :meth:`covering` returns the events (times (n,), offsets (n, 2), velocities (n, 2)) up
    to at least a time; row k holds from ``times[k]`` until the next row's time.
    """

    def __init__(
        self, velocity: np.ndarray, body: tuple[np.ndarray, ...], arena: Arena, where: str = ""
    ) -> None:
        self._v = np.array(velocity, dtype=float)
        self._disc = np.ascontiguousarray(body[0], dtype=float)
        self._edges = np.ascontiguousarray(body[1], dtype=float)
        self._arena = arena
        self._field = f"{where}.bounce" if where else "bounce"
        start = (np.zeros(1), np.zeros((1, 2)), self._v.reshape(1, 2).copy())
        # (events, the time they are complete to), replaced whole: a reader sees old or new.
        self._state: tuple[tuple[np.ndarray, np.ndarray, np.ndarray], float] = (start, -1.0)

    def covering(self, t: float) -> tuple[tuple[np.ndarray, np.ndarray, np.ndarray], float]:
        """The events up to at least time ``t`` and the time they are complete to (inf once
        the shape has stopped). ParameterError when that takes more than ``MAX_BOUNCES``."""
        state = self._state
        if t <= state[1]:
            return state
        if math.isnan(t):
            raise ParameterError("t: expected a time in seconds, got nan")
        horizon = max(float(t), 2.0 * state[1], 1.0)
        events = self._compute(horizon)
        if events is None and horizon > t:
            horizon = float(t)
            events = self._compute(horizon)
        if events is None:
            raise ParameterError(
                f"{self._field}: expected at most {MAX_BOUNCES} reflections within "
                f"{fmt(horizon)} s, "
                "got more (the shape rattles in a gap barely wider than itself); give it room "
                "or slow it down"
            )
        if not np.any(events[2][-1]):
            horizon = _INF  # stopped: nothing happens after the last event
        self._state = (events, horizon)
        return self._state

    def _compute(self, horizon: float) -> tuple[np.ndarray, np.ndarray, np.ndarray] | None:
        """The events up to ``horizon``, or None when there are more than ``MAX_BOUNCES``."""
        a = self._arena
        size = 256
        while True:
            times, offs, vels = np.empty(size), np.empty((size, 2)), np.empty((size, 2))
            count = bounce_loops(
                self._v, self._disc, self._edges, a.circles, a.segments, a.points,
                a.grid, a.starts, a.items, horizon, a.tol, times, offs, vels,
            )  # fmt: skip
            if count > 0:
                return readonly(times[:count]), readonly(offs[:count]), readonly(vels[:count])
            if size > MAX_BOUNCES:
                return None
            size = min(4 * size, MAX_BOUNCES + 1)


@jit
def _disc_hit(
    ox: float, oy: float, dx: float, dy: float, cx: float, cy: float, radius: float
) -> tuple[float, float, float]:
    """First t >= 0 at which ``o + d·t`` is ``radius`` from ``c`` while approaching it,
    with the normal (from c); inf if never."""
    wx, wy = ox - cx, oy - cy
    b = wx * dx + wy * dy
    a = dx * dx + dy * dy
    if b >= -1e-12 * math.sqrt(a) * max(radius, math.sqrt(wx * wx + wy * wy)):
        return _INF, 0.0, 0.0
    c = wx * wx + wy * wy - radius * radius
    if c <= 0.0:
        t = 0.0
    else:
        disc = b * b - a * c
        if disc < 0.0:
            return _INF, 0.0, 0.0
        t = c / (-b + math.sqrt(disc))
    px, py = wx + dx * t, wy + dy * t
    norm = math.hypot(px, py)
    if norm == 0.0:
        speed = math.sqrt(a)
        return t, -dx / speed, -dy / speed
    return t, px / norm, py / norm


@jit
def _edge_hit(
    ox: float,
    oy: float,
    dx: float,
    dy: float,
    edge: np.ndarray,
    radius: float,
    tol: float,
) -> tuple[float, float, float]:
    """First t >= 0 at which ``o + d·t`` comes within ``radius`` of the segment ``edge``
    from its free (right-hand) side, or of its end points; inf if never."""
    ax, ay, bx, by = edge[0], edge[1], edge[2], edge[3]
    best, nx_best, ny_best = _INF, 0.0, 0.0
    ex, ey = bx - ax, by - ay
    length = math.hypot(ex, ey)
    speed = math.hypot(dx, dy)
    if length > 0.0:
        ux, uy = ex / length, ey / length
        nx, ny = uy, -ux
        s0 = (ox - ax) * nx + (oy - ay) * ny
        dn = dx * nx + dy * ny
        if dn < -1e-12 * speed and s0 >= radius - tol:
            t = max((s0 - radius) / -dn, 0.0)
            along = (ox + dx * t - ax) * ux + (oy + dy * t - ay) * uy
            if -tol <= along <= length + tol:
                best, nx_best, ny_best = t, nx, ny
    if radius > 0.0:
        t, nx, ny = _disc_hit(ox, oy, dx, dy, ax, ay, radius)
        if t < best:
            best, nx_best, ny_best = t, nx, ny
        t, nx, ny = _disc_hit(ox, oy, dx, dy, bx, by, radius)
        if t < best:
            best, nx_best, ny_best = t, nx, ny
    return best, nx_best, ny_best


@jit
def first_contact(
    px: float,
    py: float,
    vx: float,
    vy: float,
    discs: np.ndarray,
    edges: np.ndarray,
    circles: np.ndarray,
    segments: np.ndarray,
    points: np.ndarray,
    near: np.ndarray,
    counts: np.ndarray,
    tol: float,
) -> tuple[float, float, float]:
    """Time until the body (``discs`` (k, 3), outward ``edges`` (e, 4), moved by ``p``)
    moving at ``v`` first touches one of the static ``circles``, one-sided ``segments`` or
    their end ``points`` listed in ``near`` (3, n) (row 0 circles, 1 segments, 2 points, the
    first ``counts[k]`` of each), and the contact normal; inf if it touches none."""
    best, bnx, bny = _INF, 0.0, 0.0
    for i in range(discs.shape[0]):
        ox, oy, r = discs[i, 0] + px, discs[i, 1] + py, discs[i, 2]
        for jj in range(counts[0]):
            j = near[0, jj]
            t, nx, ny = _disc_hit(ox, oy, vx, vy, circles[j, 0], circles[j, 1], circles[j, 2] + r)
            if t < best:
                best, bnx, bny = t, nx, ny
        for jj in range(counts[1]):
            t, nx, ny = _edge_hit(ox, oy, vx, vy, segments[near[1, jj]], r, tol)
            if t < best:
                best, bnx, bny = t, nx, ny
    moved = np.empty(4)
    for i in range(edges.shape[0]):
        moved[0], moved[1] = edges[i, 0] + px, edges[i, 1] + py
        moved[2], moved[3] = edges[i, 2] + px, edges[i, 3] + py
        for jj in range(counts[1]):  # a vertex of the body on a static edge
            t, nx, ny = _edge_hit(moved[0], moved[1], vx, vy, segments[near[1, jj]], 0.0, tol)
            if t < best:
                best, bnx, bny = t, nx, ny
        for jj in range(counts[0]):  # a static disc on an edge or vertex of the body
            j = near[0, jj]
            cx, cy, r = circles[j, 0], circles[j, 1], circles[j, 2]
            t, nx, ny = _edge_hit(cx, cy, -vx, -vy, moved, r, tol)
            if t < best:
                best, bnx, bny = t, nx, ny
        for jj in range(counts[2]):  # a static vertex on an edge of the body
            j = near[2, jj]
            t, nx, ny = _edge_hit(points[j, 0], points[j, 1], -vx, -vy, moved, 0.0, tol)
            if t < best:
                best, bnx, bny = t, nx, ny
    return best, bnx, bny


@jit
def _gather(
    grid: np.ndarray,
    starts: np.ndarray,
    items: np.ndarray,
    box: np.ndarray,
    stamp: np.ndarray,
    mark: int,
    near: np.ndarray,
    counts: np.ndarray,
) -> None:
    """List in ``near[k]`` (``counts[k]`` of them) the primitives of kind k whose buckets
    meet ``box`` (xmin, ymin, xmax, ymax), each once (``stamp`` them with ``mark``)."""
    ox, oy, cx, cy, nx, ny = grid[0], grid[1], grid[2], grid[3], int(grid[4]), int(grid[5])
    ix0 = int(min(max(np.floor((box[0] - ox) / cx), 0.0), nx - 1.0))
    iy0 = int(min(max(np.floor((box[1] - oy) / cy), 0.0), ny - 1.0))
    ix1 = int(min(max(np.floor((box[2] - ox) / cx), 0.0), nx - 1.0))
    iy1 = int(min(max(np.floor((box[3] - oy) / cy), 0.0), ny - 1.0))
    for k in range(3):
        counts[k] = 0
        for by in range(iy0, iy1 + 1):
            for bx in range(ix0, ix1 + 1):
                b = by * nx + bx
                for q in range(starts[k, b], starts[k, b + 1]):
                    i = items[k, q]
                    if stamp[k, i] != mark:
                        stamp[k, i] = mark
                        near[k, counts[k]] = i
                        counts[k] += 1


@jit
def bounce_loops(
    velocity: np.ndarray,
    discs: np.ndarray,
    edges: np.ndarray,
    circles: np.ndarray,
    segments: np.ndarray,
    points: np.ndarray,
    grid: np.ndarray,
    starts: np.ndarray,
    items: np.ndarray,
    horizon: float,
    tol: float,
    times: np.ndarray,
    offsets: np.ndarray,
    velocities: np.ndarray,
) -> int:
    """Write the body's events up to ``horizon`` (row 0: t = 0, offset 0, ``velocity``;
    then one row per reflection) and return their count, or 0 when the arrays are full.

    The static primitives are looked up in buckets (:class:`Arena`: ``grid`` = origin, cell
    sizes and counts; ``starts``/``items`` per kind): the body moves in windows of one
    bucket's length and is tested against what lies near its sweep in the window. The speed
    is kept exactly. Reflections at one instant (a corner, two obstacles touched at once)
    follow each other; after ``_WEDGE`` of them the body is pinched: it slides along the
    obstacles if all their normals are parallel, otherwise it stops."""
    cap = times.shape[0]
    vx, vy = velocity[0], velocity[1]
    speed = math.hypot(vx, vy)
    times[0], offsets[0, 0], offsets[0, 1] = 0.0, 0.0, 0.0
    velocities[0, 0], velocities[0, 1] = vx, vy
    n = 1
    normals = np.empty((_WEDGE, 2))
    at_once = 0
    in_x, in_y = vx, vy
    # The body's box at offset 0, and the window's reach.
    lo_x, lo_y, hi_x, hi_y = _INF, _INF, -_INF, -_INF
    for i in range(discs.shape[0]):
        lo_x, hi_x = min(lo_x, discs[i, 0] - discs[i, 2]), max(hi_x, discs[i, 0] + discs[i, 2])
        lo_y, hi_y = min(lo_y, discs[i, 1] - discs[i, 2]), max(hi_y, discs[i, 1] + discs[i, 2])
    for i in range(edges.shape[0]):
        lo_x, hi_x = min(lo_x, edges[i, 0]), max(hi_x, edges[i, 0])
        lo_y, hi_y = min(lo_y, edges[i, 1]), max(hi_y, edges[i, 1])
    reach = max(grid[2], grid[3])
    size = max(circles.shape[0], segments.shape[0], points.shape[0])
    near = np.empty((3, size), dtype=np.intp)
    counts = np.zeros(3, dtype=np.intp)
    stamp = np.full((3, size), -1, dtype=np.intp)
    box = np.empty(4)
    mark = 0
    t, t_last, px_last, py_last = 0.0, 0.0, 0.0, 0.0
    while speed > 0.0:
        px, py = px_last + vx * (t - t_last), py_last + vy * (t - t_last)
        end = min(t + max(reach / speed, 4e-16 * abs(t)), horizon)  # always beyond t
        ex, ey = px + vx * (end - t), py + vy * (end - t)
        box[0], box[1] = min(px, ex) + lo_x - tol, min(py, ey) + lo_y - tol
        box[2], box[3] = max(px, ex) + hi_x + tol, max(py, ey) + hi_y + tol
        _gather(grid, starts, items, box, stamp, mark, near, counts)
        mark += 1
        args = (discs, edges, circles, segments, points, near, counts, tol)
        dt, nx, ny = first_contact(px, py, vx, vy, *args)
        if not t + dt <= end:
            if end >= horizon:
                return n
            t = end
            continue
        t += dt
        px, py = px_last + vx * (t - t_last), py_last + vy * (t - t_last)
        if (t - t_last) * speed > tol or at_once == 0:
            at_once = 0
            in_x, in_y = vx, vy
        if at_once < _WEDGE:
            normals[at_once, 0], normals[at_once, 1] = nx, ny
            at_once += 1
            dot = vx * nx + vy * ny
            vx -= 2.0 * dot * nx
            vy -= 2.0 * dot * ny
            scale = speed / math.hypot(vx, vy)
            vx *= scale
            vy *= scale
        else:
            parallel = True
            for k in range(1, _WEDGE):
                cross = normals[0, 0] * normals[k, 1] - normals[0, 1] * normals[k, 0]
                parallel = parallel and abs(cross) < 1e-9
            if parallel:
                ux, uy = -normals[0, 1], normals[0, 0]
                along = in_x * ux + in_y * uy
                vx, vy = along * ux, along * uy
            else:
                vx, vy = 0.0, 0.0
            speed = math.hypot(vx, vy)
            at_once = 0
        if n >= cap:
            return 0
        times[n], offsets[n, 0], offsets[n, 1] = t, px, py
        velocities[n, 0], velocities[n, 1] = vx, vy
        n += 1
        t_last, px_last, py_last = t, px, py
    return n
