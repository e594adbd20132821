"""The simulator's compiled step: the stuck rule by brute force, and the motion and gap of
:func:`move_and_check` against the unicycle and the world's clearance."""

from __future__ import annotations

import math

import numpy as np
import pytest

from wolfnav.robot.kinematics import Unicycle
from wolfnav.sim.step import move_and_check, stayed
from wolfnav.world import load_scenario


def _brute_stayed(traj: np.ndarray, start: int, stop: int, progress: float) -> bool:
    return all(math.dist(traj[i, :2], traj[start, :2]) < progress for i in range(start, stop))


def test_stayed_is_every_distance_below_the_bound():
    rng = np.random.default_rng(9)
    answers = set()
    for _ in range(300):
        n = int(rng.integers(2, 60))
        traj = np.cumsum(rng.normal(0, 0.05, (n, 3)), axis=0)
        start = int(rng.integers(0, n - 1))
        stop = int(rng.integers(start + 1, n + 1))
        for progress in (0.05, 0.2, 0.5):
            want = _brute_stayed(traj, start, stop, progress)
            assert stayed(traj, start, stop, progress) == want
            answers.add(want)
    assert answers == {True, False}
    traj = np.array([[0.0, 0.0, 0.0], [np.nan, 0.0, 0.0]])
    assert not stayed(traj, 0, 2, 1.0)  # a NaN distance is not below the bound


@pytest.mark.parametrize("name", ["paper-map5-maze", "paper-dynamic-obstacles"])
def test_move_and_check_is_the_unicycle_the_clearance_and_the_stuck_rule(name):
    scenario = load_scenario(name)
    world, robot = scenario.world, scenario.robot
    body = Unicycle(robot.radius, robot.max_speed, robot.max_turn_rate)
    shapes = world.static_distance_inputs()
    rng = np.random.default_rng(3)
    xmin, ymin, xmax, ymax = world.bounds
    dt, window, progress = scenario.sim.dt, 20, 0.3
    motion = (body.max_speed, body.max_turn_rate, dt, robot.radius)
    for _ in range(200):
        trajectory = np.zeros((40, 3))
        trajectory[:, :2] = rng.uniform(xmin, xmax, 2) + rng.normal(0, 0.05, (40, 2))
        steps = int(rng.integers(1, 40))
        pose = np.array([rng.uniform(xmin, xmax), rng.uniform(ymin, ymax), rng.uniform(-7, 7)])
        speed = float(rng.choice([0.0, rng.uniform(-3, 3) * body.max_speed]))
        turn = float(rng.uniform(-3, 3) * body.max_turn_rate)
        want = body.step(pose, speed, turn, dt)
        got, gap, stuck = move_and_check(
            pose, speed, turn, motion, trajectory, steps, shapes, (window, progress)
        )
        np.testing.assert_allclose(got, want, atol=1e-12)
        np.testing.assert_array_equal(trajectory[steps], got)
        want_gap = float(world.static_clearance(got[:2])) - robot.radius
        assert math.isclose(gap, want_gap, abs_tol=1e-12)
        want_stuck = steps >= window and _brute_stayed(
            trajectory, steps - window, steps + 1, progress
        )
        assert stuck == want_stuck
