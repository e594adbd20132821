"""The compiled stuck rule (``episode_kernel``) answers as NumPy's norm does."""

from __future__ import annotations

import numpy as np
import pytest
from kernel_forms import forms

from wolfnav.sim import episode_kernel

KERNELS = forms(episode_kernel.stayed_loops, episode_kernel.STAYED)


def numpy_stayed(traj: np.ndarray, start: int, stop: int, progress: float) -> bool:
    recent = traj[start:stop, :2]
    return bool(np.linalg.norm(recent - recent[0], axis=1).max() < progress)


@pytest.mark.parametrize("kernel", KERNELS)
def test_stayed_kernel_equals_numpy(kernel):
    rng = np.random.default_rng(9)
    answers = set()
    for trial in range(400):
        n = int(rng.integers(2, 60))
        traj = np.cumsum(rng.normal(0, 0.05, (n, 3)), axis=0)
        if trial % 7 == 0:
            traj[rng.integers(n), rng.integers(2)] = np.nan
        start = int(rng.integers(0, n - 1))
        stop = int(rng.integers(start + 1, n + 1))
        recent = traj[start:stop, :2]
        with np.errstate(invalid="ignore"):
            d = np.linalg.norm(recent - recent[0], axis=1)
        # Bounds at, just above and just below the largest distance, and a typical one.
        for progress in (d.max(initial=0.0), np.nextafter(d.max(initial=0.0), 1), 0.2, 0.0):
            want = numpy_stayed(traj, start, stop, progress)
            assert bool(kernel(traj, start, stop, progress)) == want
            answers.add(want)
    assert answers == {True, False}


def test_stayed_without_kernel(monkeypatch):
    traj = np.array([[0.0, 0.0, 0.0], [0.1, 0.0, 0.0], [0.0, 0.3, 0.0]])
    monkeypatch.setattr(episode_kernel, "STAYED", None)
    assert episode_kernel.stayed(traj, 0, 2, 0.2) and not episode_kernel.stayed(traj, 0, 3, 0.2)


@pytest.mark.skipif(episode_kernel.MOVE_AND_CHECK is None, reason="needs Numba")
@pytest.mark.parametrize(
    "kernel", forms(episode_kernel.move_and_check_loops, episode_kernel.MOVE_AND_CHECK)
)
@pytest.mark.parametrize("name", ["paper-map5-maze", "paper-dynamic-obstacles"])
def test_move_and_check_is_advance_gaps_and_the_stuck_rule(kernel, name):
    """Random poses and commands (beyond the limits, headings past a turn, zero speed)
    in a maze and among circles: the pose, trajectory row, static gap and stuck answer are
    the unicycle's, the world's and the stuck rule's, bit for bit."""
    import math

    from wolfnav.robot.kinematics import Unicycle
    from wolfnav.world import load_scenario

    scenario = load_scenario(name)
    world, robot = scenario.world, scenario.robot
    body = Unicycle(robot.radius, robot.max_speed, robot.max_turn_rate)
    shapes = world.static_distance_inputs()
    rng = np.random.default_rng(3)
    xmin, ymin, xmax, ymax = world.bounds
    dt, window, progress = scenario.sim.dt, 20, 0.3
    motion = (body.max_speed, body.max_turn_rate, dt, robot.radius)
    for _ in range(300):
        trajectory = np.empty((40, 3))
        trajectory[:, :2] = rng.uniform(xmin, xmax, 2) + rng.normal(0, 0.05, (40, 2))
        trajectory[:, 2] = 0.0
        steps = int(rng.integers(1, 40))
        pose = np.array([rng.uniform(xmin, xmax), rng.uniform(ymin, ymax), rng.uniform(-7.0, 7.0)])
        speed = float(rng.choice([0.0, rng.uniform(-3, 3) * body.max_speed]))
        turn = float(rng.uniform(-3, 3) * body.max_turn_rate)
        want_traj = trajectory.copy()
        want = body.advance(pose, speed, turn, dt)
        want_traj[steps] = want
        want_gap = world.gaps(want[:2], 0.0)[0] - robot.radius
        want_stuck = steps >= window and episode_kernel.stayed(
            want_traj, steps - window, steps + 1, progress
        )
        got, gap, stuck = kernel(
            pose, speed, turn, motion, trajectory, steps, shapes, (window, progress)
        )
        assert got.tobytes() == want.tobytes() and trajectory.tobytes() == want_traj.tobytes()
        assert gap == want_gap or (math.isnan(gap) and math.isnan(want_gap))
        assert bool(stuck) == want_stuck
