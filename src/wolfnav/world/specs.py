"""What a scenario is made of besides its world: the robot, its sensor, the goal, the
episode's timing, and the ``Scenario`` that holds them, checked for feasibility when built
(start and goal inside the bounds and out of obstacles, a moving goal that stays inside,
moving things whose paths stay clear of the static obstacles: :mod:`wolfnav.world.paths`).
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from wolfnav.errors import ParameterError, ScenarioError
from wolfnav.world._util import ArrayEq, as_count, as_point, as_real, fmt
from wolfnav.world.bounce import body_arrays
from wolfnav.world.maps.grid import OccupancyGrid
from wolfnav.world.maps.mapfile import map_format
from wolfnav.world.motion import LinearMotion, Motion, StaticMotion
from wolfnav.world.paths import check_motions
from wolfnav.world.world import World

__all__ = [
    "MAX_BEAMS",
    "MAX_SENSOR_RANGE",
    "MAX_STEPS",
    "MIN_RADIUS",
    "GoalSpec",
    "RobotSpec",
    "ScenRef",
    "Scenario",
    "SensorSpec",
    "SimSpec",
    "goal_leaves_bounds",
]

TWO_PI = 2.0 * math.pi
# A field of view written with a few decimals of 2π (6.2832) means the full circle.
_FOV_SLACK = 1e-3

# Bounds on a scenario's sizes that keep an episode's arrays to a few hundred megabytes.
MAX_BEAMS = 100_000
MIN_RADIUS = 1e-6
MAX_SENSOR_RANGE = 1e6
MAX_STEPS = 10_000_000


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
        motion = self.goal.motion
        if isinstance(motion, LinearMotion) and motion.bounce and not motion.is_static:
            body = body_arrays(None, self.goal.position)
            bound = motion.within(self.world.arena, body, "goal.motion")
            goal = GoalSpec(self.goal.position, self.goal.tolerance, bound)
            object.__setattr__(self, "goal", goal)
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
    check_motions(s.world, s.goal.position, s.goal.motion, s.sim.duration, fail)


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
