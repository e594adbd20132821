"""The swarm planner: eq (5) over the pack, feasibility, parameters, registry."""

from __future__ import annotations

import math

import numpy as np
import pytest

from wolfnav import optim
from wolfnav.errors import ParameterError
from wolfnav.planners import SwarmPlanner, available, make
from wolfnav.planners.eq5 import eq5_terms
from wolfnav.sim import simulate
from wolfnav.world import scenario_from_dict


@pytest.fixture
def planner(spec) -> SwarmPlanner:
    """A reset mgwo swarm planner in the shared arena's spec."""
    p = SwarmPlanner("mgwo")
    p.reset(spec, np.random.default_rng(0))
    return p


def _eq5(p: SwarmPlanner, *sensed):
    """Eq (5) of the step ``sensed`` (pose, carrot, carrot cost, static points, moving points
    and velocities) as a function of the pack, as the planner hands it to ``minimize``."""
    return SwarmPlanner._cost_function(eq5_terms(*sensed, p.settings))


def test_cost_prefers_the_carrot_and_rejects_moves_into_walls(planner):
    p = planner
    pose = np.array([5.0, 5.0, 0.0])
    wall = np.column_stack([np.full(21, 6.0), np.linspace(4.0, 6.0, 21)])
    f = _eq5(p, pose, np.array([15.0, 5.0]), 0.0, wall, np.empty((0, 2)), np.empty((0, 2)))
    headings = np.array([[0.0], [math.pi / 2], [-math.pi / 2], [math.pi]])
    costs = f(headings)
    assert costs[0] > 1000.0  # straight into the wall: infeasible
    assert costs[1] < 1000.0 and costs[2] < 1000.0 and costs[3] < 1000.0
    free = _eq5(p, pose, np.array([15.0, 5.0]), 0.0, np.empty((0, 2)), *[np.empty((0, 2))] * 2)
    grid = np.linspace(-math.pi, math.pi, 361)[:, None]
    assert abs(grid[np.argmin(free(grid)), 0]) < 0.02


def test_cost_extrapolates_moving_points(planner):
    p = planner
    pose = np.array([5.0, 5.0, 0.0])
    oncoming = np.array([[6.6, 5.0]])
    still = _eq5(p, pose, np.array([15.0, 5.0]), 0.0, np.empty((0, 2)), oncoming, np.zeros((1, 2)))
    coming = _eq5(
        p,
        pose,
        np.array([15.0, 5.0]),
        0.0,
        np.empty((0, 2)),
        oncoming + np.array([[0.0, 3.0]]),
        np.array([[0.0, -3.0]]),
    )
    ahead = np.array([[0.0]])
    assert still(ahead)[0] > 1000.0
    assert coming(ahead)[0] > 1000.0
    away = np.array([[math.pi]])
    assert coming(away)[0] < 1000.0


def test_shorter_moves_are_evaluated_with_a_speed_column(planner):
    p = planner
    pose = np.array([5.0, 5.0, 0.0])
    wall = np.array([[5.9, 5.0]])
    f = _eq5(p, pose, np.array([15.0, 5.0]), 0.0, wall, np.empty((0, 2)), np.empty((0, 2)))
    full = f(np.array([[0.0, 1.0]]))[0]
    short = f(np.array([[0.0, 0.1]]))[0]
    assert full > 1000.0  # 1.0 m towards a point 0.9 m ahead
    assert short < 1000.0  # 0.1 m keeps 0.8 m > radius + margin
    assert f(np.array([[0.0, -0.5]]))[0] < 1000.0  # backing off


@pytest.mark.parametrize(
    "params",
    [
        {"goal_metric": "manhattan"},
        {"n_agents": 0},
        {"n_iter": 2.5},
        {"alpha_goal": -1.0},
        {"alpha_obstacle": math.inf},
        {"lookahead": 0.0},
        {"safety_margin": math.nan},
        {"cell_size": -0.1},
        {"optimizer": "nope"},
    ],
)
def test_bad_parameters_raise(params):
    optimizer = params.pop("optimizer", "mgwo")
    with pytest.raises(ParameterError):
        SwarmPlanner(optimizer, **params)


