"""The D* Lite baseline (Koenig & Likhachev 2002): the search and the planner."""

from __future__ import annotations

import itertools
import math

import numpy as np
import pytest
from planners.grid_reference import octile_field

from wolfnav.errors import ParameterError
from wolfnav.planners import DStarLite, DStarLitePlanner, make
from wolfnav.sim import simulate


def dijkstra(blocked: np.ndarray, goal: int) -> np.ndarray:
    """From-scratch reference: SciPy's Dijkstra on the same graph (goal cell free)."""
    free = ~blocked
    free.ravel()[goal] = True
    return octile_field(free, goal)


def path_cost(search: DStarLite, cells: list[int]) -> float:
    total = 0.0
    for a, b in itertools.pairwise(cells):
        total += dict(search.neighbours(a))[b]
    return total


@pytest.mark.parametrize(
    "params", [{"safety_margin": -1.0}, {"cell_size": 0.0}, {"lookahead": math.nan}]
)
def test_bad_parameters_raise(params):
    with pytest.raises(ParameterError):
        DStarLitePlanner(**params)
    with pytest.raises(ParameterError):
        make("dstar-lite", **params)


def test_registered_with_its_name():
    assert make("dstar-lite").name == "dstar-lite"


def test_open_grid_cost_is_the_octile_distance():
    search = DStarLite(np.zeros((10, 12), dtype=bool), 0, 119)
    search.compute_shortest_path()
    assert search.cost_to_goal() == pytest.approx(2 + 9 * math.sqrt(2))
    cells = search.path(100)
    assert cells[0] == 0 and cells[-1] == 119
    assert path_cost(search, cells) == pytest.approx(search.cost_to_goal())


def test_walled_off_goal_has_no_path():
    blocked = np.zeros((8, 8), dtype=bool)
    blocked[:, 4] = True
    search = DStarLite(blocked, 0, 7)
    search.compute_shortest_path()
    assert math.isinf(search.cost_to_goal())


@pytest.mark.parametrize("seed", [0, 1, 2])
def test_incremental_repairs_equal_dijkstra_from_scratch(seed):
    rng = np.random.default_rng(seed)
    height, width = 24, 30
    blocked = rng.random((height, width)) < 0.2
    goal = int(rng.integers(height * width))
    start = int(rng.integers(height * width))
    blocked.ravel()[[start, goal]] = False
    search = DStarLite(blocked, start, goal)
    search.compute_shortest_path()
    for _ in range(25):
        # The robot moves somewhere, cells are sensed blocked or found free again.
        start = int(rng.integers(height * width))
        flips = rng.choice(height * width, size=int(rng.integers(1, 40)), replace=False)
        blocked.ravel()[flips] = ~blocked.ravel()[flips]
        blocked.ravel()[start] = False
        search.move_start(start)
        search.update_cells(flips, blocked.ravel()[flips])
        search.update_cells(np.array([start]), np.array([False]))
        search.compute_shortest_path()
        expected = dijkstra(blocked, goal)[start]
        got = search.cost_to_goal()
        if math.isinf(expected):
            assert math.isinf(got)
        else:
            assert got == pytest.approx(expected, rel=1e-6)
            cells = search.path(height * width)
            assert cells[-1] == goal
            assert path_cost(search, cells) == pytest.approx(expected, rel=1e-6)


def test_repairs_touch_fewer_cells_than_a_new_search():
    blocked = np.zeros((60, 60), dtype=bool)
    search = DStarLite(blocked, 0, 60 * 60 - 1)
    search.compute_shortest_path()
    wall = np.arange(40 * 60 + 20, 40 * 60 + 35)
    blocked.ravel()[wall] = True
    before = search.expansions
    search.update_cells(wall, np.ones(wall.size, dtype=bool))
    search.compute_shortest_path()
    repair = search.expansions - before
    fresh = DStarLite(blocked, 0, 60 * 60 - 1)
    fresh.compute_shortest_path()
    assert search.cost_to_goal() == pytest.approx(fresh.cost_to_goal())
    assert repair < fresh.expansions


@pytest.mark.parametrize("obstacles", ["open", "wall", "centred"])
def test_reaches_the_goal_without_collision(obstacles, arena):
    m = simulate(arena(obstacles), "dstar-lite", seed=0).metrics
    assert m.status == "reached"
    assert m.collisions == 0


@pytest.mark.parametrize("name", ["paper-map3-local-minima", "paper-map4-trap"])
def test_escapes_the_paper_traps_with_one_incremental_search(name):
    planner = DStarLitePlanner()
    result = simulate(name, planner, seed=0)
    assert result.status == "reached"
    assert result.metrics.collisions == 0
    # The goal never moves: one search, repaired incrementally all the way.
    assert planner.searches == 1
    assert planner.search.expansions > 0


def test_same_seed_same_trajectory():
    a = simulate("paper-dynamic-target", "dstar-lite", seed=5, max_steps=250)
    b = simulate("paper-dynamic-target", "dstar-lite", seed=5, max_steps=250)
    assert np.array_equal(a.trajectory, b.trajectory)
