"""Worlds (bounds + obstacles), scenario specs, and the YAML scenario loader.

``World`` answers the two questions asked every control step, cheaply: ``primitives(t)`` (all
obstacles and the four walls as circles and segments, for the ray caster and the collision
checker) and ``clearance(points, t)`` (signed distance to the nearest obstacle or wall). The
static part is stacked once at construction; only moving obstacles are recomputed per call.
A world may also hold an occupancy grid (``world.grid``, a real map) besides its shapes; its
occupied cells count in the clearances and the ray caster reads it separately.

``load_scenario`` reads a built-in name, a ``.yaml`` path or a mapping; every error is a
``ScenarioError`` naming the file, the field path and what was expected.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass, field
from importlib import resources
from importlib.resources.abc import Traversable
from pathlib import Path
from typing import Any

import numpy as np
import shapely
import yaml

from wolfnav.errors import ParameterError, ScenarioError
from wolfnav.world._util import (
    ArrayEq,
    StrictLoader,
    as_bounds,
    as_count,
    as_point,
    as_real,
    fmt,
    readonly,
)
from wolfnav.world.distance_kernel import SIGNED_DISTANCE
from wolfnav.world.geometry import (
    SHAPE_TYPES,
    BBox,
    Circle,
    Polygon,
    Primitives,
    Rectangle,
    Shape,
    as_query,
    chunked,
    circle_distances,
    edge_crossings,
    segment_distances,
)
from wolfnav.world.maps.grid import OccupancyGrid
from wolfnav.world.maps.mapfile import MAP_FORMATS, MapFile, map_file_of, map_format
from wolfnav.world.motion import (
    MOTION_TYPES,
    LinearMotion,
    Motion,
    MotionGroup,
    StaticMotion,
    WaypointMotion,
)
from wolfnav.world.motion_kernel import MOVED
from wolfnav.world.validation import Reader, join, kind_of, suggestion

TWO_PI = 2.0 * math.pi
# A field of view written with a few decimals of 2π (6.2832) means the full circle.
_FOV_SLACK = 1e-3

BUILTIN_DIR: Traversable = resources.files("wolfnav.world").joinpath("scenarios")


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


def _stack_signed_distance(
    pts: np.ndarray, circles: np.ndarray, segments: np.ndarray, ring_starts: np.ndarray
) -> np.ndarray:
    """Min over shapes of signed distance: discs ``circles`` and closed rings of ``segments``.

    Ring i owns ``segments[ring_starts[i]:ring_starts[i + 1]]``. Exact outside every shape;
    inside one it is minus the distance to the nearest ring edge or the disc's own value.
    """
    out = np.full(pts.shape[0], np.inf)
    if circles.shape[0]:
        out = np.minimum(out, circle_distances(pts, circles).min(axis=1))
    if segments.shape[0]:
        dist = segment_distances(pts, segments).min(axis=1)
        parity = np.logical_xor.reduceat(edge_crossings(pts, segments), ring_starts, axis=1)
        out = np.minimum(out, np.where(parity.any(axis=1), -dist, dist))
    return out


# Bounds on a scenario's sizes that keep an episode's arrays to a few hundred megabytes.
MAX_BEAMS = 100_000
MIN_RADIUS = 1e-6
MAX_SENSOR_RANGE = 1e6
MAX_STEPS = 10_000_000

_ORIGIN = np.zeros(2)  # the unused wall box of a shape-only signed distance


def _compiled_distance(
    pts: np.ndarray,
    circles: np.ndarray,
    segments: np.ndarray,
    ring_starts: np.ndarray,
    box: tuple[np.ndarray, np.ndarray] | None = None,
) -> np.ndarray:
    """:func:`_stack_signed_distance` by the compiled kernel; with ``box`` (centre and half
    sizes of the bounds) also the minimum with the walls of :meth:`World.wall_clearance`."""
    out = np.empty(pts.shape[0])
    center, half = (_ORIGIN, _ORIGIN) if box is None else box
    SIGNED_DISTANCE(pts, circles, segments, ring_starts, center, half, box is not None, out)
    return out


class _ShapeSet:
    """Shapes stacked for vectorised distance: circle rows and ring edges, with owners."""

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
        self.circles = readonly(np.array(circles, dtype=float).reshape(-1, 3))
        self.circle_owner = readonly(np.array(circle_owner, dtype=np.intp))
        self.segments = readonly(np.concatenate(segments))
        self.segment_owner = readonly(np.concatenate(segment_owner))
        self.ring_starts = readonly(np.array(starts, dtype=np.intp))
        self.width = self.circles.shape[0] + self.segments.shape[0]

    def moved(self, offsets: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Circles and segments with shape i translated by ``offsets[i]``."""
        if MOVED is not None:
            circles, segments = np.empty(self.circles.shape), np.empty(self.segments.shape)
            owners = (self.circle_owner, self.segments, self.segment_owner)
            MOVED(self.circles, *owners, offsets, circles, segments)
            return circles, segments
        circles = self.circles.copy()
        circles[:, 0:2] += offsets[self.circle_owner]
        segments = self.segments + np.tile(offsets[self.segment_owner], 2)
        return circles, segments

    def signed_distance(
        self, pts: np.ndarray, circles: np.ndarray | None = None, segments: np.ndarray | None = None
    ) -> np.ndarray:
        """Signed distance (n,) from flat points to the set (optionally at moved positions)."""
        circles = self.circles if circles is None else circles
        segments = self.segments if segments is None else segments
        if self.width == 0:
            return np.full(pts.shape[0], np.inf)
        if SIGNED_DISTANCE is not None:
            return _compiled_distance(pts, circles, segments, self.ring_starts)
        return chunked(
            lambda p: _stack_signed_distance(p, circles, segments, self.ring_starts),
            pts,
            self.width,
        )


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
        self._obstacles = tuple(items)
        self._static = tuple(o for o in items if o.is_static)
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

    def _walls_flat(self, pts: np.ndarray) -> np.ndarray:
        q = np.abs(pts - self._center) - self._half
        qx, qy = q[:, 0], q[:, 1]
        ox, oy = np.maximum(qx, 0.0), np.maximum(qy, 0.0)
        box = np.sqrt(ox * ox + oy * oy) + np.minimum(np.maximum(qx, qy), 0.0)
        return -box

    def wall_clearance(self, points: Any) -> np.ndarray:
        """Signed distance to the bounds walls: positive inside the bounds, negative outside."""
        pts, lead = as_query(points)
        return self._walls_flat(pts).reshape(lead)

    def _static_flat(self, pts: np.ndarray) -> np.ndarray:
        if SIGNED_DISTANCE is not None:
            shapes = self._static_set
            box = (self._center, self._half)
            out = _compiled_distance(pts, shapes.circles, shapes.segments, shapes.ring_starts, box)
        else:
            out = np.minimum(self._walls_flat(pts), self._static_set.signed_distance(pts))
        if self._grid is not None:
            out = np.minimum(out, self._grid.distance(pts))
        return out

    def _moving_flat(self, pts: np.ndarray, t: float) -> np.ndarray:
        if not self._moving:
            return np.full(pts.shape[0], np.inf)
        circles, segments = self._moving_at(t)
        return self._moving_set.signed_distance(pts, circles, segments)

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

    def gaps(self, point: np.ndarray, t: float) -> tuple[float, float]:
        """Clearance of one point (2,) from the static obstacles (walls and grid included)
        and from the moving ones at time t: :meth:`static_clearance` and
        :meth:`moving_clearance` of it, without their input checks (the simulator's)."""
        pts = point.reshape(1, 2)
        return float(self._static_flat(pts)[0]), self.moving_gap(point, t)

    def moving_gap(self, point: np.ndarray, t: float) -> float:
        """:meth:`moving_clearance` of one point (2,) at time t, without its input checks."""
        return float(self._moving_flat(point.reshape(1, 2), t)[0]) if self._moving else math.inf

    def static_distance_inputs(self) -> tuple[np.ndarray, ...] | None:
        """What a compiled signed distance takes to give :meth:`static_clearance` (the
        stacked shapes' circles, segments and ring starts, the bounds' centre and half
        sizes; :func:`~wolfnav.world.distance_kernel.signed_distance_loops`), or None for
        a world with a grid (whose distance is not one of them) or without the kernel."""
        if self._grid is not None or SIGNED_DISTANCE is None:
            return None
        shapes = self._static_set
        arrays = (shapes.circles, shapes.segments, shapes.ring_starts, self._center, self._half)
        return tuple(readonly(a.copy()) for a in arrays)  # the world's own stay its own

    def clearance(self, points: Any, t: float = 0.0) -> np.ndarray:
        """Clearance (...,) of points (..., 2) from every obstacle at time t and the walls."""
        pts, lead = as_query(points)
        return np.minimum(self._static_flat(pts), self._moving_flat(pts, t)).reshape(lead)

    def static_shapely(self) -> list[shapely.Geometry]:
        """Shapely geometries of the static shapes (circles as 256-gons), for the oracle.

        The grid is not included: the grid-aware oracle reads ``grid`` itself.
        """
        return [o.shape.to_shapely() for o in self._static]

    def to_dict(self) -> dict[str, Any]:
        """``{bounds: [...]}``, or ``{map: {file, format, ...}}`` for a world with a grid.

        Obstacles live at the top level of a scenario file. A grid is written as a reference
        to the file it was read from (an absolute path), so it must come from a map file.
        """
        if self._grid is not None:
            return {"map": map_file_of(self._grid).to_dict()}
        return {"bounds": list(self._bounds)}


