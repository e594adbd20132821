"""The swarm planner: eq (5) over the pack, feasibility, parameters, registry."""

from __future__ import annotations

import math

import numpy as np
import pytest

from wolfnav.errors import ParameterError
from wolfnav.planners import SwarmPlanner, available, make
from wolfnav.sim import simulate
from wolfnav.world import scenario_from_dict


@pytest.fixture
def planner(spec) -> SwarmPlanner:
    """A reset mgwo swarm planner in the shared arena's spec."""
    p = SwarmPlanner("mgwo")
    p.reset(spec, np.random.default_rng(0))
    return p


def test_cost_prefers_the_carrot_and_rejects_moves_into_walls(planner):
    p = planner
    pose = np.array([5.0, 5.0, 0.0])
    wall = np.column_stack([np.full(21, 6.0), np.linspace(4.0, 6.0, 21)])
    f = p._cost_function(pose, np.array([15.0, 5.0]), 0.0, wall, np.empty((0, 2)), np.empty((0, 2)))
    headings = np.array([[0.0], [math.pi / 2], [-math.pi / 2], [math.pi]])
    costs = f(headings)
    assert costs[0] > 1000.0  # straight into the wall: infeasible
    assert costs[1] < 1000.0 and costs[2] < 1000.0 and costs[3] < 1000.0
    free = p._cost_function(
        pose, np.array([15.0, 5.0]), 0.0, np.empty((0, 2)), *[np.empty((0, 2))] * 2
    )
    grid = np.linspace(-math.pi, math.pi, 361)[:, None]
    assert abs(grid[np.argmin(free(grid)), 0]) < 0.02


