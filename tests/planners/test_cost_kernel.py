"""Eq (5) as one loop (``cost_kernel``) returns the NumPy closure's costs bit for bit."""

from __future__ import annotations

import math

import numpy as np
import pytest

import wolfnav as wn
from wolfnav.planners import cost_kernel, swarm
from wolfnav.planners.swarm import SwarmPlanner

# (EQ5, EQ5_FUSED, EQ5_POINTS): the loops alone, compiled, and fused with the trig and
# products; the points' set-up as plain Python and compiled.
POINTS = cost_kernel.eq5_points_loops
KERNELS = [pytest.param((cost_kernel.eq5_loops, None, POINTS), id="python-loops")]
if cost_kernel.EQ5 is not None:
    KERNELS.append(pytest.param((cost_kernel.EQ5, None, POINTS), id="compiled"))
    if cost_kernel.EQ5_POINTS is not None:
        KERNELS.append(pytest.param((cost_kernel.EQ5, None, cost_kernel.EQ5_POINTS), id="points"))
if cost_kernel.EQ5_FUSED is not None:
    fused = (cost_kernel.EQ5, cost_kernel.eq5_fused_loops, POINTS)
    KERNELS.append(pytest.param(fused, id="fused-python"))
    fused = (cost_kernel.EQ5, cost_kernel.EQ5_FUSED, cost_kernel.EQ5_POINTS)
    KERNELS.append(pytest.param(fused, id="fused"))


def _costs(planner, kernel, pose, carrot, carrot_cost, static, moving, velocity, x):
    saved = swarm.EQ5, swarm.EQ5_FUSED, swarm.EQ5_POINTS
    swarm.EQ5, swarm.EQ5_FUSED, swarm.EQ5_POINTS = (None, None, None) if kernel is None else kernel
    try:
        return planner._cost_function(pose, carrot, carrot_cost, static, moving, velocity)(x)
    finally:
        swarm.EQ5, swarm.EQ5_FUSED, swarm.EQ5_POINTS = saved


def _same_bits(a: np.ndarray, b: np.ndarray) -> bool:
    return a.dtype == b.dtype and a.shape == b.shape and a.tobytes() == b.tobytes()


@pytest.mark.parametrize("kernel", KERNELS)
@pytest.mark.parametrize("decide_speed", [False, True])
@pytest.mark.parametrize("points", ["static", "moving", "both", "none"])
def test_kernel_equals_numpy(spec, kernel, decide_speed, points):
    rng = np.random.default_rng(7)
    planner = SwarmPlanner("mgwo", decide_speed=decide_speed)
    planner.reset(spec, np.random.default_rng(0))
    for _ in range(25):
        pose = np.array([*rng.uniform(5, 15, 2), rng.uniform(-math.pi, math.pi)])
        k = int(rng.choice([1, 2, int(rng.integers(3, 90))]))
        # Points from touching the robot (violations) to beyond the look-ahead.
        static = pose[:2] + rng.normal(0, 1.2, (k if points in ("static", "both") else 0, 2))
        n_moving = int(rng.choice([1, 2, 11])) if points in ("moving", "both") else 0
        moving = pose[:2] + rng.normal(0, 1.5, (n_moving, 2))
        velocity = rng.normal(0, 0.8, (n_moving, 2))
        carrot = pose[:2] + rng.normal(0, 4, 2)
        x = rng.uniform(pose[2] - math.pi, pose[2] + math.pi, (int(rng.choice([1, 2, 10])), 1))
        if decide_speed:
            speed = rng.uniform(-1, 1, x.shape)
            speed[:2] = [[0.0], [-0.0]][: x.shape[0]]
            x = np.hstack([x, speed])
        args = (pose, carrot, float(rng.uniform(0, 30)), static, moving, velocity, x)
        expected = _costs(planner, None, *args)
        assert _same_bits(_costs(planner, kernel, *args), expected)


@pytest.mark.parametrize("kernel", KERNELS)
def test_kernel_propagates_nan_like_numpy(spec, kernel):
    """NaN where NumPy gives NaN (its sign bit may differ: NumPy's reductions return +NaN)."""
    planner = SwarmPlanner("mgwo", decide_speed=True)
    planner.reset(spec, np.random.default_rng(0))
    pose = np.array([10.0, 10.0, 0.0])
    static = np.array([[10.8, 10.0], [10.0, 12.0]])
    moving = np.array([[11.5, 10.5]])
    velocity = np.array([[-0.5, 0.0]])
    x = np.array([[0.0, 1.0], [np.nan, 0.5], [1.0, np.nan], [np.inf, 1.0]])
    args = (pose, np.array([15.0, 10.0]), 2.0, static, moving, velocity, x)
    with np.errstate(invalid="ignore"):
        expected = _costs(planner, None, *args)
        got = _costs(planner, kernel, *args)
    np.testing.assert_array_equal(got, expected)
    assert np.isnan(got[1:]).all() and np.isfinite(got[0])


@pytest.mark.skipif(cost_kernel.EQ5 is None, reason="Numba is not installed (extra 'fast')")
@pytest.mark.parametrize(
    ("name", "params"),
    [("paper-dynamic-obstacles", {}), ("paper-map3-local-minima", {"decide_speed": True})],
)
def test_episode_is_the_same_with_and_without_the_kernel(name, params):
    scenario = wn.load_scenario(name)
    runs = []
    for kernels in (
        (cost_kernel.EQ5, cost_kernel.EQ5_FUSED),
        (cost_kernel.EQ5, None),
        (None, None),
    ):
        saved = swarm.EQ5, swarm.EQ5_FUSED
        swarm.EQ5, swarm.EQ5_FUSED = kernels
        try:
            planner = SwarmPlanner("mgwo", **params)
            runs.append(wn.simulate(scenario, planner=planner, seed=3, max_steps=300, oracle=False))
        finally:
            swarm.EQ5, swarm.EQ5_FUSED = saved
    for run in runs[1:]:
        assert run.status == runs[0].status
        assert _same_bits(run.trajectory, runs[0].trajectory)
