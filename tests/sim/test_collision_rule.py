"""The collision rule: an episode ends at the robot's first contact, static or moving, with
status ``collision``; reached means reached without contact (as in BARN and CrowdNav)."""

from __future__ import annotations

import math

import numpy as np
import pytest

from wolfnav.planners import Action, Planner
from wolfnav.sim import simulate
from wolfnav.world import scenario_from_dict


class Straight(Planner):
    """Drives straight ahead at top speed, whatever it senses: a scripted rammer."""

    name = "straight"

    def reset(self, spec, rng):
        self.speed = spec.max_speed

    def act(self, obs):
        return Action(speed=self.speed, turn_rate=0.0)


def corridor(obstacles, goal=(18.0, 2.0), max_steps=400):
    """Robot at (2, 2) facing +x towards ``goal``, a 20 x 4 m arena."""
    return scenario_from_dict(
        {
            "name": "corridor",
            "world": {"bounds": [0, 0, 20, 4]},
            "robot": {"start": [2, 2], "heading": 0.0, "radius": 0.5, "max_speed": 1.0},
            "goal": {"position": list(goal), "tolerance": 0.5},
            "obstacles": obstacles,
            "sim": {"dt": 0.1, "max_steps": max_steps},
        }
    )


def clearance_along(result):
    """The robot disc's true clearance (any obstacle, wall) at every pose of the run."""
    world, radius = result.scenario.world, result.scenario.robot.radius
    return np.array(
        [
            world.clearance(pose[None, :2], t)[0] - radius
            for pose, t in zip(result.trajectory, result.times, strict=True)
        ]
    )


def test_without_obstacles_the_rammer_reaches_the_goal():
    result = simulate(corridor([]), Straight(), seed=0)
    m = result.metrics
    assert m.status == "reached" and m.collisions == 0 and m.collided_with is None
    assert m.min_clearance > 0


def test_a_static_contact_ends_the_episode_at_once():
    wall = {"type": "rectangle", "min": [8, 0], "max": [9, 4]}  # across the corridor
    result = simulate(corridor([wall]), Straight(), seed=0)
    m = result.metrics
    assert (m.status, m.collisions, m.collided_with) == ("collision", 1, "static")
    gaps = clearance_along(result)
    # The run stops at the first pose that overlaps the wall: every earlier one is clear.
    assert gaps[-1] < 0 and np.all(gaps[:-1] >= 0)
    assert result.trajectory[-1, 0] == pytest.approx(7.5, abs=0.11)  # face x = 8, radius 0.5
    assert m.min_clearance == pytest.approx(gaps[-1])
    assert m.steps == result.trajectory.shape[0] - 1
    assert math.isnan(m.length_ratio)


def test_a_contact_with_a_moving_obstacle_ends_the_episode_and_is_not_a_success():
    # A disc crossing the corridor downwards at x = 10 is on the robot's line (1 m/s along
    # y = 2) at t = 8 s, when the robot gets there; without it the robot would reach the
    # goal at x = 18 after about 15.5 s.
    crosser = {
        "type": "circle",
        "center": [10, 2 + 0.2 * 8],
        "radius": 0.4,
        "motion": {"type": "linear", "velocity": [0.0, -0.2]},
    }
    result = simulate(corridor([crosser]), Straight(), seed=0)
    m = result.metrics
    assert (m.status, m.collisions, m.collided_with) == ("collision", 1, "moving")
    gaps = clearance_along(result)
    assert gaps[-1] < 0 and np.all(gaps[:-1] >= 0)
    assert 8.0 < result.trajectory[-1, 0] < 10.0  # it ended at the crossing, not at the goal
    assert m.final_distance > 8.0


def test_an_obstacle_that_passes_close_without_touching_leaves_a_success():
    # A disc drifting along the corridor 1.5 m beside the robot's line: 0.6 m of clearance.
    beside = {
        "type": "circle",
        "center": [10, 3.5],
        "radius": 0.4,
        "motion": {"type": "linear", "velocity": [0.1, 0.0]},
    }
    result = simulate(corridor([beside]), Straight(), seed=0)
    m = result.metrics
    assert (m.status, m.collisions, m.collided_with) == ("reached", 0, None)
    assert m.min_clearance == pytest.approx(0.6, abs=1e-3)  # the drifting disc, not a wall


def test_a_planner_that_is_rammed_by_a_faster_obstacle_fails():
    """A registered planner, not a script: a disc at 4 m/s (the robot does 1 m/s) comes at
    the robot from the front along the corridor; it cannot get out of the way."""
    rammer = {
        "type": "circle",
        "center": [7, 2],
        "radius": 1.4,
        "motion": {"type": "linear", "velocity": [-4.0, 0.0]},
    }
    m = simulate(corridor([rammer]), "mgwo", seed=0).metrics
    assert (m.status, m.collisions, m.collided_with) == ("collision", 1, "moving")
    assert m.sim_time < 2.0


def test_the_json_record_says_what_was_hit():
    wall = {"type": "rectangle", "min": [8, 0], "max": [9, 4]}
    out = simulate(corridor([wall]), Straight(), seed=0).to_dict()
    assert out["status"] == "collision" and out["collisions"] == 1
    assert out["collided_with"] == "static" and "moving_contacts" not in out
