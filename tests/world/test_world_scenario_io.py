"""Scenario loading: built-ins by name, paths, dicts, defaults, and the to_dict round trip."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest
import yaml

from wolfnav.errors import ScenarioError
from wolfnav.world import (
    Circle,
    GoalSpec,
    LinearMotion,
    Obstacle,
    RobotSpec,
    Scenario,
    SensorSpec,
    SimSpec,
    WaypointMotion,
    World,
    list_scenarios,
    load_scenario,
    scenario_from_dict,
)
from wolfnav.world import load as load_module

DESIGN_EXAMPLE = """\
name: my-cup
world: {bounds: [-5, -5, 55, 55]}
robot: {start: [0, 0], heading: 0.0, radius: 0.5, max_speed: 1.0, max_turn_rate: 3.14}
sensor: {range: 6.0, fov: 6.2832, beams: 120}
goal: {position: [45, 45], tolerance: 0.5}          # optional motion: as for obstacles
obstacles:
  - {type: rectangle, min: [20, 30], max: [32, 32]}
  - {type: polygon, points: [[0, 10], [5, 10], [5, 12]]}
  - {type: circle, center: [30, 10], radius: 1.5,
     motion: {type: linear, velocity: [-0.4, 0.3], bounce: true}}
  - {type: circle, center: [10, 27], radius: 1.0,
     motion: {type: waypoints, points: [[10, 27], [30, 27]], speed: 0.5, loop: true}}
