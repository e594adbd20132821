"""Load-time checks of moving things against the static obstacles.

A waypoint path must keep its whole shape (a circle's disc, a rectangle's or polygon's
area, the goal's point) clear of every static obstacle and of the grid's occupied cells on
every segment; a bouncing shape must start clear of them and must not need more than
:data:`~wolfnav.world.bounce.MAX_BOUNCES` reflections within the episode. Touching is
allowed, overlapping is not. The swept areas are exact (shapely on the polygons, distances
to the centres for the circles).
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Any

import numpy as np
import shapely
import shapely.affinity

from wolfnav.errors import ParameterError
from wolfnav.world._util import fmt
from wolfnav.world.geometry import Circle, Shape
from wolfnav.world.maps.grid import OccupancyGrid
from wolfnav.world.motion import LinearMotion, Motion, WaypointMotion
from wolfnav.world.validation import join
from wolfnav.world.world import World

__all__ = ["check_motions", "first_overlap", "statics_of"]

Fail = Callable[[str, str], None]


Statics = list[tuple[str, Any, Any]]


def statics_of(world: World) -> Statics:
    """``(name, shape, geometry)`` of each static obstacle (no geometry for a circle), named
    as a scenario file counts them, and for the grid's occupied cells ``(name, grid, tree)``
    with a shapely STRtree of its merged rectangles."""
    out: Statics = []
    for i, obstacle in enumerate(world.obstacles):
        if obstacle.is_static:
            shape = obstacle.shape
            geometry = None if isinstance(shape, Circle) else shape.to_shapely()
            out.append((f"obstacles[{i}] ({shape.kind})", shape, geometry))
    grid = world.grid
    if grid is not None and grid.occupied.any():
        name = f"the occupied cells of {grid.source or 'the grid'}"
        b = grid.blocked_rectangles()
        out.append((name, grid, shapely.STRtree(shapely.box(b[:, 0], b[:, 1], b[:, 2], b[:, 3]))))
    return out


def _point_in_cells(grid: OccupancyGrid, p: np.ndarray, q: np.ndarray) -> bool:
    """Whether the segment p -> q of a point (the goal) runs through the inside of the
    occupied cells: a piece between two crossings of cell lines lies in one cell (or on a
    line between two); its middle is inside when every cell holding it is occupied."""
    res = grid.resolution
    u, w = (p - grid.origin) / res, (q - grid.origin) / res
    cuts = [0.0, 1.0]
    for j in range(2):
        if u[j] != w[j]:
            lines = np.arange(np.ceil(min(u[j], w[j])), np.floor(max(u[j], w[j])) + 1.0)
            cuts.extend((lines - u[j]) / (w[j] - u[j]))
    s = np.unique(np.clip(cuts, 0.0, 1.0))
    mids = (s[:-1] + s[1:]) / 2.0 if s.size > 1 else s
    h, width = grid.occupied.shape
    for m in mids:
        x, y = u + m * (w - u)
        cols = {int(np.floor(x))} | ({int(x) - 1} if x == np.floor(x) else set())
        rows = {int(np.floor(y))} | ({int(y) - 1} if y == np.floor(y) else set())
        inside = all(
            0 <= r < h and 0 <= c < width and grid.occupied[r, c] for r in rows for c in cols
        )
        if inside:
            return True
    return False


def _grid_hit(
    grid: OccupancyGrid,
    tree: shapely.STRtree,
    body: shapely.Geometry,
    radius: float | None,
    ends: tuple[np.ndarray, np.ndarray],
    tol: float,
    scale: float,
) -> bool:
    """Whether ``body`` (a swept polygon when ``radius`` is None, else a centre's path)
    overlaps the grid's occupied cells."""
    if radius == 0.0:
        return _point_in_cells(grid, *ends)
    reach = 0.0 if radius is None else radius
    xmin, ymin, xmax, ymax = body.bounds
    near = tree.query(shapely.box(xmin - reach, ymin - reach, xmax + reach, ymax + reach))
    for box in tree.geometries[near]:
        if radius is None and body.intersection(box).area > tol * scale:
            return True
        if radius is not None and body.distance(box) < radius - tol:
            return True
    return False


def _swept(shape: Shape, a: np.ndarray, b: np.ndarray) -> shapely.Geometry:
    """The area a rectangle or polygon covers moving from offset ``a`` to offset ``b``: both
    copies and each edge's parallelogram (the Minkowski sum with the segment)."""
    start = shapely.affinity.translate(shape.to_shapely(), *a)
    d = b - a
    parts = [start, shapely.affinity.translate(start, *d)]
    for x1, y1, x2, y2 in shape.segments() + np.tile(a, 2):
        if abs((x2 - x1) * d[1] - (y2 - y1) * d[0]) > 0.0:
            corners = [(x1, y1), (x2, y2), (x2 + d[0], y2 + d[1]), (x1 + d[0], y1 + d[1])]
            parts.append(shapely.Polygon(corners))
    return shapely.union_all(parts)


def first_overlap(
    statics: Statics,
    shape: Shape | None,
    point: np.ndarray,
    a: np.ndarray,
    b: np.ndarray,
    scale: float,
) -> str | None:
    """The first of ``statics`` (:func:`statics_of`; its name) that ``shape`` (or, when
    None, the ``point``) overlaps while moving in a straight line from offset ``a`` to offset
    ``b``; None if it stays clear (touching allowed: 1e-9 of ``scale`` metres)."""
    tol = 1e-9 * scale
    polygon = None
    if isinstance(shape, Circle) or shape is None:
        centre, radius = (point, 0.0) if shape is None else (shape.center, shape.radius)
        p, q = centre + a, centre + b
        path = shapely.Point(p) if np.array_equal(p, q) else shapely.LineString([p, q])
    else:
        polygon = _swept(shape, a, b)
    for name, static, geometry in statics:
        if isinstance(static, OccupancyGrid):
            body = path if polygon is None else polygon
            ends = (point + a, point + b) if shape is None else (a, b)
            hit = _grid_hit(
                static, geometry, body, None if polygon is not None else radius, ends, tol, scale
            )
        elif isinstance(static, Circle):
            target = shapely.Point(static.center)
            reach = static.radius + (radius if polygon is None else 0.0)
            hit = (path if polygon is None else polygon).distance(target) < reach - tol
        elif polygon is not None:
            hit = polygon.intersection(geometry).area > tol * scale
        elif radius > 0.0:
            hit = path.distance(geometry) < radius - tol
        else:
            hit = shapely.relate_pattern(path, geometry, "T********")
        if hit:
            return name
    return None


def _what(shape: Shape | None) -> str:
    if shape is None:
        return "the goal"
    if isinstance(shape, Circle):
        return f"the circle (radius {fmt(shape.radius)})"
    return f"the {shape.kind}"


def _check_one(
    statics: Statics,
    scale: float,
    where: str,
    shape: Shape | None,
    point: np.ndarray,
    motion: Motion,
    horizon: float,
    fail: Fail,
) -> None:
    what = _what(shape)
    if isinstance(motion, WaypointMotion):
        ring = np.vstack([motion.points, motion.points[:1]]) if motion.loop else motion.points
        for k in range(ring.shape[0] - 1):
            a, b = ring[k] - ring[0], ring[k + 1] - ring[0]
            hit = first_overlap(statics, shape, point, a, b, scale)
            if hit is not None:
                fail(
                    join(where, "points"),
                    f"segment {k} ({fmt(ring[k])} -> {fmt(ring[k + 1])}) takes {what} through "
                    f"{hit}; expected a path that keeps the whole shape clear of the static "
                    "obstacles",
                )
    elif isinstance(motion, LinearMotion) and motion.bounce and not motion.is_static:
        zero = np.zeros(2)
        hit = first_overlap(statics, shape, point, zero, zero, scale)
        if hit is not None:
            fail(
                where,
                f"expected a bouncing shape to start clear of the static obstacles, got {what} "
                f"overlapping {hit} at t = 0",
            )
        try:
            motion.track.covering(horizon)
        except ParameterError as err:
            field, _, message = str(err).partition(": ")  # the track names itself
            fail(field if field.startswith(where) else join(where, field), message)


def check_motions(
    world: World, goal: np.ndarray, goal_motion: Motion, horizon: float, fail: Fail
) -> None:
    """Check every moving obstacle's motion and the goal's (at ``goal``) over ``horizon``
    seconds; ``fail(path, message)`` raises with the field path of the first problem."""
    moving = [o for o in world.obstacles if not o.is_static]
    if not moving and goal_motion.is_static:
        return
    statics = statics_of(world)
    scale = max(1.0, *(abs(v) for v in world.bounds))
    for i, obstacle in enumerate(world.obstacles):
        if not obstacle.is_static:
            shape = obstacle.shape
            where = f"obstacles[{i}].motion"
            _check_one(
                statics, scale, where, shape, shape.reference, obstacle.motion, horizon, fail
            )
    if not goal_motion.is_static:
        _check_one(statics, scale, "goal.motion", None, goal, goal_motion, horizon, fail)
