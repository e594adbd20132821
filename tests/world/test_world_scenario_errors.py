"""Malformed scenario files: each error names the file, the field path and the expectation."""

from __future__ import annotations

import copy
from collections.abc import Callable
from pathlib import Path
from typing import Any

import pytest
import yaml

from wolfnav.errors import ScenarioError
from wolfnav.world import load as load_module
from wolfnav.world import load_scenario, scenario_from_dict

BASE: dict[str, Any] = {
    "name": "cup",
    "world": {"bounds": [0, 0, 20, 20]},
    "robot": {"start": [1, 1]},
    "goal": {"position": [18, 18]},
    "obstacles": [
        {"type": "circle", "center": [5, 5], "radius": 1},
        {"type": "rectangle", "min": [8, 8], "max": [10, 12]},
        {"type": "polygon", "points": [[12, 2], [15, 2], [14, 5]]},
    ],
}


def edit(change: Callable[[dict[str, Any]], Any]) -> dict[str, Any]:
    data = copy.deepcopy(BASE)
    change(data)
    return data


def obstacle(**fields: Any) -> Callable[[dict[str, Any]], Any]:
    return lambda d: d["obstacles"].append(fields)


def section(name: str, **fields: Any) -> Callable[[dict[str, Any]], Any]:
    return lambda d: d.setdefault(name, {}).update(fields)


