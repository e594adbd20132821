"""Reading a scenario from its YAML form: every field checked, every error a
``ScenarioError`` naming the file, the field path and what was expected (see
:class:`~wolfnav.world.validation.Reader`).
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

import yaml

from wolfnav.errors import ScenarioError
from wolfnav.world._util import StrictLoader, as_bounds, fmt
from wolfnav.world.geometry import SHAPE_TYPES, BBox, Circle, Polygon, Rectangle, Shape
from wolfnav.world.maps.grid import OccupancyGrid
from wolfnav.world.maps.mapfile import MAP_FORMATS, MapFile, map_format
from wolfnav.world.motion import MOTION_TYPES, LinearMotion, Motion, StaticMotion, WaypointMotion
from wolfnav.world.specs import GoalSpec, RobotSpec, Scenario, ScenRef, SensorSpec, SimSpec
from wolfnav.world.validation import Reader, join, kind_of
from wolfnav.world.world import Obstacle, World

__all__ = ["parse_scenario", "read_yaml", "scenario_from_dict"]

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


def parse_scenario(data: Any, label: str, default_name: str, base: Path | None = None) -> Scenario:
    """The ``Scenario`` of parsed YAML ``data`` (named ``default_name`` unless it has a
    name; a map file is relative to ``base``); errors name ``label`` and the field path."""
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
    return parse_scenario(plain, source, "unnamed")


def read_yaml(text: str, label: str) -> Any:
    """The YAML document of ``text`` (duplicate keys refused); a syntax error is a
    ``ScenarioError`` naming ``label``, the line and the column."""
    try:
        return yaml.load(text, Loader=StrictLoader)
    except yaml.YAMLError as err:
        mark = getattr(err, "problem_mark", None)
        where = f"line {mark.line + 1}, column {mark.column + 1}: " if mark is not None else ""
        problem = getattr(err, "problem", None) or str(err).splitlines()[0]
        raise ScenarioError(f"{label}: {where}invalid YAML: {problem}") from None