@dataclass(frozen=True, eq=False)
class RobotSpec(ArrayEq):
    """The robot: a disc of ``radius`` starting at ``start`` facing ``heading`` (rad)."""

    start: np.ndarray
    heading: float = 0.0
    radius: float = 0.5
    max_speed: float = 1.0
    max_turn_rate: float = math.pi

    def __post_init__(self) -> None:
        object.__setattr__(self, "start", as_point(self.start, "start"))
        object.__setattr__(self, "heading", as_real(self.heading, "heading"))
        for name in ("radius", "max_speed", "max_turn_rate"):
            object.__setattr__(self, name, as_real(getattr(self, name), name, positive=True))
        if self.radius < MIN_RADIUS:
            raise ParameterError(
                f"radius: expected at least {MIN_RADIUS:g} m (the geometry's tolerances are "
                f"about 1e-9 of a map cell), got {fmt(self.radius)}"
            )

    def to_dict(self) -> dict[str, Any]:
        """The scenario-file form."""
        return {
            "start": self.start.tolist(),
            "heading": self.heading,
            "radius": self.radius,
            "max_speed": self.max_speed,
            "max_turn_rate": self.max_turn_rate,
        }


@dataclass(frozen=True, eq=False)
class SensorSpec(ArrayEq):
    """Range sensor: ``beams`` rays over ``fov`` rad centred on the heading, up to ``range``."""

    range: float = 6.0
    fov: float = TWO_PI
    beams: int = 120
    noise_std: float = 0.0

    def __post_init__(self) -> None:
        object.__setattr__(self, "range", as_real(self.range, "range", positive=True))
        if self.range > MAX_SENSOR_RANGE:
            raise ParameterError(
                f"range: expected at most {MAX_SENSOR_RANGE:g} m (the ray caster's tolerances "
                f"grow with the range), got {fmt(self.range)}"
            )
        fov = as_real(self.fov, "fov")
        if TWO_PI < fov <= TWO_PI + _FOV_SLACK:
            fov = TWO_PI
        if not 0.0 < fov <= TWO_PI:
            raise ParameterError(f"fov: expected an angle in (0, 2π] radians, got {fmt(fov)}")
        object.__setattr__(self, "fov", fov)
        object.__setattr__(self, "beams", as_count(self.beams, "beams", MAX_BEAMS))
        noise = as_real(self.noise_std, "noise_std", nonnegative=True)
        object.__setattr__(self, "noise_std", noise)

    def to_dict(self) -> dict[str, Any]:
        """The scenario-file form."""
        return {
            "range": self.range,
            "fov": self.fov,
            "beams": self.beams,
            "noise_std": self.noise_std,
        }


