"""Behaviour on generated worlds: properties over a small sample of every family, and worlds
that once failed (each ended ``stuck`` before the fix its test names)."""

from __future__ import annotations

import pytest

from wolfnav.sim import simulate
from wolfnav.world.generate import FAMILIES, generate

# A small sample of every family (20 x 20 m worlds, world seeds 0 and 1, with and without
# a blocker): fast enough for every run of the tests, not chosen by outcome.
SAMPLE = [(f, s, u) for f in FAMILIES for s in (0, 1) for u in (False, True)]


@pytest.mark.parametrize("planner", ["mgwo", "dstar-lite"])
def test_on_generated_worlds_never_a_contact_nor_a_wrong_claim(planner):
    # Safety and soundness hold on every world of the sample. Completeness does not yet:
    # on this sample, about one episode in four ends stuck (docs/generalisation.md has
    # the rates on 300 worlds), so it is measured there, not asserted here.
    outcomes = []
    for family, seed, blocked in SAMPLE:
        world = generate(family, seed, unreachable=blocked, size=20.0)
        result = simulate(world.scenario, planner, seed=0, oracle=False)
        outcomes.append((family, seed, blocked, result.status))
        assert result.status != "collision", outcomes[-1]
        assert result.metrics.min_clearance > 0, outcomes[-1]
        if result.status == "unreachable":
            assert not world.reachable, outcomes[-1]
    assert any(status == "reached" for *_, status in outcomes)
    assert any(status == "unreachable" for *_, status in outcomes)


@pytest.mark.parametrize(
    ("family", "seed", "planner"),
    [
        # 1.4 m corridors with wall ends: steering tried look-ahead-long moves past a carrot
        # at a corner, into the wall beyond it, and found none clear (stuck after 103 s).
        ("mazes", 1000, "dstar-lite"),
        # The same for eq (5)'s moves (stuck); the look-ahead is now at most the way to the
        # carrot (but the robot's radius).
        ("mazes", 1008, "mgwo"),
        # A pocket beside a room open to the target: the cost-to-go led out of the robot's
        # blocked cell to the room's cell beyond the wall, and at the corridor's corner
        # every look-ahead-long move collided or led back (stuck after 76 s). The way out
        # of a blocked cell may not cross a wall, and the look-ahead is halved there.
        ("mazes", 1001, "mgwo"),
    ],
)
def test_a_maze_that_once_stopped_the_robot_is_solved(family, seed, planner):
    world = generate(family, seed)
    result = simulate(world.scenario, planner, seed=0, oracle=False)
    assert result.status == "reached"
    assert result.metrics.min_clearance > 0
