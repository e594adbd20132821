"""The world: rectangular bounds, the obstacles inside them, and optionally a map's grid.

``World`` answers the two questions asked every control step, cheaply: ``primitives(t)`` (all
obstacles and the four walls as circles and segments, for the ray caster and the collision
checker) and ``clearance(points, t)`` (signed distance to the nearest obstacle or wall, by
the compiled :func:`~wolfnav.world.geometry.signed_distance_loops`). The static part is
stacked once at construction; only moving obstacles are recomputed per call. A world may also
hold an occupancy grid (``world.grid``, a real map) besides its shapes; its occupied cells
count in the clearances and the ray caster reads it separately. A moving obstacle whose
motion bounces is bound to the world's :attr:`~World.arena`: it reflects off the walls, the
static obstacles and the grid (:mod:`wolfnav.world.bounce`), not off other moving ones.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np
import shapely

from wolfnav._jit import jit
from wolfnav.errors import ParameterError
from wolfnav.world._util import ArrayEq, as_bounds, fmt, readonly
from wolfnav.world.bounce import Arena, body_arrays
from wolfnav.world.geometry import (
    BBox,
    Circle,
    Polygon,
    Primitives,
    Rectangle,
    Shape,
    as_query,
    signed_distance,
)
from wolfnav.world.maps.grid import OccupancyGrid
from wolfnav.world.maps.mapfile import map_file_of
from wolfnav.world.motion import LinearMotion, Motion, MotionGroup, StaticMotion

# Segments per quarter circle of a circle given to the oracle: the oracle's own rounding.
ORACLE_QUAD_SEGS = 4

__all__ = ["Obstacle", "World"]


@dataclass(frozen=True, eq=False)
class Obstacle(ArrayEq):
    """A ``shape`` (its position at t = 0) and the ``motion`` that moves it."""

    shape: Shape
    motion: Motion = field(default_factory=StaticMotion)

    def __post_init__(self) -> None:
        if not isinstance(self.shape, Circle | Rectangle | Polygon):
            raise ParameterError(
                f"shape: expected a Circle, Rectangle or Polygon, got {type(self.shape).__name__}"
            )
        if not isinstance(self.motion, Motion):
            raise ParameterError(f"motion: expected a Motion, got {type(self.motion).__name__}")

    @property
    def is_static(self) -> bool:
        """True when the obstacle never moves."""
        return self.motion.is_static

    def shape_at(self, t: float) -> Shape:
        """The shape moved to where it is at time t."""
        if self.is_static:
            return self.shape
        return self.shape.translated(self.motion.offset(t))

    def velocity(self, t: float) -> np.ndarray:
        """Velocity (2,) at time t."""
        return self.motion.velocity(t)

    def to_dict(self) -> dict[str, Any]:
        """The scenario-file form: the shape's keys plus ``motion`` unless static."""
        out = self.shape.to_dict()
        if not isinstance(self.motion, StaticMotion):
            out["motion"] = self.motion.to_dict()
        return out