@dataclass(frozen=True, eq=False)
class GoalSpec(ArrayEq):
    """The target: at ``position`` at t = 0, moved by ``motion``; reached within ``tolerance``."""

    position: np.ndarray
    tolerance: float = 0.5
    motion: Motion = field(default_factory=StaticMotion)

    def __post_init__(self) -> None:
        object.__setattr__(self, "position", as_point(self.position, "position"))
        tolerance = as_real(self.tolerance, "tolerance", positive=True)
        object.__setattr__(self, "tolerance", tolerance)
        if not isinstance(self.motion, Motion):
            raise ParameterError(f"motion: expected a Motion, got {type(self.motion).__name__}")

    def position_at(self, t: float) -> np.ndarray:
        """Where the target is at time t: (2,)."""
        return self.position + self.motion.offset(t)

    def velocity_at(self, t: float) -> np.ndarray:
        """The target's velocity at time t: (2,)."""
        return self.motion.velocity(t)

    def to_dict(self) -> dict[str, Any]:
        """The scenario-file form."""
        out: dict[str, Any] = {"position": self.position.tolist(), "tolerance": self.tolerance}
        if not isinstance(self.motion, StaticMotion):
            out["motion"] = self.motion.to_dict()
        return out


@dataclass(frozen=True, eq=False)
class SimSpec(ArrayEq):
    """Episode timing: step ``dt`` (s), at most ``max_steps`` steps, and the stuck rule.

    The episode ends as ``stuck`` when the robot is less than ``stuck_progress`` metres from
    where it was ``stuck_window`` seconds earlier (it jitters in place, e.g. in a local
    minimum); ``stuck_progress = 0`` switches the rule off.
    """

    dt: float = 0.1
    max_steps: int = 3000
    stuck_window: float = 30.0
    stuck_progress: float = 1.0

    def __post_init__(self) -> None:
        object.__setattr__(self, "dt", as_real(self.dt, "dt", positive=True))
        object.__setattr__(self, "max_steps", as_count(self.max_steps, "max_steps", MAX_STEPS))
        window = as_real(self.stuck_window, "stuck_window", positive=True)
        object.__setattr__(self, "stuck_window", window)
        progress = as_real(self.stuck_progress, "stuck_progress", nonnegative=True)
        object.__setattr__(self, "stuck_progress", progress)

    @property
    def duration(self) -> float:
        """The longest episode, in seconds."""
        return self.dt * self.max_steps

    def to_dict(self) -> dict[str, Any]:
        """The scenario-file form."""
        return {
            "dt": self.dt,
            "max_steps": self.max_steps,
            "stuck_window": self.stuck_window,
            "stuck_progress": self.stuck_progress,
        }


