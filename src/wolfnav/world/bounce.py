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
        if grid is not None:
            for x0, y0, x1, y1 in grid.blocked_rectangles():
                edges.append(_ccw_edges(np.array([[x0, y0], [x1, y0], [x1, y1], [x0, y1]])))
        self.bounds = bounds
        # Writable (a read-only array is another type to Numba: another compile).
        self.circles = np.array(discs, dtype=float).reshape(-1, 3)
        self.segments = np.ascontiguousarray(np.concatenate(edges))
        self.points = np.ascontiguousarray(self.segments[:, :2])
        scale = max(1.0, *(abs(v) for v in bounds))
        self.tol = 1e-9 * scale


class Track:
    """The piecewise-linear path of one bouncing shape: ``velocity`` from its t = 0 place,
    reflected off ``arena``; ``body`` is :func:`body_arrays` of the shape at t = 0.

    :meth:`covering` returns the events (times (n,), offsets (n, 2), velocities (n, 2)) up
    to at least a time; row k holds from ``times[k]`` until the next row's time.
    """

    def __init__(self, velocity: np.ndarray, body: tuple[np.ndarray, ...], arena: Arena) -> None:
        self._v = np.array(velocity, dtype=float)
        self._disc = np.ascontiguousarray(body[0], dtype=float)
        self._edges = np.ascontiguousarray(body[1], dtype=float)
        self._arena = arena
        self._horizon = -1.0
        start = (np.zeros(1), np.zeros((1, 2)), self._v.reshape(1, 2).copy())
        self._events: tuple[np.ndarray, np.ndarray, np.ndarray] = start

    def covering(self, t: float) -> tuple[tuple[np.ndarray, np.ndarray, np.ndarray], float]:
        """The events up to at least time ``t`` and the time they are complete to (inf once
        the shape has stopped). ParameterError when that takes more than ``MAX_BOUNCES``."""
        if t <= self._horizon:
            return self._events, self._horizon
        horizon = max(float(t), 2.0 * self._horizon, 1.0)
        events = self._compute(horizon)
        if events is None and horizon > t:
            horizon = float(t)
            events = self._compute(horizon)
        if events is None:
            raise ParameterError(
                f"bounce: expected at most {MAX_BOUNCES} reflections within {fmt(horizon)} s, "
                "got more (the shape rattles in a gap barely wider than itself); give it room "
                "or slow it down"
            )
        if not np.any(events[2][-1]):
            horizon = _INF  # stopped: nothing happens after the last event
        self._events, self._horizon = events, horizon  # one assignment: a reader sees either
        return events, horizon

    def _compute(self, horizon: float) -> tuple[np.ndarray, np.ndarray, np.ndarray] | None:
        """The events up to ``horizon``, or None when there are more than ``MAX_BOUNCES``."""
        a = self._arena
        size = 256
        while True:
            times, offs, vels = np.empty(size), np.empty((size, 2)), np.empty((size, 2))
            count = bounce_loops(
                self._v, self._disc, self._edges, a.circles, a.segments, a.points,
                horizon, a.tol, times, offs, vels,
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
    tol: float,
) -> tuple[float, float, float]:
    """Time until the body (``discs`` (k, 3), outward ``edges`` (e, 4), moved by ``p``)
    moving at ``v`` first touches the static ``circles``, one-sided ``segments`` or their
    end ``points``, and the contact normal; inf if it never does."""
    best, bnx, bny = _INF, 0.0, 0.0
    for i in range(discs.shape[0]):
        ox, oy, r = discs[i, 0] + px, discs[i, 1] + py, discs[i, 2]
        for j in range(circles.shape[0]):
            t, nx, ny = _disc_hit(ox, oy, vx, vy, circles[j, 0], circles[j, 1], circles[j, 2] + r)
            if t < best:
                best, bnx, bny = t, nx, ny
        for j in range(segments.shape[0]):
            t, nx, ny = _edge_hit(ox, oy, vx, vy, segments[j], r, tol)
            if t < best:
                best, bnx, bny = t, nx, ny
    moved = np.empty(4)
    for i in range(edges.shape[0]):
        moved[0], moved[1] = edges[i, 0] + px, edges[i, 1] + py
        moved[2], moved[3] = edges[i, 2] + px, edges[i, 3] + py
        for j in range(segments.shape[0]):  # a vertex of the body on a static edge
            t, nx, ny = _edge_hit(moved[0], moved[1], vx, vy, segments[j], 0.0, tol)
            if t < best:
                best, bnx, bny = t, nx, ny
        for j in range(circles.shape[0]):  # a static disc on an edge or vertex of the body
            cx, cy, r = circles[j, 0], circles[j, 1], circles[j, 2]
            t, nx, ny = _edge_hit(cx, cy, -vx, -vy, moved, r, tol)
            if t < best:
                best, bnx, bny = t, nx, ny
        for j in range(points.shape[0]):  # a static vertex on an edge of the body
            t, nx, ny = _edge_hit(points[j, 0], points[j, 1], -vx, -vy, moved, 0.0, tol)
            if t < best:
                best, bnx, bny = t, nx, ny
    return best, bnx, bny


@jit
def bounce_loops(
    velocity: np.ndarray,
    discs: np.ndarray,
    edges: np.ndarray,
    circles: np.ndarray,
    segments: np.ndarray,
    points: np.ndarray,
    horizon: float,
    tol: float,
    times: np.ndarray,
    offsets: np.ndarray,
    velocities: np.ndarray,
) -> int:
    """Write the body's events up to ``horizon`` (row 0: t = 0, offset 0, ``velocity``;
    then one row per reflection) and return their count, or 0 when the arrays are full.

    The speed is kept exactly. Reflections at one instant (a corner, two obstacles touched
    at once) follow each other; after ``_WEDGE`` of them the body is pinched: it slides along
    the obstacles if all their normals are parallel, otherwise it stops."""
    cap = times.shape[0]
    vx, vy = velocity[0], velocity[1]
    speed = math.hypot(vx, vy)
    px, py, t = 0.0, 0.0, 0.0
    times[0], offsets[0, 0], offsets[0, 1] = 0.0, 0.0, 0.0
    velocities[0, 0], velocities[0, 1] = vx, vy
    n = 1
    normals = np.empty((_WEDGE, 2))
    at_once = 0
    in_x, in_y = vx, vy
    while speed > 0.0:
        dt, nx, ny = first_contact(px, py, vx, vy, discs, edges, circles, segments, points, tol)
        if not t + dt <= horizon:
            return n
        px += vx * dt
        py += vy * dt
        t += dt
        if dt * speed > tol or at_once == 0:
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
    return n
