"""Status ``unreachable``: an episode ends with it when the planner's memory proves that no
path to the target exists, and never in a world that has one."""

from __future__ import annotations

import json

import pytest
import yaml

from wolfnav.cli.main import main
from wolfnav.sim import simulate
from wolfnav.world import scenario_from_dict


def cut_in_two(gap: float, goal_motion: dict | None = None):
    """A 30 x 20 m arena cut by a wall at x = 14..15, except for a door of ``gap`` m at
    y = 9.6 (a robot of radius 0.5 passes a door of 1 m or more)."""
    return scenario_from_dict(cut_in_two_data(gap, goal_motion))


def cut_in_two_data(gap: float, goal_motion: dict | None = None) -> dict:
    """:func:`cut_in_two` as scenario data."""
    goal = {"position": [27, 10], "tolerance": 0.5}
    if goal_motion:
        goal["motion"] = goal_motion
    return {
        "name": f"cut-{gap}",
        "world": {"bounds": [0, 0, 30, 20]},
        "robot": {"start": [3, 10], "heading": 0.0, "radius": 0.5},
        "goal": goal,
        "obstacles": [
            {"type": "rectangle", "min": [14, 0], "max": [15, 9.6]},
            {"type": "rectangle", "min": [14, 9.6 + gap], "max": [15, 20]},
        ],
        "sim": {"max_steps": 1500},
    }


def test_mgwo_proves_a_world_cut_in_two_unreachable():
    result = simulate(cut_in_two(0.7), planner="mgwo", seed=0)
    assert result.status == "unreachable"
    assert not result.oracle.reachable
    assert result.metrics.collisions == 0
    assert result.metrics.sim_time < 60.0  # soon after the wall is seen, not at the timeout


def test_a_door_the_robot_fits_through_is_taken_not_claimed_closed():
    result = simulate(cut_in_two(1.6), planner="mgwo", seed=0)
    assert result.status == "reached"


def test_a_door_narrower_than_the_inflated_memory_allows_is_still_taken():
    # 1.2 m: the robot (1 m) fits with 10 cm a side, but D* Lite's memory, inflated by its
    # radius and margin on 0.25 m cells, closes the door. Its relaxed problem does not:
    # the planner follows that route, passes the door keeping half its margin, and must
    # neither stop in front of it (stuck, as before the relaxed route) nor claim it closed.
    result = simulate(cut_in_two(1.2), planner="dstar-lite", seed=0)
    assert result.status == "reached"
    assert result.metrics.min_clearance > 0


def test_a_moving_target_is_never_claimed_unreachable():
    motion = {"type": "linear", "velocity": [0.0, 0.01]}
    result = simulate(cut_in_two(0.7, motion), planner="mgwo", seed=0, max_steps=600)
    assert result.status != "unreachable"


@pytest.mark.parametrize("planner", ["mgwo", "dstar-lite", "tangent-bug", "apf"])
@pytest.mark.parametrize("name", ["paper-map3-local-minima", "paper-map5-maze"])
def test_no_claim_on_a_solvable_paper_map(planner, name):
    result = simulate(name, planner=planner, seed=0, max_steps=800)
    assert result.status != "unreachable"


def test_wolfnav_run_exits_3_and_says_unreachable(tmp_path, capsys):
    path = tmp_path / "cut.yaml"
    path.write_text(yaml.safe_dump(cut_in_two_data(0.7)))
    code = main(["run", str(path), "--json"])
    out = json.loads(capsys.readouterr().out)
    assert code == 3 and out["status"] == "unreachable"


DOOR_MAP = """type octile
height 7
width 21
map
@@@@@@@@@@@@@@@@@@@@@
@.........@.........@
@.........@.........@
@...................@
@.........@.........@
@.........@.........@
@@@@@@@@@@@@@@@@@@@@@
"""


@pytest.mark.parametrize(
    "extra",
    [
        {"obstacles": [{"type": "circle", "center": [10.5, 3.07], "radius": 0.03}]},
        {"sensor": {"range": 6.0, "beams": 360, "noise_std": 0.02}},
    ],
    ids=["a-pebble-in-the-door", "range-noise"],
)
@pytest.mark.parametrize("planner", ["dstar-lite", "tangent-bug"])
def test_a_grid_door_the_robot_fits_is_not_claimed_closed(tmp_path, planner, extra):
    """A one-cell door (1 m) for a robot 0.6 m wide: an occupied cell is a full map cell
    only on a grid whose obstacles are its cells alone, sensed without noise; a hit on a
    small shape, or moved by noise, does not fill its cell."""
    (tmp_path / "door.map").write_text(DOOR_MAP)
    data = {
        "name": "door",
        "world": {"map": {"file": str(tmp_path / "door.map")}},
        "robot": {"start": [3, 3.5], "heading": 0.0, "radius": 0.3},
        "sensor": {"range": 6.0, "beams": 360},
        "goal": {"position": [17, 3.5], "tolerance": 0.3},
        "sim": {"max_steps": 600},
        **extra,
    }
    path = tmp_path / "door.yaml"
    path.write_text(yaml.safe_dump(data))
    result = simulate(str(path), planner=planner, seed=0)
    assert result.oracle.reachable and result.status != "unreachable"


@pytest.mark.parametrize("planner", ["tangent-bug", "apf", "dstar-lite"])
def test_the_proof_is_claimed_whatever_the_time_step(planner):
    """With dt = 0.3 s the tries of the proof come 1.2 s apart: still one held proof."""
    data = {
        "name": "cut",
        "world": {"bounds": [0, 0, 21, 7]},
        "robot": {"start": [8, 3.5], "heading": 0.0, "radius": 0.3},
        "sensor": {"range": 6.0, "beams": 360},
        "goal": {"position": [17, 3.5], "tolerance": 0.3},
        "obstacles": [{"type": "rectangle", "min": [10, 0], "max": [11, 7]}],
        "sim": {"max_steps": 400, "dt": 0.3},
    }
    result = simulate(scenario_from_dict(data), planner=planner, seed=0)
    assert result.status == "unreachable" and result.metrics.sim_time < 10.0