@dataclass(frozen=True)
class ScenRef:
    """The MovingAI ``.scen`` problem a scenario was built from.

    ``row`` is the 0-based index among the file's problems and ``optimal_length`` its octile
    length in cells (the file's last column).
    """

    file: str
    row: int
    optimal_length: float

    def __post_init__(self) -> None:
        object.__setattr__(self, "file", str(self.file))
        if isinstance(self.row, bool) or not isinstance(self.row, int | np.integer) or self.row < 0:
            raise ParameterError(f"row: expected a non-negative integer, got {fmt(self.row)}")
        object.__setattr__(self, "row", int(self.row))
        length = as_real(self.optimal_length, "optimal_length", nonnegative=True)
        object.__setattr__(self, "optimal_length", length)

    def to_dict(self) -> dict[str, Any]:
        """The scenario-file form (the top-level ``scen`` key)."""
        return {"file": self.file, "row": self.row, "optimal_length": self.optimal_length}


@dataclass(frozen=True)
class Scenario:
    """Everything one episode needs. Construction checks the start and goal are feasible.

    ``source`` is where it came from (a file, a built-in's file name, ``"<dict>"``) and is
    not part of equality. ``scen`` names the MovingAI problem of a benchmark scenario.
    """

    name: str
    world: World
    robot: RobotSpec
    sensor: SensorSpec
    goal: GoalSpec
    sim: SimSpec
    description: str = ""
    source: str | None = field(default=None, compare=False)
    scen: ScenRef | None = None

    def __post_init__(self) -> None:
        if self.scen is not None and not isinstance(self.scen, ScenRef):
            raise ParameterError(f"scen: expected a ScenRef, got {type(self.scen).__name__}")
        _check_feasible(self)

    @property
    def scen_optimal_length(self) -> float | None:
        """The ``.scen`` octile optimum in metres (times the grid resolution), or None."""
        if self.scen is None:
            return None
        res = self.world.grid.resolution if self.world.grid is not None else 1.0
        return self.scen.optimal_length * res

    def to_dict(self) -> dict[str, Any]:
        """Plain data (lists, floats, bools) that ``scenario_from_dict`` reads back equal."""
        out = {
            "name": self.name,
            "description": self.description,
            "world": self.world.to_dict(),
            "robot": self.robot.to_dict(),
            "sensor": self.sensor.to_dict(),
            "goal": self.goal.to_dict(),
            "obstacles": [o.to_dict() for o in self.world.obstacles],
            "sim": self.sim.to_dict(),
        }
        if self.scen is not None:
            out["scen"] = self.scen.to_dict()
        return out


def _cell_name(grid: OccupancyGrid, row: int, col: int) -> str:
    """``cell (row 3, col 5) of map.map`` (with the MovingAI (x, y) for .map files)."""
    where = f"cell (row {row}, col {col})"
    source = grid.source or "the grid"
    try:
        if map_format(source) == "movingai":
            where += f" = MovingAI (x, y) = ({col}, {grid.height - 1 - row})"
    except ParameterError:
        pass
    return f"occupied {where} of {source}"


def _check_grid(s: Scenario, fail: Any) -> None:
    """Start and goal in free cells, the start at least the robot radius from occupied ones."""
    grid = s.world.grid
    if grid is None:
        return
    radius = s.robot.radius
    start = s.robot.start
    dist = float(grid.distance(start))
    if dist < radius:
        row, col, _ = grid.nearest_occupied(start)
        if dist <= 0:
            r, c = grid.cell_of(start)
            fail(
                "robot.start",
                f"expected free space, got {fmt(start)} inside {_cell_name(grid, int(r), int(c))}",
            )
        fail(
            "robot.start",
            f"expected at least robot.radius {fmt(radius)} from every occupied cell, got "
            f"{fmt(start)}, {fmt(dist)} from {_cell_name(grid, row, col)}",
        )
    goal = s.goal.position
    if float(grid.distance(goal)) <= 0:
        r, c = grid.cell_of(goal)
        cell = _cell_name(grid, int(r), int(c))
        fail("goal.position", f"expected a point in a free cell, got {fmt(goal)} in {cell}")


def _check_feasible(s: Scenario) -> None:
    """Start and goal inside the bounds and out of obstacles; start clear by the robot radius."""
    label = s.source or s.name
    bounds = fmt(list(s.world.bounds))
    radius = s.robot.radius
    start = s.robot.start
    where = fmt(start)

    def fail(path: str, message: str) -> None:
        raise ScenarioError(f"{label}: {path}: {message}")

    wall = float(s.world.wall_clearance(start))
    if wall < 0:
        fail("robot.start", f"expected a point inside world.bounds {bounds}, got {where}")
    if wall < radius:
        fail(
            "robot.start",
            f"expected the robot (radius {fmt(radius)}) to fit inside world.bounds {bounds}, "
            f"got {where}, {fmt(wall)} from a wall",
        )
    for i, obstacle in enumerate(s.world.obstacles):
        dist = float(obstacle.shape.signed_distance(start))
        if dist >= radius:
            continue
        name = f"obstacles[{i}] ({obstacle.shape.kind}{'' if obstacle.is_static else ', moving'})"
        if dist <= 0:
            fail("robot.start", f"expected free space, got {where} inside {name} at t = 0")
        fail(
            "robot.start",
            f"expected at least robot.radius {fmt(radius)} from every obstacle, got {where}, "
            f"{fmt(dist)} from {name} at t = 0",
        )
    goal = s.goal.position
    if float(s.world.wall_clearance(goal)) <= 0:
        fail("goal.position", f"expected a point inside world.bounds {bounds}, got {fmt(goal)}")
    for i, obstacle in enumerate(s.world.obstacles):
        if obstacle.is_static and float(obstacle.shape.signed_distance(goal)) <= 0:
            fail(
                "goal.position",
                f"expected a point outside every static obstacle, got {fmt(goal)} inside "
                f"obstacles[{i}] ({obstacle.shape.kind})",
            )
    _check_goal_path(s, fail)
    _check_grid(s, fail)


