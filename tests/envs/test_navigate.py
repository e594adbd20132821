"""The Gymnasium environment: the checker, spaces, seeding, endings, reward, rendering,
bad input."""

from __future__ import annotations

import dataclasses
import math
import subprocess
import sys

import numpy as np
import pytest

gym = pytest.importorskip("gymnasium")

from gymnasium.utils.env_checker import check_env  # noqa: E402
from world.small_worlds import SMALL  # noqa: E402

from wolfnav.envs import ENV_ID, NavigateEnv, Reward  # noqa: E402
from wolfnav.errors import ParameterError, ScenarioError, WolfnavError  # noqa: E402
from wolfnav.sim import episode_result  # noqa: E402
from wolfnav.viz import render_frame  # noqa: E402
from wolfnav.world import load_scenario  # noqa: E402

SCENARIO = "paper-map3-local-minima"


def noisy(name: str = SCENARIO, std: float = 0.05):
    scenario = load_scenario(name)
    return dataclasses.replace(scenario, sensor=dataclasses.replace(scenario.sensor, noise_std=std))


def rollout(env, seed, actions):
    obs, _ = env.reset(seed=seed)
    out, rewards = [obs], []
    for action in actions:
        obs, reward, terminated, truncated, _ = env.step(action)
        out.append(obs)
        rewards.append(reward)
        if terminated or truncated:
            break
    return np.array(out), np.array(rewards)


@pytest.mark.filterwarnings("ignore:.*(symmetric and normalized|infinity).*")
def test_the_gymnasium_checker_passes():
    # every render mode too: the checker makes the others from the spec
    check_env(gym.make(ENV_ID, scenario=noisy(), render_mode="rgb_array").unwrapped)
    check_env(gym.make(ENV_ID, family="forest", family_options=SMALL["forest"]).unwrapped)


def test_spaces_follow_the_scenario():
    scenario = load_scenario("paper-map1-free")
    env = gym.make(ENV_ID, scenario=scenario)
    beams = scenario.sensor.beams
    assert env.observation_space.shape == (beams + 4,)
    assert env.observation_space.high[:beams].max() == np.float32(scenario.sensor.range)
    robot = scenario.robot
    assert env.action_space.low.tolist() == [-robot.max_speed, -robot.max_turn_rate]
    assert env.action_space.high.tolist() == [robot.max_speed, robot.max_turn_rate]
    obs, info = env.reset(seed=0)
    start, goal = robot.start, scenario.goal.position_at(0.0)
    assert obs[beams] == pytest.approx(math.dist(start, goal), rel=1e-6)
    bearing = math.atan2(goal[1] - start[1], goal[0] - start[0]) - robot.heading
    assert obs[beams + 1] == pytest.approx(math.remainder(bearing, 2 * math.pi), abs=1e-6)
    assert obs[beams + 2 :].tolist() == [0.0, 0.0]
    angles = env.unwrapped.beam_angles
    assert angles.shape == (beams,) and np.all(np.diff(angles) > 0)
    scan = env.unwrapped.episode.observation.scan
    assert np.array_equal(obs[:beams], scan.ranges.astype(np.float32))
    turned = scan.angles - robot.heading
    assert np.allclose(np.cos(turned), np.cos(angles)) and np.allclose(
        np.sin(turned), np.sin(angles)
    )
    assert info["status"] == "running"


def test_actions_outside_the_limits_are_clipped_and_reported_as_applied():
    env = NavigateEnv(SCENARIO)
    env.reset(seed=0)
    obs, *_ = env.step(np.array([50.0, -50.0]))
    assert obs[-2:].tolist() == pytest.approx([1.0, -math.pi])
    other = NavigateEnv(SCENARIO)
    other.reset(seed=0)
    clipped, *_ = other.step(np.array([1.0, -math.pi]))
    assert np.array_equal(obs, clipped)


def test_reset_with_a_seed_is_deterministic_and_the_seed_matters():
    env = NavigateEnv(noisy())
    actions = np.random.default_rng(7).uniform(env.action_space.low, env.action_space.high, (40, 2))
    a_obs, a_rew = rollout(env, 5, actions)
    b_obs, b_rew = rollout(NavigateEnv(noisy()), 5, actions)
    assert np.array_equal(a_obs, b_obs) and np.array_equal(a_rew, b_rew)
    assert all(env.observation_space.contains(obs) for obs in a_obs)
    c_obs, _ = rollout(env, 6, actions)
    assert not np.array_equal(a_obs[0], c_obs[0])  # the sensor noise comes from the seed


def test_resets_without_a_seed_follow_the_last_seed_given():
    a, b = NavigateEnv(noisy()), NavigateEnv(noisy())
    a.reset(seed=11)
    b.reset(seed=11)
    seeds = [(a.reset()[1]["seed"], b.reset()[1]["seed"]) for _ in range(3)]
    assert all(x == y for x, y in seeds)
    assert len({x for x, _ in seeds}) == 3


