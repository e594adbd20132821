"""Behaviour on generated worlds that once failed: each world below ended ``stuck`` or in a
collision before the fix its test names, and is reached without contact now."""

from __future__ import annotations

import pytest

from wolfnav.sim import simulate
from wolfnav.world.generate import generate


@pytest.mark.parametrize(
    ("family", "seed", "planner"),
    [
        # 1.4 m corridors with wall ends: steering tried look-ahead-long moves past a carrot
        # at a corner, into the wall beyond it, and found none clear (stuck after 103 s).
        ("mazes", 1000, "dstar-lite"),
        # The same for eq (5)'s moves (stuck); the look-ahead is now at most the way to the
        # carrot.
        ("mazes", 1005, "mgwo"),
    ],
)
def test_a_maze_that_once_stopped_the_robot_is_solved(family, seed, planner):
    world = generate(family, seed)
    result = simulate(world.scenario, planner, seed=0, oracle=False)
    assert result.status == "reached"
    assert result.metrics.min_clearance > 0