def goal_leaves_bounds(s: Scenario, steps: int) -> str | None:
    """Why a moving goal leaves the bounds within ``steps`` control steps (a goal that drives
    off the map can never be reached), or None. Checked at 257 evenly spaced times, which
    include both ends (exact for a straight motion)."""
    if isinstance(s.goal.motion, StaticMotion):
        return None
    horizon = s.sim.dt * steps
    xmin, ymin, xmax, ymax = s.world.bounds
    slack = 1e-9 * max(xmax - xmin, ymax - ymin)  # a bouncing goal touches the walls
    for t in np.linspace(0.0, horizon, 257):
        point = s.goal.position_at(float(t))
        if float(s.world.wall_clearance(point)) < -slack:
            return (
                f"the goal leaves world.bounds {fmt(list(s.world.bounds))} at t = {fmt(t)} s "
                f"(at {fmt(point)}), within the episode's {steps} steps; keep its path inside "
                "them (a linear motion can bounce: true)"
            )
    return None


def _check_goal_path(s: Scenario, fail: Callable[[str, str], None]) -> None:
    """A moving goal stays inside the bounds for the scenario's ``max_steps``."""
    why = goal_leaves_bounds(s, s.sim.max_steps)
    if why is not None:
        fail("goal.motion", why)


_TOP_KEYS = ("name", "description", "world", "robot", "sensor", "goal", "obstacles", "sim", "scen")
_MAP_KEYS = ("file", "format", "unknown", "resolution", "origin")
_SCEN_KEYS = ("file", "row", "optimal_length")
_ROBOT_KEYS = ("start", "heading", "radius", "max_speed", "max_turn_rate")
_SENSOR_KEYS = ("range", "fov", "beams", "noise_std")
_GOAL_KEYS = ("position", "tolerance", "motion")
_SIM_KEYS = ("dt", "max_steps", "stuck_window", "stuck_progress")
_SHAPE_KEYS = {"circle": ("center", "radius"), "rectangle": ("min", "max"), "polygon": ("points",)}
_MOTION_KEYS = {
    "static": ((), ()),
    "linear": (("velocity", "bounce"), ("velocity",)),
    "waypoints": (("points", "speed", "loop"), ("points", "speed")),
}
_INTEGER_FIELDS = {"beams", "max_steps"}


def _numbers_of(r: Reader, data: dict[str, Any], path: str, keys: Sequence[str]) -> dict[str, Any]:
    """The present optional scalar fields of a section, type-checked."""
    out: dict[str, Any] = {}
    for key in keys:
        if key in data:
            read = r.integer if key in _INTEGER_FIELDS else r.number
            out[key] = read(data[key], join(path, key))
    return out


def _motion(r: Reader, value: Any, path: str, bounds: BBox, extent: BBox, what: str) -> Motion:
    """Parse a ``motion:`` mapping; a bouncing one must start inside the bounds."""
    if value is None:
        return StaticMotion()
    types = ", ".join(sorted(MOTION_TYPES))
    if not isinstance(value, dict):
        r.fail(path, f"expected a mapping with a type ({types}), got {kind_of(value)} {fmt(value)}")
    if "type" not in value:
        r.fail(join(path, "type"), f"missing required field; expected one of {types}")
    kind = r.choice(value["type"], join(path, "type"), tuple(MOTION_TYPES), "motion type")
    allowed, required = _MOTION_KEYS[kind]
    r.mapping(value, path, ("type", *allowed), required)
    if kind == "static":
        return StaticMotion()
    if kind == "linear":
        velocity = r.point(value["velocity"], join(path, "velocity"))
        bounce = r.boolean(value.get("bounce", False), join(path, "bounce"))
        if bounce:
            inside = (
                bounds[0] <= extent[0]
                and bounds[1] <= extent[1]
                and extent[2] <= bounds[2]
                and extent[3] <= bounds[3]
            )
            if not inside:
                r.fail(
                    join(path, "bounce"),
                    f"expected the {what} to start inside world.bounds {fmt(list(bounds))} "
                    f"to bounce off its walls, got a bounding box {fmt(list(extent))}",
                )
        return r.build(path, LinearMotion, velocity, bounce, bounds, extent)
    points = r.points(value["points"], join(path, "points"))
    speed = r.number(value["speed"], join(path, "speed"))
    loop = r.boolean(value.get("loop", False), join(path, "loop"))
    return r.build(path, WaypointMotion, points, speed, loop)


