"""The episode loop: determinism, endings, metrics, bad input."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from wolfnav.errors import ParameterError, ScenarioError, WolfnavError
from wolfnav.sim import STATUSES, simulate
from wolfnav.world import load_scenario, scenario_from_dict


def small(obstacles, start=(1.5, 1.5), goal=(18.5, 18.5), **sim):
    return scenario_from_dict(
        {
            "name": "small",
            "world": {"bounds": [0, 0, 20, 20]},
            "robot": {"start": list(start)},
            "goal": {"position": list(goal)},
            "obstacles": obstacles,
            "sim": {"max_steps": 600, **sim},
        }
    )


def test_same_seed_same_trajectory_bit_for_bit():
    scenario = load_scenario("paper-dynamic-obstacles")
    a = simulate(scenario, "mgwo", seed=3, max_steps=300)
    b = simulate(scenario, "mgwo", seed=3, max_steps=300)
    assert np.array_equal(a.trajectory, b.trajectory)


def test_free_world_path_is_nearly_optimal():
    m = simulate(small([]), "mgwo", seed=0).metrics
    assert m.status == "reached"
    assert 1.0 - 1e-9 <= m.length_ratio < 1.02
    assert m.optimal_length == pytest.approx(math.hypot(17, 17) - 0.5)


def test_timeout_when_steps_run_out():
    result = simulate(small([]), "mgwo", seed=0, max_steps=20)
    assert result.status == "timeout"
    assert result.metrics.steps == 20
    assert result.trajectory.shape == (21, 3)
    assert math.isnan(result.metrics.length_ratio)


def test_an_unreachable_goal_is_proved_not_run_into_a_timeout():
    walls = [
        {"type": "rectangle", "min": [14, 14], "max": [20, 15]},
        {"type": "rectangle", "min": [14, 14], "max": [15, 20]},
    ]
    scenario = small(walls, stuck_window=10.0)
    result = simulate(scenario, "mgwo", seed=0)
    assert result.status == "unreachable"
    assert result.metrics.collisions == 0
    assert result.oracle is not None and not result.oracle.reachable
    assert math.isnan(result.metrics.optimal_length)


def test_json_contract_keys():
    out = simulate(small([]), "mgwo", seed=0).to_dict()
    for key in (
        "status",
        "path_length",
        "steps",
        "sim_time",
        "collisions",
        "min_clearance",
        "total_turn",
        "plan_ms_median",
        "plan_ms_p99",
        "optimal_length",
        "length_ratio",
        "dithering",
    ):
        assert key in out
    assert out["status"] in STATUSES


def test_bad_inputs_raise_our_errors():
    with pytest.raises(ScenarioError):
        simulate("no-such-scenario")
    with pytest.raises(ParameterError, match="unknown planner"):
        simulate(small([]), "mgwoo")
    with pytest.raises(ParameterError):
        simulate(small([]), "mgwo", seed=-1)
    with pytest.raises(ParameterError):
        simulate(small([]), "mgwo", alpha_goal=math.nan)
    with pytest.raises(ParameterError):
        simulate(small([]), "mgwo", n_agents=0)
    with pytest.raises(WolfnavError):
        simulate(small([]), "mgwo", no_such_parameter=1)


box = st.tuples(
    st.floats(3.0, 16.0), st.floats(3.0, 16.0), st.floats(0.5, 5.0), st.floats(0.5, 5.0)
)


@settings(
    max_examples=12,
    deadline=None,
    derandomize=True,
    suppress_health_check=[HealthCheck.too_slow],
)
@given(st.lists(box, min_size=1, max_size=6), st.integers(0, 2**16))
def test_random_static_maps_never_collide_and_always_end(boxes, seed):
    obstacles = [
        {"type": "rectangle", "min": [x, y], "max": [x + w, y + h]} for x, y, w, h in boxes
    ]
    try:
        scenario = small(obstacles, max_steps=500)
    except ScenarioError:
        return
    a = simulate(scenario, "mgwo", seed=seed)
    assert a.metrics.collisions == 0
    assert a.status in STATUSES
    assert a.metrics.steps <= 500
    b = simulate(scenario, "mgwo", seed=seed)
    assert np.array_equal(a.trajectory, b.trajectory)


@pytest.mark.parametrize(
    ("kwargs", "fragment"),
    [
        ({"planner": None}, "planner must be a name"),
        ({"planner": 3}, "planner must be a name"),
        ({"max_steps": float("nan")}, "max_steps: expected an integer in 1..10000000"),
        ({"max_steps": 10**30}, "max_steps: expected an integer in 1..10000000"),
        ({"max_steps": 0}, "max_steps"),
    ],
)
def test_bad_arguments_raise_our_error(kwargs, fragment):
    with pytest.raises(ParameterError, match=fragment):
        simulate("paper-map1-free", **kwargs)


def test_a_shorter_or_longer_step_limit_rechecks_the_moving_goal():
    data = {
        "world": {"bounds": [0, 0, 20, 20]},
        "robot": {"start": [1, 1]},
        "goal": {"position": [15, 15], "motion": {"type": "linear", "velocity": [0.5, 0.0]}},
        "sim": {"max_steps": 50},
    }
    scenario = scenario_from_dict(data)
    assert simulate(scenario, "apf", max_steps=60).status == "timeout"
    with pytest.raises(ScenarioError, match=r"goal leaves world\.bounds"):
        simulate(scenario, "apf", max_steps=3000)


class _Spawner:
    """A deterministic planner that spawns a generator from its own and draws from that."""

    name = "spawner"

    def reset(self, spec, rng):
        self.child = rng.spawn(1)[0]

    def act(self, obs):
        from wolfnav.planners import Action

        return Action(speed=0.5, turn_rate=float(self.child.normal()) * 0.0)

    def sensed_points(self):
        return np.empty((0, 2))


def test_used_seed_says_whether_the_seed_reached_the_episode():
    scenario = load_scenario("paper-dynamic-obstacles")
    deterministic = [simulate(scenario, "apf", seed=s, max_steps=120) for s in (0, 7)]
    assert [r.used_seed for r in deterministic] == [False, False]
    assert np.array_equal(deterministic[0].trajectory, deterministic[1].trajectory)
    assert simulate(scenario, "mgwo", seed=0, max_steps=20).used_seed
    assert simulate(scenario, _Spawner(), seed=0, max_steps=20).used_seed
    noisy = scenario_from_dict({**scenario.to_dict(), "sensor": {"noise_std": 0.05}})
    assert simulate(noisy, "apf", seed=0, max_steps=20).used_seed


def test_the_arrival_test_is_the_distance_within_the_tolerance():
    """``_arrived`` against ``math.dist`` off the boundary, and exact at extreme magnitudes
    (where squaring the differences would overflow or underflow)."""
    from wolfnav.sim.step import _arrived

    rng = np.random.default_rng(3)
    for _ in range(2000):
        goal = rng.uniform(-50.0, 50.0, 2)
        tolerance = float(rng.choice([0.1, 0.5, 1.0, 2.0]))
        pose = np.array([*(goal + rng.normal(0.0, tolerance, 2)), 0.3])
        d = math.dist(pose[:2], goal)
        if abs(d - tolerance) > 1e-12:
            assert _arrived(pose, goal, tolerance) == (d <= tolerance)
    for x, tolerance, want in ((1e-170, 1e-200, False), (1e200, 2e200, True), (1e-300, 1.0, True)):
        assert _arrived(np.array([x, 0.0, 0.0]), np.zeros(2), tolerance) == want