def test_registry_lists_the_swarm_planners():
    names = available()
    for name in ("mgwo", "gwo", "mgwo-a", "mgwo-w", "pso", "apso", "wdo", "mgwo-euclid"):
        assert name in names
        assert make(name).name == name
    assert make("mgwo-euclid").goal_metric == "euclidean"


@pytest.mark.parametrize("name", ["gwo", "mgwo-a", "mgwo-w", "pso", "apso", "wdo"])
def test_every_optimizer_drives_the_planner_around_a_wall(name, arena):
    scenario = arena("centred")
    m = simulate(scenario, name, seed=1).metrics
    assert m.status == "reached" and m.collisions == 0


def test_decide_speed_reaches_the_goal():
    scenario = scenario_from_dict(
        {
            "world": {"bounds": [0, 0, 20, 20]},
            "robot": {"start": [2, 2]},
            "goal": {"position": [18, 18]},
            "obstacles": [{"type": "circle", "center": [10, 10], "radius": 2}],
        }
    )
    m = simulate(scenario, "mgwo", seed=0, decide_speed=True).metrics
    assert m.status == "reached" and m.collisions == 0


# A map with 1-cell corridors and a dead end: the planners' defaults are in map cells.
CORRIDORS = [
    "###########",
    "#.........#",
    "#.#######.#",
    "#.#.....#.#",
    "#.#.###.#.#",
    "#...#...#.#",
    "#####.###.#",
    "#.........#",
    "###########",
]


@pytest.mark.parametrize("resolution", [1.0, 0.25, 0.05])
def test_swarm_planner_behaves_the_same_in_cells_at_any_map_resolution(resolution):
    from wolfnav.world.maps import OccupancyGrid
    from wolfnav.world.maps.scenarios import scenario_from_grid

    occ = np.array([[c == "#" for c in line] for line in CORRIDORS[::-1]])
    grid = OccupancyGrid(occ, resolution, (0.0, 0.0))
    start = grid.center_of(7, 1)  # top-left corridor
    goal = grid.center_of(3, 5)  # the pocket inside, reached through the bottom corridor
    scenario = scenario_from_grid(grid, start, goal)
    result = simulate(scenario, planner="mgwo", seed=0)
    assert result.status == "reached"
    assert result.metrics.collisions == 0
    assert result.metrics.length_ratio < 2.0


def test_swarm_planner_drives_when_the_goal_is_over_a_kilometre_away():
    # The cost of every move is then above the fixed infeasibility penalty of 1000.
    scenario = scenario_from_dict(
        {
            "name": "long-corridor",
            "world": {"bounds": [0, 0, 1500, 20]},
            "robot": {"start": [5, 10], "radius": 0.5},
            "goal": {"position": [1495, 10]},
            "obstacles": [{"type": "rectangle", "min": [20, 0], "max": [21, 12]}],
            "sim": {"max_steps": 400},
        }
    )
    result = simulate(scenario, planner="mgwo", seed=0, oracle=False)
    assert result.metrics.collisions == 0
    assert result.trajectory[-1, 0] > 30.0  # past the wall, still going


def _via_minimize(name: str) -> optim.Optimizer:
    """The optimizer ``name`` as an instance of a subclass: the planner then calls its
    ``minimize`` with eq (5) as a Python function instead of its compiled run."""
    opt = optim.make(name)
    opt.__class__ = type("ViaMinimize", (type(opt),), {})
    return opt


@pytest.mark.parametrize("optimizer", ["mgwo", "gwo", "pso", "apso", "wdo"])
@pytest.mark.parametrize("decide_speed", [False, True])
def test_the_compiled_step_is_the_optimizers_minimize(optimizer, decide_speed):
    """The path calculation as one compiled call (the same draws, warm start, update steps
    and costs, then the command) drives the very trajectory ``minimize`` does."""
    runs = []
    for opt in (optimizer, _via_minimize(optimizer)):
        planner = SwarmPlanner(opt, decide_speed=decide_speed)
        runs.append(simulate("paper-dynamic-target", planner, 3, max_steps=150, oracle=False))
    assert np.array_equal(runs[0].trajectory, runs[1].trajectory)