def _obstacle(r: Reader, item: Any, path: str, bounds: BBox) -> Obstacle:
    """Parse one entry of ``obstacles``."""
    types = ", ".join(sorted(SHAPE_TYPES))
    if not isinstance(item, dict):
        r.fail(path, f"expected a mapping with a type ({types}), got {kind_of(item)} {fmt(item)}")
    if "type" not in item:
        r.fail(join(path, "type"), f"missing required field; expected one of {types}")
    kind = r.choice(item["type"], join(path, "type"), tuple(SHAPE_TYPES), "obstacle type")
    keys = _SHAPE_KEYS[kind]
    r.mapping(item, path, ("type", "motion", *keys), keys)
    shape: Shape
    if kind == "circle":
        center = r.point(item["center"], join(path, "center"))
        radius = r.number(item["radius"], join(path, "radius"))
        shape = r.build(path, Circle, center, radius)
    elif kind == "rectangle":
        lo = r.point(item["min"], join(path, "min"))
        hi = r.point(item["max"], join(path, "max"))
        shape = r.build(path, Rectangle, lo, hi)
    else:
        shape = r.build(path, Polygon, r.points(item["points"], join(path, "points")))
    motion = _motion(r, item.get("motion"), join(path, "motion"), bounds, shape.bbox(), "obstacle")
    return Obstacle(shape, motion)


def _map_file(r: Reader, value: Any, base: Path | None) -> MapFile:
    """Parse ``world.map``: the file (relative to the scenario file's folder) and how to read it."""
    path = "world.map"
    if isinstance(value, str):
        value = {"file": value}
    r.mapping(value, path, _MAP_KEYS)
    if "file" not in value:
        r.fail(join(path, "file"), "missing required field; expected the path of a map file")
    text = r.text(value["file"], join(path, "file"), nonempty=True)
    file = Path(text).expanduser()
    if not file.is_absolute() and base is not None:
        file = base / file
    if "format" in value:
        fmt_name = r.choice(value["format"], join(path, "format"), MAP_FORMATS, "map format")
    else:
        fmt_name = r.build(path, map_format, file)
    kwargs: dict[str, Any] = {}
    if "unknown" in value:
        if fmt_name != "ros":
            r.fail(join(path, "unknown"), "applies to ROS maps only (format: ros)")
        kwargs["unknown"] = r.choice(
            value["unknown"], join(path, "unknown"), ("occupied", "free"), "unknown rule"
        )
    for key in ("resolution", "origin"):
        if key in value and fmt_name != "movingai":
            r.fail(join(path, key), "applies to MovingAI maps only; a ROS map.yaml sets it")
    if "resolution" in value:
        kwargs["resolution"] = r.number(value["resolution"], join(path, "resolution"))
    if "origin" in value:
        kwargs["origin"] = tuple(r.point(value["origin"], join(path, "origin")))
    return r.build(path, MapFile, str(file.resolve()), fmt_name, **kwargs)


def _world(r: Reader, data: dict[str, Any], base: Path | None) -> tuple[BBox, OccupancyGrid | None]:
    """The bounds and the optional grid of the ``world`` section."""
    world_data = r.section(data, "world", ("bounds", "map"))
    grid = None
    if world_data.get("map") is not None:
        ref = _map_file(r, world_data["map"], base)
        try:
            grid = ref.load()
        except ScenarioError as err:
            raise ScenarioError(f"{r.label}: world.map: {err}") from None
    if "bounds" in world_data:
        bounds_list = r.numbers(world_data["bounds"], "world.bounds", 4, "[xmin, ymin, xmax, ymax]")
        bounds = r.build("world", as_bounds, bounds_list, "bounds")
    elif grid is not None:
        bounds = grid.bounds
    else:
        r.fail("world.bounds", "missing required field; expected [xmin, ymin, xmax, ymax]")
    return bounds, grid