# (id, edit applied to BASE, fragment that must appear after "cup.yaml: ")
CASES: list[tuple[str, Callable[[dict[str, Any]], Any], str]] = [
    (
        "negative-radius",
        lambda d: d["obstacles"].__setitem__(
            2, {"type": "circle", "center": [15, 5], "radius": -1}
        ),
        "obstacles[2].radius: expected a positive number, got -1",
    ),
    (
        "missing-bounds",
        lambda d: d["world"].pop("bounds"),
        "world.bounds: missing required field; expected [xmin, ymin, xmax, ymax]",
    ),
    (
        "missing-world",
        lambda d: d.pop("world"),
        "world.bounds: missing required field",
    ),
    (
        "missing-goal-position",
        lambda d: d["goal"].pop("position"),
        "goal.position: missing required field; expected a point [x, y]",
    ),
    (
        "missing-robot",
        lambda d: d.pop("robot"),
        "robot.start: missing required field; expected a point [x, y]",
    ),
    (
        "radius-is-text",
        section("robot", radius="big"),
        "robot.radius: expected a number, got a string 'big'",
    ),
    (
        "boolean-is-not-a-number",
        section("sensor", range=True),
        "sensor.range: expected a number, got a boolean true",
    ),
    (
        "yaml11-exponent-text",
        section("sim", dt="1e-2"),
        "sim.dt: expected a number, got a string '1e-2' (text, not a number",
    ),
    (
        "nan-heading",
        section("robot", heading=float("nan")),
        "robot.heading: expected a finite number, got nan",
    ),
    (
        "inf-in-point",
        section("goal", position=[float("inf"), 3]),
        "goal.position[0]: expected a finite number, got inf",
    ),
    (
        "nan-in-polygon",
        obstacle(type="polygon", points=[[1, 15], [3, 15], [2, float("nan")]]),
        "obstacles[3].points[2][1]: expected a finite number, got nan",
    ),
    (
        "bounds-inverted",
        section("world", bounds=[5, 0, 5, 10]),
        "world.bounds: expected xmin < xmax and ymin < ymax, got [5, 0, 5, 10]",
    ),
    (
        "bounds-wrong-length",
        section("world", bounds=[0, 0, 10]),
        "world.bounds: expected [xmin, ymin, xmax, ymax] (4 numbers), got a list of 3",
    ),
    (
        "point-wrong-length",
        section("robot", start=[1, 2, 3]),
        "robot.start: expected a point [x, y] (2 numbers), got a list of 3 [1, 2, 3]",
    ),
    (
        "point-not-a-list",
        obstacle(type="circle", center=3, radius=1),
        "obstacles[3].center: expected a point [x, y] (2 numbers), got a number 3",
    ),
    (
        "unknown-obstacle-type",
        obstacle(type="circel", center=[15, 15], radius=1),
        "obstacles[3].type: unknown obstacle type 'circel'; expected one of circle, polygon, "
        "rectangle; did you mean 'circle'?",
    ),
    (
        "missing-obstacle-type",
        obstacle(center=[15, 15], radius=1),
        "obstacles[3].type: missing required field; expected one of circle, polygon, rectangle",
    ),
    (
        "unknown-key-suggests",
        lambda d: d["obstacles"][0].update(centre=d["obstacles"][0].pop("center")),
        "obstacles[0].centre: unknown key; did you mean 'center'?",
    ),
    (
        "unknown-top-level-key",
        lambda d: d.update(obstacle=d.pop("obstacles")),
        "obstacle: unknown key; did you mean 'obstacles'?",
    ),
    (
        "unknown-key-lists-valid",
        section("robot", colour="red"),
        "robot.colour: unknown key; expected one of heading, max_speed, max_turn_rate, "
        "radius, start",
    ),
    (
        "key-of-another-type",
        obstacle(type="rectangle", min=[15, 15], max=[16, 16], radius=2),
        "obstacles[3].radius: unknown key; expected one of max, min, motion, type",
    ),
    (
        "polygon-two-points",
        obstacle(type="polygon", points=[[1, 15], [3, 15]]),
        "obstacles[3].points: expected at least 3 points, got 2",
    ),
    (
        "polygon-self-intersecting",
        obstacle(type="polygon", points=[[1, 14], [3, 16], [3, 14], [1, 16]]),
        "obstacles[3].points: expected a simple polygon whose edges do not cross, "
        "got a self-intersecting one (near [2, 15])",
    ),
    (
        "polygon-zero-area",
        obstacle(type="polygon", points=[[1, 14], [2, 15], [3, 16]]),
        "obstacles[3].points: expected a polygon with positive area, got zero area",
    ),
    (
        "rectangle-min-above-max",
        obstacle(type="rectangle", min=[15, 15], max=[14, 17]),
        "obstacles[3].max: expected greater than min [15, 15] in both coordinates, got [14, 17]",
    ),
    (
        "unknown-motion-type",
        obstacle(type="circle", center=[15, 15], radius=1, motion={"type": "lineer"}),
        "obstacles[3].motion.type: unknown motion type 'lineer'; expected one of linear, "
        "static, waypoints; did you mean 'linear'?",
    ),
    (
        "motion-missing-velocity",
        obstacle(type="circle", center=[15, 15], radius=1, motion={"type": "linear"}),
        "obstacles[3].motion.velocity: missing required field; expected a velocity [vx, vy]",
    ),
    (
        "motion-bounce-not-bool",
        obstacle(
            type="circle",
            center=[15, 15],
            radius=1,
            motion={"type": "linear", "velocity": [1, 0], "bounce": "yes"},
        ),
        "obstacles[3].motion.bounce: expected true or false, got a string 'yes'",
    ),
    (
        "waypoints-one-point",
        obstacle(
            type="circle",
            center=[15, 15],
            radius=1,
            motion={"type": "waypoints", "points": [[15, 15]], "speed": 1},
        ),
        "obstacles[3].motion.points: expected at least 2 points, got 1",
    ),
    (
        "waypoints-zero-speed",
        obstacle(
            type="circle",
            center=[15, 15],
            radius=1,
            motion={"type": "waypoints", "points": [[15, 15], [16, 15]], "speed": 0},
        ),
        "obstacles[3].motion.speed: expected a positive number, got 0",
    ),
    (
        "goal-waypoints-negative-speed",
        section("goal", motion={"type": "waypoints", "points": [[18, 18], [17, 18]], "speed": -1}),
        "goal.motion.speed: expected a positive number, got -1",
    ),
    (
        "bouncing-obstacle-outside",
        obstacle(
            type="circle",
            center=[19.5, 15],
            radius=1,
            motion={"type": "linear", "velocity": [1, 0], "bounce": True},
        ),
        "obstacles[3].motion.bounce: expected the obstacle to start inside world.bounds "
        "[0, 0, 20, 20] to bounce off its walls, got a bounding box [18.5, 14, 20.5, 16]",
    ),
    (
        "beams-fraction",
        section("sensor", beams=12.5),
        "sensor.beams: expected a positive integer, got 12.5",
    ),
    ("beams-zero", section("sensor", beams=0), "sensor.beams: expected a positive integer, got 0"),
    (
        "fov-too-wide",
        section("sensor", fov=7),
        "sensor.fov: expected an angle in (0, 2π] radians, got 7",
    ),
    (
        "fov-zero",
        section("sensor", fov=0),
        "sensor.fov: expected an angle in (0, 2π] radians, got 0",
    ),
    (
        "noise-negative",
        section("sensor", noise_std=-0.1),
        "sensor.noise_std: expected a non-negative number, got -0.1",
    ),
    (
        "max-steps-negative",
        section("sim", max_steps=-5),
        "sim.max_steps: expected a positive integer, got -5",
    ),
    ("dt-zero", section("sim", dt=0), "sim.dt: expected a positive number, got 0"),
    (
        "tolerance-negative",
        section("goal", tolerance=-1),
        "goal.tolerance: expected a positive number, got -1",
    ),
    (
        "start-outside-bounds",
        section("robot", start=[-1, 1]),
        "robot.start: expected a point inside world.bounds [0, 0, 20, 20], got [-1, 1]",
    ),
    (
        "start-disc-crosses-wall",
        section("robot", start=[0.2, 1]),
        "robot.start: expected the robot (radius 0.5) to fit inside world.bounds [0, 0, 20, 20], "
        "got [0.2, 1], 0.2 from a wall",
    ),
    (
        "start-inside-obstacle",
        section("robot", start=[9, 10]),
        "robot.start: expected free space, got [9, 10] inside obstacles[1] (rectangle) at t = 0",
    ),
    (
        "start-within-radius",
        section("robot", start=[5, 6.3]),
        "robot.start: expected at least robot.radius 0.5 from every obstacle, got [5, 6.3], "
        "0.3 from obstacles[0] (circle) at t = 0",
    ),
    (
        "start-overlaps-moving-obstacle",
        obstacle(
            type="circle", center=[2, 1], radius=0.8, motion={"type": "linear", "velocity": [1, 0]}
        ),
        "robot.start: expected at least robot.radius 0.5 from every obstacle, got [1, 1], "
        "0.2 from obstacles[3] (circle, moving) at t = 0",
    ),
    (
        "goal-inside-obstacle",
        section("goal", position=[13.5, 3]),
        "goal.position: expected a point outside every static obstacle, got [13.5, 3] inside "
        "obstacles[2] (polygon)",
    ),
    (
        "goal-outside-bounds",
        section("goal", position=[25, 3]),
        "goal.position: expected a point inside world.bounds [0, 0, 20, 20], got [25, 3]",
    ),
    (
        "obstacles-not-a-list",
        lambda d: d.update(obstacles={"type": "circle"}),
        "obstacles: expected a list of obstacles, got a mapping",
    ),
    (
        "obstacle-not-a-mapping",
        lambda d: d["obstacles"].append([1, 2]),
        "obstacles[3]: expected a mapping with a type (circle, polygon, rectangle), "
        "got a list [1, 2]",
    ),
    (
        "section-not-a-mapping",
        lambda d: d.update(sensor=[1, 2]),
        "sensor: expected a mapping, got a list",
    ),
    ("name-not-text", lambda d: d.update(name=12), "name: expected text, got a number 12"),
    (
        "too-many-beams",
        section("sensor", beams=10**11),
        "sensor.beams: expected an integer in 1..100000, got 100000000000",
    ),
    (
        "too-many-steps",
        section("sim", max_steps=10**8),
        "sim.max_steps: expected an integer in 1..10000000",
    ),
    (
        "radius-below-the-tolerances",
        section("robot", radius=1e-9),
        "robot.radius: expected at least 1e-06 m",
    ),
    (
        "bounds-astronomical",
        section("world", bounds=[0, 0, 1e300, 1e300]),
        "world.bounds: expected coordinates within ±1e+07 m",
    ),
    (
        "goal-drives-off-the-map",
        section("goal", motion={"type": "linear", "velocity": [2.0, 0.0]}),
        "goal.motion: the goal leaves world.bounds [0, 0, 20, 20] at t = ",
    ),
    (
        "sensor-range-beyond-the-tolerances",
        section("sensor", range=1e9),
        "sensor.range: expected at most 1e+06 m",
    ),
    (
        "goal-waypoint-off-the-map",
        section("goal", motion={"type": "waypoints", "points": [[18, 18], [25, 18]], "speed": 0.5}),
        "goal.motion: the goal leaves world.bounds",
    ),
]


