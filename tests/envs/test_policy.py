"""PlannerPolicy: the environment driven by a wolfnav planner runs `wolfnav run`'s episode."""

from __future__ import annotations

import json

import numpy as np
import pytest

gym = pytest.importorskip("gymnasium")

from world.small_worlds import SMALL  # noqa: E402

from wolfnav.cli.main import main  # noqa: E402
from wolfnav.envs import ENV_ID, PlannerPolicy  # noqa: E402
from wolfnav.errors import ParameterError  # noqa: E402
from wolfnav.planners import Action, Planner  # noqa: E402
from wolfnav.sim import simulate  # noqa: E402
from wolfnav.world.generate import generate  # noqa: E402


def drive(env, policy, seed):
    env.reset(seed=seed)
    total = 0.0
    while True:
        _, reward, terminated, truncated, info = env.step(policy(env))
        total += reward
        if terminated or truncated:
            return info, total, reward, terminated


@pytest.mark.parametrize(
    ("scenario", "planner", "seed", "max_steps"),
    [("paper-map3-local-minima", "mgwo", 3, None), ("paper-dynamic-obstacles", "dwa", 1, 400)],
)
def test_planner_policy_gives_the_episode_of_simulate(scenario, planner, seed, max_steps):
    env = gym.make(ENV_ID, scenario=scenario, max_steps=max_steps)
    info, *_ = drive(env, PlannerPolicy(planner), seed)
    expected = simulate(scenario, planner, seed, max_steps=max_steps, oracle=False)
    episode = env.unwrapped.episode
    assert info["status"] == expected.status
    assert np.array_equal(episode.trajectory, expected.trajectory)
    assert np.array_equal(episode.goal_trajectory, expected.goal_trajectory)


def test_a_family_reset_with_a_seed_runs_the_episode_of_that_generated_world():
    env = gym.make(ENV_ID, family="forest", family_options=SMALL["forest"], max_steps=300)
    info, *_ = drive(env, PlannerPolicy("apf"), 4)
    world = generate("forest", 4, **SMALL["forest"]).scenario
    expected = simulate(world, "apf", 4, max_steps=300, oracle=False)
    assert info["status"] == expected.status
    assert np.array_equal(env.unwrapped.episode.trajectory, expected.trajectory)


def test_planner_policy_gives_the_episode_of_wolfnav_run(capsys):
    assert main(["run", "paper-map3-local-minima", "--seed", "3", "--json"]) == 0
    record = json.loads(capsys.readouterr().out)
    env = gym.make(ENV_ID, scenario="paper-map3-local-minima")
    start = env.reset(seed=3)[0][-4]
    info, total, last, terminated = drive(env, PlannerPolicy("mgwo"), 3)
    metrics = info["metrics"]
    assert terminated and metrics["status"] == record["status"] == "reached"
    for key in ("path_length", "steps", "min_clearance", "total_turn", "final_distance"):
        assert metrics[key] == record[key], key
    # The documented reward: progress to the target, the time penalty, the arrival bonus.
    assert last > 9.0
    expected = start - metrics["final_distance"] - 0.01 * metrics["steps"] + 10.0
    assert total == pytest.approx(expected, abs=1e-3)


class ClaimsAfter(Planner):
    """Drives ahead and claims the target unreachable at its sixth step."""

    name = "claims-after"

    def __init__(self, steps: int = 5) -> None:
        self.steps = steps

    def reset(self, spec, rng) -> None:
        self.count = 0

    def act(self, obs) -> Action:
        self.count += 1
        return Action(0.5, 0.1, unreachable=self.count > self.steps)


def test_the_planners_unreachable_claim_terminates_the_episode():
    env = gym.make(ENV_ID, scenario="paper-map3-local-minima")
    info, _, last, terminated = drive(env, PlannerPolicy(ClaimsAfter()), 0)
    expected = simulate("paper-map3-local-minima", ClaimsAfter(), 0, oracle=False)
    assert terminated and info["status"] == expected.status == "unreachable"
    assert info["metrics"]["steps"] == expected.metrics.steps == 5 and last == 0.0
    assert np.array_equal(env.unwrapped.episode.trajectory, expected.trajectory)


def test_planner_policy_needs_a_reset_navigate_env():
    policy = PlannerPolicy("apf")
    with pytest.raises(ParameterError, match="reset"):
        policy(gym.make(ENV_ID))
    with pytest.raises(ParameterError, match="NavigateEnv"):
        policy(gym.make("CartPole-v1"))
    with pytest.raises(ParameterError, match="planner must be"):
        PlannerPolicy(42)