sim: {dt: 0.1, max_steps: 3000}
"""

BUILTINS = [name for name, _ in list_scenarios()]


def test_design_example_loads(tmp_path: Path) -> None:
    path = tmp_path / "my-cup.yaml"
    path.write_text(DESIGN_EXAMPLE, encoding="utf-8")
    s = load_scenario(path)
    assert s.name == "my-cup"
    assert s.source == str(path)
    assert s.world.bounds == (-5.0, -5.0, 55.0, 55.0)
    assert s.sensor.fov == 2 * math.pi  # 6.2832 is the full circle written with 4 decimals
    assert s.robot.max_turn_rate == 3.14
    assert [o.shape.kind for o in s.world.obstacles] == ["rectangle", "polygon", "circle", "circle"]
    assert len(s.world.static_obstacles) == 2 and len(s.world.moving_obstacles) == 2
    bouncer = s.world.obstacles[2].motion
    assert isinstance(bouncer, LinearMotion) and bouncer.bounce
    assert bouncer.bounds == s.world.bounds
    assert bouncer.extent == (28.5, 8.5, 31.5, 11.5)
    patrol = s.world.obstacles[3].motion
    assert isinstance(patrol, WaypointMotion) and patrol.loop and patrol.speed == 0.5
    assert load_scenario(str(path)) == s


def test_defaults_of_a_minimal_file(tmp_path: Path) -> None:
    path = tmp_path / "tiny.yml"
    path.write_text(
        "world: {bounds: [0, 0, 10, 10]}\nrobot: {start: [1, 1]}\ngoal: {position: [9, 9]}\n",
        encoding="utf-8",
    )
    s = load_scenario(path)
    assert s.name == "tiny"
    assert s.description == ""
    assert s.world.obstacles == ()
    assert s.robot == RobotSpec([1, 1], 0.0, 0.5, 1.0, math.pi)
    assert s.sensor == SensorSpec(6.0, 2 * math.pi, 120, 0.0)
    assert s.goal == GoalSpec([9, 9], 0.5)
    assert s.sim == SimSpec(0.1, 3000, 30.0, 1.0)
    np.testing.assert_array_equal(s.goal.position_at(100.0), [9, 9])


def test_numbers_may_be_ints_or_floats(tmp_path: Path) -> None:
    path = tmp_path / "ints.yaml"
    path.write_text(
        "world: {bounds: [0.0, 0, 10, 10.5]}\nrobot: {start: [1, 1.5], radius: 1}\n"
        "goal: {position: [9, 9]}\nsensor: {beams: 90.0, range: 5}\nsim: {max_steps: 100.0}\n",
        encoding="utf-8",
    )
    s = load_scenario(path)
    assert s.sensor.beams == 90 and isinstance(s.sensor.beams, int)
    assert s.sim.max_steps == 100 and isinstance(s.sim.max_steps, int)
    assert s.robot.radius == 1.0


def test_moving_goal(tmp_path: Path) -> None:
    data = {
        "world": {"bounds": [0, 0, 10, 10]},
        "robot": {"start": [1, 1]},
        "goal": {
            "position": [5, 5],
            "motion": {"type": "linear", "velocity": [1, 0], "bounce": True},
        },
    }
    s = scenario_from_dict(data)
    np.testing.assert_allclose(s.goal.position_at(3.0), [8, 5])
    np.testing.assert_allclose(s.goal.position_at(7.0), [8, 5])  # bounced off x = 10 at t = 5
    np.testing.assert_allclose(s.goal.velocity_at(7.0), [-1, 0])
    assert s.name == "unnamed" and s.source == "<dict>"


@pytest.mark.parametrize("name", BUILTINS)
def test_every_builtin_loads_and_round_trips(name: str) -> None:
    s = load_scenario(name)
    assert s.source == f"{name}.yaml"
    again = scenario_from_dict(yaml.safe_load(yaml.safe_dump(s.to_dict())))
    assert again == s
    assert load_scenario(Path(load_module.BUILTIN_DIR.joinpath(f"{name}.yaml"))) == s


def test_list_scenarios_is_sorted_and_described(tmp_path: Path, monkeypatch) -> None:
    library = tmp_path / "lib"
    library.mkdir()
    body = "world: {bounds: [0, 0, 10, 10]}\nrobot: {start: [1, 1]}\ngoal: {position: [9, 9]}\n"
    (library / "b-room.yaml").write_text(f"description: Second.\n{body}", encoding="utf-8")
    (library / "a-open.yml").write_text(f"description: First.\n{body}", encoding="utf-8")
    (library / "c-plain.yaml").write_text(body, encoding="utf-8")
    (library / "notes.txt").write_text("not a scenario", encoding="utf-8")
    monkeypatch.setattr(load_module, "BUILTIN_DIR", library)
    assert list_scenarios() == [("a-open", "First."), ("b-room", "Second."), ("c-plain", "")]
    s = load_scenario("b-room")
    assert s.name == "b-room" and s.description == "Second." and s.source == "b-room.yaml"
    with pytest.raises(ScenarioError, match="did you mean 'a-open'"):
        load_scenario("a-opne")


def test_builtin_error_messages_name_the_file(tmp_path: Path, monkeypatch) -> None:
    library = tmp_path / "lib"
    library.mkdir()
    (library / "cup.yaml").write_text(
        "world: {bounds: [0, 0, 10, 10]}\nrobot: {start: [1, 1]}\ngoal: {position: [9, 9]}\n"
        "obstacles:\n  - {type: circle, center: [5, 5], radius: 1}\n"
        "  - {type: circle, center: [7, 7], radius: 1}\n"
        "  - {type: circle, center: [3, 7], radius: -1}\n",
        encoding="utf-8",
    )
    monkeypatch.setattr(load_module, "BUILTIN_DIR", library)
    with pytest.raises(ScenarioError) as info:
        load_scenario("cup")
    assert str(info.value) == "cup.yaml: obstacles[2].radius: expected a positive number, got -1"


def test_round_trip_of_a_programmatic_scenario() -> None:
    bounds = (0.0, 0.0, 30.0, 20.0)
    circle = Circle([20, 10], 1.0)
    world = World(
        bounds,
        [
            Obstacle(circle, LinearMotion([0.3, -0.2], True, bounds, circle.bbox())),
            Obstacle(Circle([10, 15], 2.0), WaypointMotion([[10, 15], [10, 5]], 0.7)),
        ],
    )
    s = Scenario(
        "prog",
        world,
        RobotSpec([2, 2], heading=0.3),
        SensorSpec(beams=36, noise_std=0.05),
        GoalSpec([28, 18], motion=WaypointMotion([[28, 18], [25, 18]], 0.2, loop=True)),
        SimSpec(dt=0.05, stuck_progress=0.0),
        description="a test",
    )
    data = s.to_dict()
    assert yaml.safe_load(yaml.safe_dump(data)) == data
    back = scenario_from_dict(data, source="x")
    assert back == s
    assert back.source == "x"
    assert back.world.primitives(3.0) == s.world.primitives(3.0)


def test_scenario_rejects_infeasible_start_when_built_in_code() -> None:
    world = World((0, 0, 10, 10), [Circle([2, 2], 1.0)])
    with pytest.raises(ScenarioError, match=r"^demo: robot.start: expected free space"):
        Scenario("demo", world, RobotSpec([2, 2]), SensorSpec(), GoalSpec([8, 8]), SimSpec())


def test_bare_name_prefers_builtin_over_local_file(tmp_path: Path, monkeypatch) -> None:
    library = tmp_path / "lib"
    library.mkdir()
    body = "world: {bounds: [0, 0, 10, 10]}\nrobot: {start: [1, 1]}\ngoal: {position: [9, 9]}\n"
    (library / "cup.yaml").write_text("description: built-in\n" + body, encoding="utf-8")
    work = tmp_path / "work"
    work.mkdir()
    (work / "cup").write_text("description: local\n" + body, encoding="utf-8")
    (work / "mine").write_text("description: local\n" + body, encoding="utf-8")
    monkeypatch.setattr(load_module, "BUILTIN_DIR", library)
    monkeypatch.chdir(work)
    assert load_scenario("cup").description == "built-in"
    assert load_scenario("mine").description == "local"
    assert load_scenario("./cup").description == "local"