def test_cost_extrapolates_moving_points(planner):
    p = planner
    pose = np.array([5.0, 5.0, 0.0])
    oncoming = np.array([[6.6, 5.0]])
    still = p._cost_function(
        pose, np.array([15.0, 5.0]), 0.0, np.empty((0, 2)), oncoming, np.zeros((1, 2))
    )
    coming = p._cost_function(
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
    f = p._cost_function(pose, np.array([15.0, 5.0]), 0.0, wall, np.empty((0, 2)), np.empty((0, 2)))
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


def _episode(monkeypatch, optimizer, decide_speed, compiled):
    """An episode among moving obstacles and walls, the path calculation compiled whole or
    through ``minimize``; the trajectory and how many steps took the compiled call."""
    calls = []
    run = SwarmPlanner._step_compiled

    def counted(self, *args):
        done = run(self, *args)
        calls.append(done is not None)
        return done

    monkeypatch.setattr(SwarmPlanner, "_step_compiled", counted)
    if not compiled:
        monkeypatch.setattr(SwarmPlanner, "_compiled_run", lambda self: None)
    planner = SwarmPlanner(optimizer, decide_speed=decide_speed)
    result = simulate("paper-dynamic-target", planner, 3, oracle=False)
    monkeypatch.undo()
    return result.trajectory, sum(calls)


@pytest.mark.parametrize("optimizer", ["mgwo", "gwo", "mgwo-a", "mgwo-w", "pso", "apso", "wdo"])
@pytest.mark.parametrize("decide_speed", [False, True])
def test_a_compiled_step_is_the_optimizers_run(monkeypatch, optimizer, decide_speed):
    """The path calculation as one compiled call (the optimizer's RunSpec: the same draws,
    warm start and costs, then the command) drives the very trajectory ``minimize`` does."""
    if not _has_step_kernels():
        pytest.skip("needs the fast extra")
    want, none = _episode(monkeypatch, optimizer, decide_speed, compiled=False)
    got, used = _episode(monkeypatch, optimizer, decide_speed, compiled=True)
    assert none == 0 and used > 300
    assert np.array_equal(got, want)


@pytest.mark.parametrize("optimizer", ["mgwo", "pso", "apso", "wdo"])
@pytest.mark.parametrize("form", ["compiled", "python"])
def test_a_compiled_step_clips_its_warm_start_and_filters_as_minimize_does(
    monkeypatch, spec, optimizer, form
):
    """Straight from the planner's step: a warm start outside the box, walls, two moving
    points near and one too far to matter; the same best point, cost and command as
    ``minimize`` with the same draws on the points the planner's Python keeps. The step's
    own lines are also run as plain Python (around the compiled run)."""
    from wolfnav.planners import step_kernel, swarm
    from wolfnav.sensing.tracking import TrackedScan

    if not _has_step_kernels():
        pytest.skip("needs the fast extra")
    if form == "python":
        for hook, name in swarm.STEP_KERNELS.items():
            monkeypatch.setattr(
                swarm, name, getattr(step_kernel, hook.replace("run", "step_loops"))
            )
    p = SwarmPlanner(optimizer, decide_speed=True)
    p.reset(spec, np.random.default_rng(0))
    pose, carrot = np.array([5.0, 5.0, 0.3]), np.array([15.0, 5.0])
    wall = np.column_stack([np.full(30, 6.0), np.linspace(3.0, 7.0, 30)])
    moving = np.array([[5.5, 4.0], [5.0, 6.2], [30.0, 30.0]])
    velocity = np.array([[0.0, 1.0], [0.3, -0.2], [0.1, 0.1]])
    tracked = TrackedScan(np.empty(0, dtype=bool), moving, velocity)
    p._best = np.array([5.0, 1.7])
    p.rng, rng = np.random.default_rng(9), np.random.default_rng(9)
    got = p._step_compiled(p._compiled_run(), pose, carrot, 2.5, wall, tracked)

    x0 = np.array([0.3 + math.remainder(5.0 - 0.3, 2 * math.pi), 1.7])
    keep = np.linalg.norm(moving - pose[:2], axis=1) <= (
        p._reach + np.linalg.norm(velocity, axis=1) * p._horizon
    )
    assert keep.tolist() == [True, True, False]
    f = p._cost_function(pose, carrot, 2.5, wall, moving[keep], velocity[keep])
    lower, upper = np.array([0.3 - math.pi, -1.0]), np.array([0.3 + math.pi, 1.0])
    res = p.optimizer.minimize(
        f, lower, upper, n_agents=p.n_agents, n_iter=p.n_iter, rng=rng, x0=x0
    )
    assert got is not None and np.array_equal(got[0], res.x) and got[1] == res.fun
    assert got[2] == p._command(pose, float(res.x[0]), float(res.x[1]), wall)
    assert p.rng.bit_generator.state == rng.bit_generator.state  # the same draws
    # One static point is a product BLAS computes otherwise: left to minimize, nothing drawn.
    assert p._step_compiled(p._compiled_run(), pose, carrot, 2.5, wall[:1], tracked) is None
    assert p.rng.bit_generator.state == rng.bit_generator.state


def _has_step_kernels() -> bool:
    from wolfnav.planners import swarm

    return all(getattr(swarm, name) is not None for name in swarm.STEP_KERNELS.values())


def test_a_non_finite_heading_is_refused_as_before(spec):
    """The compiled run takes only what minimize would: bounds from a NaN heading raise."""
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


def test_a_spec_of_whole_numbers_gives_the_compiled_step_the_python_answer(monkeypatch):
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

    def actions(compiled: bool) -> list:
        if not compiled:
            monkeypatch.setattr(SwarmPlanner, "_compiled_run", lambda self: None)
        planner = SwarmPlanner("mgwo")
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
        monkeypatch.undo()
        return out

    assert actions(compiled=True) == actions(compiled=False)


def test_a_planner_subclass_that_overrides_a_step_method_has_it_called():
    """The compiled step stands for the planner's own methods: a subclass that overrides one
    (here the command, at half the speed) has every step go through it."""
    from wolfnav.world import load_scenario

    calls = []

    class Halved(SwarmPlanner):
        def _command(self, pose, phi, factor, static_pts):
            calls.append(1)
            return super()._command(pose, phi, 0.5 * factor, static_pts)

    scenario = load_scenario("paper-map3-local-minima")
    result = simulate(scenario, Halved("mgwo"), 1, max_steps=20, oracle=False)
    assert len(calls) == 20
    moves = np.linalg.norm(np.diff(result.trajectory[:, :2], axis=0), axis=1)
    assert 0 < moves.max() <= 0.5 * scenario.robot.max_speed * scenario.sim.dt + 1e-12


def test_an_optimizer_subclass_and_later_settings_are_honoured(monkeypatch):
    """A subclass that overrides minimize is called; hyper-parameters and pack size set
    after reset are used, as minimize would use them."""
    from wolfnav.optim.pso import PSO

    calls = []

    class Counting(PSO):
        def minimize(self, f, lower, upper, **kwargs):
            calls.append(1)
            return super().minimize(f, lower, upper, **kwargs)

    simulate("paper-map2-narrow", SwarmPlanner(Counting()), 1, max_steps=20, oracle=False)
    assert len(calls) == 20

    def run(compiled):
        planner = SwarmPlanner("pso")
        if not compiled:
            monkeypatch.setattr(SwarmPlanner, "_compiled_run", lambda self: None)
        reset = planner.reset

        def changed(spec, rng):
            reset(spec, rng)
            planner.optimizer.c1 = 0.3
            planner.n_agents = 6

        planner.reset = changed
        result = simulate("paper-map2-narrow", planner, 1, max_steps=60, oracle=False)
        monkeypatch.undo()
        return result.trajectory

    assert np.array_equal(run(compiled=True), run(compiled=False))


def test_the_compiled_step_sets_up_eq5_as_the_planner_does(spec):
    """Random steps (walls near and far, moving points): the compiled step's eq
    (5) arrays and parameters are the planner's own, bit for bit (the clearance limits
    squared alike: ``s * s``, which the C library's ``pow`` behind ``** 2`` is not always)."""
    from wolfnav.planners import step_kernel

    if not _has_step_kernels():
        pytest.skip("needs the fast extra")
    p = SwarmPlanner("mgwo")
    p.reset(spec, np.random.default_rng(0))
    rng = np.random.default_rng(4)
    for _ in range(4000):  # (the two squares differ on about one input in a thousand)
        pose = np.array([*rng.uniform(3.0, 7.0, 2), rng.uniform(-3.0, 3.0)])
        carrot, cost = rng.uniform(0.0, 10.0, 2), float(rng.uniform(0.0, 5.0))
        k, m = int(rng.integers(2, 40)), int(rng.integers(0, 6))
        static_pts = pose[:2] + rng.uniform(-1.5, 1.5, (k, 2))
        moving = pose[:2] + rng.uniform(-3.0, 3.0, (m, 2))
        velocity = rng.uniform(-1.0, 1.0, (m, 2))
        keep = np.linalg.norm(moving - pose[:2], axis=1) <= (
            p._reach + np.linalg.norm(velocity, axis=1) * p._horizon
        )
        terms = p._eq5_terms(pose, carrot, cost, static_pts, moving[keep], velocity[keep])
        want = p._eq5_prm(terms, cost)
        wx, wy = float(carrot[0]) - pose[0], float(carrot[1]) - pose[1]
        radius = p.spec.radius
        limits = (p._reach, p._horizon, radius + p._margin, p._lookahead)
        alphas = (p.alpha_goal, p._alpha_obstacle, p._alpha_turn)
        prm = np.array((wx, wy, cost, terms.penalty, *limits, *alphas, radius))
        step = (pose, static_pts, moving, velocity, np.empty(0), prm, p._taus)
        args = step_kernel._setup((*step, p._command_prm, p.n_agents, 1))[0]
        assert args[5].tobytes() == want.tobytes()
        assert (
            args[0].tobytes() == terms.rel_t.tobytes() and args[3].tobytes() == terms.m2.tobytes()
        )