def write(tmp_path: Path, text: str, name: str = "cup.yaml") -> Path:
    path = tmp_path / name
    path.write_text(text, encoding="utf-8")
    return path


def load_error(path: Path) -> str:
    with pytest.raises(ScenarioError) as info:
        load_scenario(path)
    return str(info.value)


def test_base_scenario_is_valid(tmp_path: Path) -> None:
    scenario = load_scenario(write(tmp_path, yaml.safe_dump(BASE)))
    assert scenario.name == "cup"
    assert len(scenario.world.obstacles) == 3


@pytest.mark.parametrize(("change", "fragment"), [c[1:] for c in CASES], ids=[c[0] for c in CASES])
def test_malformed_file_message(tmp_path: Path, change, fragment: str) -> None:
    path = write(tmp_path, yaml.safe_dump(edit(change)))
    message = load_error(path)
    assert message.startswith(f"{path}: ")
    assert fragment in message


def test_yaml_syntax_error_names_the_line(tmp_path: Path) -> None:
    path = write(tmp_path, "world: {bounds: [0, 0, 10, 10]}\nrobot:\n  start: [1, 1\ngoal: {}\n")
    message = load_error(path)
    assert message.startswith(f"{path}: line 4, column ")
    assert "invalid YAML" in message


def test_yaml_bad_indentation_names_the_line(tmp_path: Path) -> None:
    path = write(tmp_path, "world:\n  bounds: [0, 0, 10, 10]\n robot: 1\n")
    assert f"{path}: line 3, column 2: invalid YAML" in load_error(path)