def test_a_family_draws_a_fresh_world_per_seed():
    env = NavigateEnv(family="forest", family_options=SMALL["forest"])
    env.reset(seed=1)
    first = env.scenario
    env.reset(seed=2)
    second = env.scenario
    assert first.world != second.world
    assert not np.array_equal(first.robot.start, second.robot.start)
    env.reset(seed=1)
    assert env.scenario.world == first.world
    assert np.array_equal(env.scenario.robot.start, first.robot.start)


def test_contact_terminates_with_the_contact_penalty():
    # Straight ahead from the start runs into the back wall of the trap.
    env = NavigateEnv(SCENARIO, reward=Reward(contact=7.0))
    env.reset(seed=0)
    for _ in range(2000):
        _, reward, terminated, truncated, info = env.step(np.array([1.0, 0.0]))
        if terminated or truncated:
            break
    assert terminated and not truncated
    assert info["status"] == "collision"
    assert info["metrics"]["collided_with"] == "static"
    assert reward < -6.0


def test_the_step_limit_truncates():
    env = NavigateEnv(SCENARIO, max_steps=5)
    env.reset(seed=0)
    ends = [env.step(np.zeros(2))[2:4] for _ in range(5)]
    assert ends == [(False, False)] * 4 + [(False, True)]
    _, _, _, _, info = env.step(np.zeros(2))  # stepping past the end changes nothing
    assert info["status"] == "timeout" and info["metrics"]["steps"] == 5


def test_bad_arguments_raise_our_errors():
    with pytest.raises(ScenarioError, match="no-such-map"):
        gym.make(ENV_ID, scenario="no-such-map")
    with pytest.raises(ParameterError, match="unknown world family 'forrest'"):
        gym.make(ENV_ID, family="forrest")
    with pytest.raises(ParameterError, match="unknown option 'bogus'"):
        NavigateEnv(family="forest", family_options={"bogus": 1})
    with pytest.raises(ParameterError, match="take no seed"):
        NavigateEnv(family="forest", family_options={"seed": 1})
    with pytest.raises(ParameterError, match="not both"):
        NavigateEnv(SCENARIO, family="forest")
    with pytest.raises(ParameterError, match="render_mode"):
        NavigateEnv(SCENARIO, render_mode="video")
    with pytest.raises(ParameterError, match="max_steps"):
        NavigateEnv(SCENARIO, max_steps=0)
    env = NavigateEnv(SCENARIO)
    with pytest.raises(ParameterError, match="reset"):
        env.step(np.zeros(2))
    with pytest.raises(ParameterError, match="seed"):
        env.reset(seed=-1)
    env.reset(seed=0)
    with pytest.raises(ParameterError, match="shape"):
        env.step(np.zeros(3))
    with pytest.raises(WolfnavError, match="non-finite"):
        env.step(np.array([np.nan, 0.0]))


def test_rgb_array_frames_show_the_robot_moving():
    env = gym.make(ENV_ID, scenario=SCENARIO, render_mode="rgb_array")
    env.reset(seed=0)
    first = env.render()
    for _ in range(30):
        env.step(np.array([1.0, 0.3]))
    later = env.render()
    assert first.ndim == 3 and first.shape[2] == 3 and first.dtype == np.uint8
    assert first.shape == later.shape and not np.array_equal(first, later)
    # drawn on the episode's one figure, the frame is the one a fresh figure draws
    fresh = render_frame(episode_result(env.unwrapped.episode, "Navigate-v0"))
    assert np.array_equal(later, fresh)


def test_human_rendering_under_agg_does_not_fail():
    env = NavigateEnv(SCENARIO, render_mode="human", max_steps=2)
    env.reset(seed=0)
    assert env.render() is None
    env.step(np.zeros(2))
    env.close()


def test_vector_envs_step():
    envs = gym.make_vec(ENV_ID, num_envs=2, vectorization_mode="sync", scenario=SCENARIO)
    obs, _ = envs.reset(seed=[1, 2])
    obs, rewards, *_ = envs.step(np.tile([1.0, 0.5], (2, 1)))
    assert obs.shape == (2, envs.single_observation_space.shape[0]) and rewards.shape == (2,)
    envs.close()


def run(code: str) -> subprocess.CompletedProcess:
    return subprocess.run(
        [sys.executable, "-c", code], capture_output=True, text=True, timeout=120, check=False
    )


def test_the_module_prefix_makes_the_env_without_importing_wolfnav_envs():
    done = run(
        "import gymnasium, sys; env = gymnasium.make('wolfnav.envs:wolfnav/Navigate-v0');"
        "print(type(env.unwrapped).__name__)"
    )
    assert done.returncode == 0, done.stderr
    assert done.stdout.strip() == "NavigateEnv"


def test_wolfnav_works_without_gymnasium_and_envs_says_how_to_install_it():
    done = run(
        "import sys; sys.modules['gymnasium'] = None\n"
        "import wolfnav\n"
        "assert wolfnav.simulate('paper-map1-free', 'apf', max_steps=3, oracle=False).metrics\n"
        "try:\n    import wolfnav.envs\n"
        "except ImportError as exc:\n    print(type(exc).__name__, exc)"
    )
    assert done.returncode == 0, done.stderr
    assert done.stdout.strip() == (
        "DependencyError wolfnav.envs needs Gymnasium: pip install 'wolfnav[gym]'"
    )