class _ShapeSet:
    """Shapes stacked for the compiled signed distance: circle rows and ring edges, with
    the index of the shape each belongs to (to move them with their shape's offset)."""

    def __init__(self, shapes: Sequence[Shape]) -> None:
        circles: list[list[float]] = []
        circle_owner: list[int] = []
        segments: list[np.ndarray] = [np.empty((0, 4))]
        segment_owner: list[np.ndarray] = [np.empty(0, dtype=np.intp)]
        starts: list[int] = []
        count = 0
        for i, shape in enumerate(shapes):
            if isinstance(shape, Circle):
                circles.append([float(shape.center[0]), float(shape.center[1]), shape.radius])
                circle_owner.append(i)
            else:
                edges = shape.segments()
                starts.append(count)
                count += edges.shape[0]
                segments.append(edges)
                segment_owner.append(np.full(edges.shape[0], i, dtype=np.intp))
        # Private and writable: the compiled loops then see one array type.
        self.circles = np.array(circles, dtype=float).reshape(-1, 3)
        self.circle_owner = np.array(circle_owner, dtype=np.intp)
        self.segments = np.ascontiguousarray(np.concatenate(segments))
        self.segment_owner = np.concatenate(segment_owner)
        self.ring_starts = np.array(starts, dtype=np.intp)

    def moved(self, offsets: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Circles and segments with shape i translated by ``offsets[i]``."""
        circles, segments = np.empty(self.circles.shape), np.empty(self.segments.shape)
        owners = (self.circle_owner, self.segments, self.segment_owner)
        moved_loops(self.circles, *owners, offsets, circles, segments)
        return circles, segments


@jit
def moved_loops(
    circles: np.ndarray,
    circle_owner: np.ndarray,
    segments: np.ndarray,
    segment_owner: np.ndarray,
    offsets: np.ndarray,
    moved_circles: np.ndarray,
    moved_segments: np.ndarray,
) -> None:
    """The circles (c, 3) and segments (s, 4) with each shape translated by its owner's
    offset (the owner's row of ``offsets`` (m, 2))."""
    for i in range(circles.shape[0]):
        o = circle_owner[i]
        moved_circles[i, 0] = circles[i, 0] + offsets[o, 0]
        moved_circles[i, 1] = circles[i, 1] + offsets[o, 1]
        moved_circles[i, 2] = circles[i, 2]
    for i in range(segments.shape[0]):
        o = segment_owner[i]
        for j in range(4):
            moved_segments[i, j] = segments[i, j] + offsets[o, j % 2]


class World:
    """Rectangular ``bounds`` ``(xmin, ymin, xmax, ymax)`` and the obstacles inside them.

    Obstacles keep their given order (``obstacles[i]`` is the i-th of the scenario file);
    bare shapes are accepted and become static obstacles. ``grid`` is an optional
    :class:`~wolfnav.world.maps.OccupancyGrid` of static occupied cells (closed squares);
    with a grid the bounds default to the grid's and, if given, must equal them (the grid's
    outside is wall).
    """

    def __init__(
        self,
        bounds: Sequence[float] | None = None,
        obstacles: Sequence[Obstacle | Shape] = (),
        grid: OccupancyGrid | None = None,
    ) -> None:
        if grid is not None and not isinstance(grid, OccupancyGrid):
            raise ParameterError(f"grid: expected an OccupancyGrid, got {type(grid).__name__}")
        if bounds is None:
            if grid is None:
                raise ParameterError("bounds: expected [xmin, ymin, xmax, ymax] (or a grid)")
            bounds = grid.bounds
        self._bounds = as_bounds(bounds, "bounds")
        if grid is not None:
            scale = max(1.0, *(abs(v) for v in grid.bounds))
            if not np.allclose(self._bounds, grid.bounds, rtol=0.0, atol=1e-9 * scale):
                raise ParameterError(
                    f"bounds: with a map the world's bounds are the map's {fmt(list(grid.bounds))}"
                    f"; omit them or give those, got {fmt(list(self._bounds))}"
                )
            self._bounds = grid.bounds
        self._grid = grid
        items: list[Obstacle] = []
        for i, item in enumerate(obstacles):
            if isinstance(item, Obstacle):
                items.append(item)
            elif isinstance(item, Circle | Rectangle | Polygon):
                items.append(Obstacle(item))
            else:
                raise ParameterError(
                    f"obstacles[{i}]: expected an Obstacle or a shape, got {type(item).__name__}"
                )
        self._static = tuple(o for o in items if o.is_static)
        self._arena: Arena | None = None
        for i, item in enumerate(items):
            motion = item.motion
            if isinstance(motion, LinearMotion) and motion.bounce and not item.is_static:
                bound = motion.within(self.arena, body_arrays(item.shape), f"obstacles[{i}].motion")
                items[i] = Obstacle(item.shape, bound)
        self._obstacles = tuple(items)
        self._moving = tuple(o for o in items if not o.is_static)
        xmin, ymin, xmax, ymax = self._bounds
        self._center = np.array([(xmin + xmax) / 2.0, (ymin + ymax) / 2.0])
        self._half = np.array([(xmax - xmin) / 2.0, (ymax - ymin) / 2.0])
        walls = Rectangle((xmin, ymin), (xmax, ymax)).segments()
        self._static_set = _ShapeSet([o.shape for o in self._static])
        self._static_primitives = Primitives(
            readonly(self._static_set.circles.copy()),
            readonly(np.concatenate([self._static_set.segments, walls])),
        )
        self._moving_set = _ShapeSet([o.shape for o in self._moving])
        self._motions = MotionGroup([o.motion for o in self._moving])
        self._cache_t: float | None = None
        self._cache: tuple[np.ndarray, np.ndarray] = (np.empty((0, 3)), np.empty((0, 4)))

    @property
    def bounds(self) -> BBox:
        """``(xmin, ymin, xmax, ymax)``."""
        return self._bounds

    @property
    def obstacles(self) -> tuple[Obstacle, ...]:
        """All obstacles, in scenario order."""
        return self._obstacles

    @property
    def arena(self) -> Arena:
        """What a bouncing motion reflects off here: the walls, the static obstacles and the
        grid's occupied cells (built on first use)."""
        if self._arena is None:
            self._arena = Arena(self._bounds, [o.shape for o in self._static], self._grid)
        return self._arena

    @property
    def grid(self) -> OccupancyGrid | None:
        """The occupancy grid of the world's map, or None."""
        return self._grid

    @property
    def static_obstacles(self) -> tuple[Obstacle, ...]:
        """Obstacles that never move."""
        return self._static

    @property
    def moving_obstacles(self) -> tuple[Obstacle, ...]:
        """Obstacles with a non-static motion."""
        return self._moving

    def __eq__(self, other: object) -> bool:
        if not isinstance(other, World):
            return NotImplemented
        return (
            self._bounds == other._bounds
            and self._obstacles == other._obstacles
            and self._grid == other._grid
        )

    def __hash__(self) -> int:
        return hash((self._bounds, self._obstacles, self._grid))

    def __repr__(self) -> str:
        grid = "" if self._grid is None else f", a {self._grid.width} x {self._grid.height} grid"
        return (
            f"World(bounds={self._bounds}, {len(self._static)} static and "
            f"{len(self._moving)} moving obstacles{grid})"
        )

    def _moving_at(self, t: float) -> tuple[np.ndarray, np.ndarray]:
        key = float(t)
        if self._cache_t != key:
            self._cache = self._moving_set.moved(self._motions.offsets(key))
            self._cache_t = key
        return self._cache

    def primitives(self, t: float = 0.0) -> Primitives:
        """All obstacles at time t and the four walls as ``Primitives``.

        Order: circles of static then moving obstacles; segments of static obstacles, the
        walls (bottom, right, top, left), then moving obstacles. Without moving obstacles the
        same cached, read-only object is returned every call.
        """
        if not self._moving:
            return self._static_primitives
        circles, segments = self._moving_at(t)
        return Primitives(
            np.concatenate([self._static_primitives.circles, circles]),
            np.concatenate([self._static_primitives.segments, segments]),
        )

    def shapes_at(self, t: float) -> list[Shape]:
        """Every obstacle's shape at time t, in scenario order."""
        return [o.shape_at(t) for o in self._obstacles]

    def moving_velocities(self, t: float) -> np.ndarray:
        """Velocities (m, 2) of the moving obstacles at time t, in ``moving_obstacles`` order."""
        return self._motions.velocities(float(t))

    def wall_clearance(self, points: Any) -> np.ndarray:
        """Signed distance to the bounds walls: positive inside the bounds, negative outside."""
        pts, lead = as_query(points)
        return signed_distance(pts, walls=(self._center, self._half)).reshape(lead)

    def _static_flat(self, pts: np.ndarray) -> np.ndarray:
        shapes = self._static_set
        box = (self._center, self._half)
        out = signed_distance(pts, shapes.circles, shapes.segments, shapes.ring_starts, box)
        if self._grid is not None:
            out = np.minimum(out, self._grid.distance(pts))
        return out

    def _moving_flat(self, pts: np.ndarray, t: float) -> np.ndarray:
        if not self._moving:
            return np.full(pts.shape[0], np.inf)
        circles, segments = self._moving_at(t)
        return signed_distance(pts, circles, segments, self._moving_set.ring_starts)

    def static_clearance(self, points: Any) -> np.ndarray:
        """Clearance (...,) of points (..., 2) from static obstacles, the grid and the walls.

        Exact distance to the nearest surface in free space; <= 0 inside an obstacle or an
        occupied cell, or outside the bounds. The grid part is exact up to
        ``CLEARANCE_WINDOW - 1`` cells (see :meth:`OccupancyGrid.distance`).
        """
        pts, lead = as_query(points)
        return self._static_flat(pts).reshape(lead)

    def moving_clearance(self, points: Any, t: float) -> np.ndarray:
        """Signed distance (...,) to the nearest moving obstacle at time t; inf if none."""
        pts, lead = as_query(points)
        return self._moving_flat(pts, t).reshape(lead)

    def moving_gap(self, point: np.ndarray, t: float) -> float:
        """:meth:`moving_clearance` of one point (2,) at time t, without its input checks."""
        return float(self._moving_flat(point.reshape(1, 2), t)[0]) if self._moving else math.inf

    def static_distance_inputs(
        self,
    ) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
        """The static shapes and walls as :func:`~wolfnav.world.geometry.signed_distance_loops`
        takes them (copies): the stacked circles, segments and ring starts, the bounds' centre
        and half sizes. :meth:`static_clearance` is their distance and, in a world with a
        grid, the grid's :meth:`~wolfnav.world.maps.OccupancyGrid.distance` too."""
        shapes = self._static_set
        arrays = (shapes.circles, shapes.segments, shapes.ring_starts, self._center, self._half)
        return tuple(a.copy() for a in arrays)  # type: ignore[return-value]

    def clearance(self, points: Any, t: float = 0.0) -> np.ndarray:
        """Clearance (...,) of points (..., 2) from every obstacle at time t and the walls."""
        pts, lead = as_query(points)
        return np.minimum(self._static_flat(pts), self._moving_flat(pts, t)).reshape(lead)

    def static_shapely(self) -> list[shapely.Geometry]:
        """Shapely geometries of the static shapes, for the oracle.

        A circle is a 16-gon circumscribed about it: the oracle's convention for every
        rounded corner (the C-space is grown by ``r / cos(pi / 16)`` with 16-sided roundings,
        ``planners/oracle.py``), so the optimum is never shorter than the exact one and a
        circle costs the visibility graph 16 vertices, not 256. The grid is not included:
        the grid-aware oracle reads ``grid`` itself.
        """
        return [
            o.shape.to_shapely(ORACLE_QUAD_SEGS, outer=True)
            if isinstance(o.shape, Circle)
            else o.shape.to_shapely()
            for o in self._static
        ]

    def to_dict(self) -> dict[str, Any]:
        """``{bounds: [...]}``, or ``{map: {file, format, ...}}`` for a world with a grid.

        Obstacles live at the top level of a scenario file. A grid is written as a reference
        to the file it was read from (an absolute path), so it must come from a map file.
        """
        if self._grid is not None:
            return {"map": map_file_of(self._grid).to_dict()}
        return {"bounds": list(self._bounds)}