@pytest.mark.parametrize("text", ["", "\n\n", "# only a comment\n"])
def test_empty_file(tmp_path: Path, text: str) -> None:
    path = write(tmp_path, text)
    assert load_error(path) == (
        f"{path}: the file is empty; expected a mapping with world, robot and goal"
    )


def test_top_level_not_a_mapping(tmp_path: Path) -> None:
    path = write(tmp_path, "- world\n- robot\n")
    assert f"{path}: expected a mapping at the top level (world, robot, goal, ...), got a list" in (
        load_error(path)
    )


def test_yaml_nan_and_inf_literals(tmp_path: Path) -> None:
    text = yaml.safe_dump(BASE).replace("radius: 1\n", "radius: .nan\n", 1)
    assert "obstacles[0].radius: expected a finite number, got nan" in load_error(
        write(tmp_path, text)
    )
    text = yaml.safe_dump(BASE).replace("- 20\n", "- .inf\n", 1)
    assert "world.bounds[2]: expected a finite number, got inf" in load_error(write(tmp_path, text))


def test_missing_file_lists_builtins_and_suggests(tmp_path: Path, monkeypatch) -> None:
    library = tmp_path / "builtins"
    library.mkdir()
    for name in ("cup", "maze", "narrow"):
        write(library, yaml.safe_dump(BASE), f"{name}.yaml")
    monkeypatch.setattr(load_module, "BUILTIN_DIR", library)
    missing = tmp_path / "mazee.yaml"
    with pytest.raises(ScenarioError) as info:
        load_scenario(missing)
    assert str(info.value) == (
        f"scenario file {str(missing)!r} not found; built-in scenarios: cup, maze, narrow; "
        "did you mean 'maze'?"
    )
    with pytest.raises(ScenarioError) as info:
        load_scenario("narow")
    assert str(info.value) == (
        "unknown scenario 'narow': not a built-in name and no such file; "
        "built-in scenarios: cup, maze, narrow; did you mean 'narrow'?"
    )
    with pytest.raises(ScenarioError, match=r"built-in scenarios: cup, maze, narrow$"):
        load_scenario("zzzzzz")