def _parse(data: Any, label: str, default_name: str, base: Path | None = None) -> Scenario:
    r = Reader(label)
    if data is None:
        r.fail("", "the scenario is empty; expected a mapping with world, robot and goal")
    if not isinstance(data, dict):
        r.fail(
            "",
            f"expected a mapping at the top level (world, robot, goal, ...), "
            f"got {kind_of(data)} {fmt(data, 60)}",
        )
    r.mapping(data, "", _TOP_KEYS)
    name = r.text(data["name"], "name", nonempty=True) if "name" in data else default_name
    description = r.text(data["description"], "description") if "description" in data else ""

    bounds, grid = _world(r, data, base)
    raw_obstacles = data.get("obstacles")
    if raw_obstacles is None:
        raw_obstacles = []
    if not isinstance(raw_obstacles, list):
        r.fail("obstacles", f"expected a list of obstacles, got {kind_of(raw_obstacles)}")
    obstacles = [
        _obstacle(r, item, f"obstacles[{i}]", bounds) for i, item in enumerate(raw_obstacles)
    ]
    world = r.build("world", World, bounds, obstacles, grid)

    robot_data = r.section(data, "robot", _ROBOT_KEYS, ("start",))
    robot_kwargs = _numbers_of(r, robot_data, "robot", _ROBOT_KEYS[1:])
    start = r.point(robot_data["start"], "robot.start")
    robot = r.build("robot", RobotSpec, start, **robot_kwargs)

    sensor_data = r.section(data, "sensor", _SENSOR_KEYS)
    sensor = r.build("sensor", SensorSpec, **_numbers_of(r, sensor_data, "sensor", _SENSOR_KEYS))

    goal_data = r.section(data, "goal", _GOAL_KEYS, ("position",))
    position = r.point(goal_data["position"], "goal.position")
    goal_kwargs = _numbers_of(r, goal_data, "goal", ("tolerance",))
    x, y = position
    goal_motion = _motion(r, goal_data.get("motion"), "goal.motion", bounds, (x, y, x, y), "goal")
    goal = r.build("goal", GoalSpec, position, motion=goal_motion, **goal_kwargs)

    sim_data = r.section(data, "sim", _SIM_KEYS)
    sim = r.build("sim", SimSpec, **_numbers_of(r, sim_data, "sim", _SIM_KEYS))

    scen = None
    if data.get("scen") is not None:
        scen_data = r.mapping(data["scen"], "scen", _SCEN_KEYS)
        for key in _SCEN_KEYS:
            if key not in scen_data:
                r.fail(join("scen", key), "missing required field")
        scen_file = r.text(scen_data["file"], "scen.file", nonempty=True)
        row = scen_data["row"]
        if isinstance(row, bool) or not isinstance(row, int) or row < 0:
            r.fail("scen.row", f"expected a non-negative integer, got {fmt(row)}")
        octile = r.number(scen_data["optimal_length"], "scen.optimal_length")
        scen = r.build("scen", ScenRef, scen_file, row, octile)

    return Scenario(name, world, robot, sensor, goal, sim, description, source=label, scen=scen)


def scenario_from_dict(data: Mapping[str, Any], source: str = "<dict>") -> Scenario:
    """Build a ``Scenario`` from parsed data; ``source`` labels the error messages."""
    plain = dict(data) if isinstance(data, Mapping) else data
    return _parse(plain, source, "unnamed")


def _builtin_files() -> dict[str, Traversable]:
    """Built-in scenario files by name (file stem), sorted."""
    try:
        entries = list(BUILTIN_DIR.iterdir())
    except (FileNotFoundError, NotADirectoryError):
        return {}
    found = {}
    for entry in entries:
        stem, dot, suffix = entry.name.rpartition(".")
        if dot and suffix in ("yaml", "yml") and entry.is_file():
            found[stem] = entry
    return dict(sorted(found.items()))


def _read_yaml(text: str, label: str) -> Any:
    try:
        return yaml.load(text, Loader=StrictLoader)
    except yaml.YAMLError as err:
        mark = getattr(err, "problem_mark", None)
        where = f"line {mark.line + 1}, column {mark.column + 1}: " if mark is not None else ""
        problem = getattr(err, "problem", None) or str(err).splitlines()[0]
        raise ScenarioError(f"{label}: {where}invalid YAML: {problem}") from None


def _load_text(text: str, label: str, default_name: str, base: Path | None = None) -> Scenario:
    data = _read_yaml(text, label)
    if data is None:
        raise ScenarioError(
            f"{label}: the file is empty; expected a mapping with world, robot and goal"
        )
    return _parse(data, label, default_name, base)


def _not_found(source: str, as_path: bool) -> ScenarioError:
    names = list(_builtin_files())
    available = ", ".join(names) if names else "(none installed)"
    hint = suggestion(Path(source).stem if as_path else source, names)
    if as_path:
        return ScenarioError(
            f"scenario file {source!r} not found; built-in scenarios: {available}{hint}"
        )
    return ScenarioError(
        f"unknown scenario {source!r}: not a built-in name and no such file; "
        f"built-in scenarios: {available}{hint}"
    )


def _read_text(path: Path) -> str:
    label = str(path)
    if path.is_dir():
        raise ScenarioError(
            f"{label}: is a directory; expected a scenario .yaml file (wolfnav bench "
            "--scenarios DIR runs every scenario of a folder)"
        )
    if not path.exists():
        raise _not_found(label, as_path=True)
    try:
        return path.read_text(encoding="utf-8")
    except UnicodeDecodeError as err:
        raise ScenarioError(
            f"{label}: expected UTF-8 text, got undecodable bytes ({err.reason})"
        ) from None
    except OSError as err:
        raise ScenarioError(f"{label}: cannot read the file ({err.strerror})") from None


def _is_ros_map(data: Any) -> bool:
    """A ROS map_server ``map.yaml`` (an ``image`` key, or the ``resolution`` and ``origin``
    of one whose image line is missing), not a scenario file."""
    if not isinstance(data, dict) or "world" in data:
        return False
    return "image" in data or {"resolution", "origin"} <= data.keys()