def test_a_run_minimize_would_draw_in_chunks_draws_as_minimize():
    """A budget of more uniforms than ``CHUNK_DOUBLES`` (100 wolves x 900 iterations) is
    drawn chunk by chunk by ``minimize``; the planner then goes through ``minimize`` too, so
    the trajectory is the one the optimizer alone gives."""
    runs = []
    for opt in ("mgwo", _via_minimize("mgwo")):
        planner = SwarmPlanner(opt, n_agents=100, n_iter=900)
        runs.append(simulate("paper-map1-free", planner, 1, max_steps=2, oracle=False))
    assert np.array_equal(runs[0].trajectory, runs[1].trajectory)


def test_a_non_finite_heading_is_refused(spec):
    """Bounds from a NaN heading raise, as minimize raises."""
    from wolfnav.planners.base import Observation
    from wolfnav.sensing import Lidar

    p = SwarmPlanner("mgwo")
    p.reset(spec, np.random.default_rng(0))
    scan = Lidar(5.0, 2 * math.pi, 36).scan((5.0, 5.0, 0.0), np.empty((0, 3)), np.empty((0, 4)))
    obs = Observation(
        pose=np.array([5.0, 5.0, np.nan]), goal=np.array([9.0, 9.0]), scan=scan, time=0.0
    )
    with pytest.raises(ParameterError, match="bounds must be finite"):
        p.act(obs)


def test_a_spec_of_whole_numbers_commands_as_through_minimize():
    """A PlannerSpec with int fields (a 1 m robot) and an int weight set after the planner
    was made: every control step, compiled or through ``minimize``, commands the same."""
    from wolfnav.planners.base import Observation, PlannerSpec
    from wolfnav.sensing import Lidar

    spec = PlannerSpec(
        bounds=(0, 0, 20, 20),
        radius=1,
        max_speed=1,
        max_turn_rate=3,
        dt=0.1,
        sensor_range=6,
        sensor_fov=2 * math.pi,
        sensor_beams=72,
        goal_tolerance=1,
    )
    lidar = Lidar(6.0, 2 * math.pi, 72)
    wall = np.array([[8.0, 2.0, 8.0, 12.0]])

    def actions(optimizer) -> list:
        planner = SwarmPlanner(optimizer)
        planner.alpha_goal = 1
        planner.reset(spec, np.random.default_rng(4))
        pose, out = np.array([5.0, 6.0, 0.0]), []
        for k in range(15):
            scan = lidar.scan(pose, np.empty((0, 3)), wall)
            action = planner.act(Observation(pose, np.array([15.0, 7.0]), scan, 0.1 * k))
            out.append(action)
            pose = pose + np.array(
                [0.1 * action.speed * math.cos(pose[2]), 0.0, 0.1 * action.turn_rate]
            )
        return out

    assert actions("mgwo") == actions(_via_minimize("mgwo"))


def test_an_optimizer_object_and_later_settings_are_honoured():
    """Any object with a minimize is called every step; hyper-parameters and pack size set
    after reset are used, by the compiled step as by minimize."""
    calls = []

    class Counting(optim.PSO):
        def minimize(self, f, lower, upper, **kwargs):
            calls.append(1)
            return super().minimize(f, lower, upper, **kwargs)

    simulate("paper-map2-narrow", SwarmPlanner(Counting()), 1, max_steps=20, oracle=False)
    assert len(calls) == 20

    def run(optimizer):
        planner = SwarmPlanner(optimizer)
        reset = planner.reset

        def changed(spec, rng):
            reset(spec, rng)
            planner.optimizer.c1 = 0.3
            planner.n_agents = 6

        planner.reset = changed
        return simulate("paper-map2-narrow", planner, 1, max_steps=60, oracle=False).trajectory

    assert np.array_equal(run("pso"), run(_via_minimize("pso")))