def test_directory_and_bad_source_type(tmp_path: Path) -> None:
    assert "is a directory" in load_error(tmp_path)
    with pytest.raises(ScenarioError, match="expected a scenario name, a path or a mapping"):
        load_scenario(42)  # type: ignore[arg-type]


def test_undecodable_file(tmp_path: Path) -> None:
    path = tmp_path / "cup.yaml"
    path.write_bytes(b"name: \xff\xfe\n")
    assert load_error(path).startswith(f"{path}: expected UTF-8 text")


def test_dict_source_is_labelled() -> None:
    data = edit(section("robot", radius=0))
    with pytest.raises(ScenarioError) as info:
        scenario_from_dict(data)
    assert str(info.value) == "<dict>: robot.radius: expected a positive number, got 0"
    with pytest.raises(ScenarioError, match=r"^mine: robot.radius"):
        scenario_from_dict(data, source="mine")
    with pytest.raises(ScenarioError, match=r"^<dict>: robot.radius"):
        load_scenario(data)


def test_a_key_given_twice_is_an_error(tmp_path):
    path = tmp_path / "cup.yaml"
    path.write_text(
        "world: {bounds: [0, 0, 20, 20]}\nrobot: {start: [1, 1]}\n"
        "goal: {position: [15, 15]}\nrobot: {start: [2, 2]}\n"
    )
    with pytest.raises(ScenarioError, match=r"line 4.*'robot' twice \(first on line 2\)"):
        load_scenario(path)
    path.write_text(
        "world: {bounds: [0, 0, 20, 20]}\nrobot: {start: [1, 1], start: [2, 2]}\n"
        "goal: {position: [15, 15]}\n"
    )
    with pytest.raises(ScenarioError, match=r"'start' twice \(first on line 2\)"):
        load_scenario(path)
    path.write_text(
        "base: &b {start: [1, 1]}\nworld: {bounds: [0, 0, 20, 20]}\n"
        "robot: {<<: *b, start: [2, 2]}\ngoal: {position: [15, 15]}\n"
    )
    with pytest.raises(ScenarioError, match="base: unknown key"):  # a merge key is no repeat
        load_scenario(path)


def test_a_goal_that_bounces_stays_inside_and_loads():
    data = edit(section("goal", motion={"type": "linear", "velocity": [2.0, 0.0], "bounce": True}))
    assert scenario_from_dict(data).goal.motion.bounce


@pytest.mark.parametrize(
    ("name", "fragment"),
    [
        ("problems.scen", "a MovingAI .scen file lists problems of a map"),
        ("map.pgm", "an image; pass the ROS map.yaml that names it"),
    ],
)
def test_map_side_files_are_named_for_what_they_are(tmp_path, name, fragment):
    path = tmp_path / name
    path.write_bytes(b"version 1\n")
    with pytest.raises(ScenarioError, match=fragment):
        load_scenario(path)


def test_a_folder_points_to_bench(tmp_path, monkeypatch):
    (tmp_path / "sweep").mkdir()
    monkeypatch.chdir(tmp_path)
    with pytest.raises(ScenarioError, match=r"is a directory.*bench --scenarios DIR"):
        load_scenario("sweep")