_IMAGE_SUFFIXES = (".pgm", ".png", ".bmp", ".jpg", ".jpeg", ".tif", ".tiff", ".gif")


def _load_path(path: Path, map_options: dict[str, Any]) -> Scenario:
    label = str(path)
    suffix = path.suffix.lower()
    if suffix == ".map":
        return _load_map(path, "movingai", map_options)
    if suffix == ".scen":
        raise ScenarioError(
            f"{label}: a MovingAI .scen file lists problems of a map; run its map with one of "
            f"them: wolfnav run MAP.map --scen {label} --row K"
        )
    if suffix in _IMAGE_SUFFIXES:
        raise ScenarioError(
            f"{label}: an image; pass the ROS map.yaml that names it (image: {path.name}, "
            "resolution, origin, thresholds)"
        )
    text = _read_text(path)
    data = _read_yaml(text, label)
    if _is_ros_map(data):
        return _load_map(path, "ros", map_options)
    given = [k for k, v in map_options.items() if v is not None]
    if given:
        raise ScenarioError(
            f"{label}: the map options {', '.join(given)} apply only to map files (a MovingAI "
            f".map or a ROS map.yaml); a scenario file sets the robot, sensor and goal itself"
        )
    if data is None:
        raise ScenarioError(
            f"{label}: the file is empty; expected a mapping with world, robot and goal"
        )
    return _parse(data, label, path.stem, path.parent)


def _load_map(path: Path, fmt_name: str, options: dict[str, Any]) -> Scenario:
    from wolfnav.world.maps.scenarios import load_map_scenario

    if not path.is_file():
        what = "a MovingAI .map file" if fmt_name == "movingai" else "a ROS map.yaml file"
        raise ScenarioError(f"{path}: file not found; expected {what}")
    return load_map_scenario(path, fmt_name, **options)


def _looks_like_path(source: str) -> bool:
    return "/" in source or "\\" in source or source.endswith((".yaml", ".yml", ".map"))


def load_scenario(
    source: str | Path | Mapping[str, Any],
    start: Sequence[float] | None = None,
    goal: Sequence[float] | None = None,
    radius: float | None = None,
    sensor_range: float | None = None,
    scen: str | Path | None = None,
    row: int | None = None,
    *,
    unknown: str | None = None,
) -> Scenario:
    """Load a scenario from a built-in name, a YAML path, a map file, or a parsed mapping.

    A bare name (no slash, no ``.yaml``) that names a built-in wins over a file of that name
    in the working directory. A map file is a ROS map_server ``map.yaml`` (give ``start`` and
    ``goal`` in world metres) or a MovingAI ``.map`` (give ``start`` and ``goal`` as MovingAI
    cells ``(x, y)``, or ``scen`` and ``row``: the 0-based problem of a ``.scen`` file).
    ``radius``, ``sensor_range`` (metres) and ``unknown`` (ROS maps: ``occupied`` or
    ``free``) override the defaults derived from the map's resolution
    (:func:`wolfnav.world.maps.scenarios.scenario_from_grid`, ``docs/real-maps.md``).
    """
    options: dict[str, Any] = {
        "start": start,
        "goal": goal,
        "radius": radius,
        "sensor_range": sensor_range,
        "scen": scen,
        "row": row,
        "unknown": unknown,
    }
    if isinstance(source, Mapping):
        return _no_map_options(scenario_from_dict(source), options)
    if isinstance(source, Path):
        return _load_path(source, options)
    if not isinstance(source, str):
        raise ScenarioError(
            f"expected a scenario name, a path or a mapping, got {type(source).__name__}"
        )
    if not _looks_like_path(source):
        builtins = _builtin_files()
        if source in builtins:
            entry = builtins[source]
            scenario = _load_text(entry.read_text(encoding="utf-8"), entry.name, source)
            return _no_map_options(scenario, options)
        if Path(source).exists():
            return _load_path(Path(source), options)
        raise _not_found(source, as_path=False)
    return _load_path(Path(source), options)


def _no_map_options(scenario: Scenario, options: dict[str, Any]) -> Scenario:
    given = [k for k, v in options.items() if v is not None]
    if given:
        raise ScenarioError(
            f"{scenario.source or scenario.name}: the map options {', '.join(given)} apply only "
            f"to map files (a MovingAI .map or a ROS map.yaml); a scenario sets the robot, "
            f"sensor and goal itself"
        )
    return scenario


def list_scenarios() -> list[tuple[str, str]]:
    """``(name, description)`` of every built-in scenario, sorted by name."""
    out = []
    for name, entry in _builtin_files().items():
        try:
            data = yaml.safe_load(entry.read_text(encoding="utf-8"))
        except (yaml.YAMLError, OSError, UnicodeDecodeError):
            data = None
        description = data.get("description", "") if isinstance(data, dict) else ""
        out.append((name, description if isinstance(description, str) else ""))
    return out
