"""Steps per second of the Gymnasium environment ``wolfnav/Navigate-v0`` under random actions.

Four ways of stepping the same scenario with the same uniformly random actions, measured in
one run so that their ratios compare like with like: the simulator's episode step alone
(:class:`wolfnav.sim.step.Episode`, no Gymnasium: the floor of the env's cost), one
environment made with ``gymnasium.make`` (its checker and order wrappers included), and
``--envs`` environments in ``gymnasium.vector.SyncVectorEnv`` and ``AsyncVectorEnv`` (one
process each). Episodes that end are reset (the vector envs' autoreset), so resets are part
of the cost. Every figure is the best of ``--repeat`` runs of ``--steps`` env steps, the
four taken in turns; the load average is printed since the machine may be shared. Run::

    .venv/bin/python benchmarks/env_speed.py [--scenario NAME] [--steps N] [--envs K]
"""

from __future__ import annotations

import argparse
import os
import platform
import time
from collections.abc import Callable

import gymnasium as gym
import numpy as np

import wolfnav.envs  # noqa: F401  (registers wolfnav/Navigate-v0)
from wolfnav import __version__
from wolfnav.envs import ENV_ID
from wolfnav.planners import Action
from wolfnav.sim import Episode
from wolfnav.world import load_scenario


def best_rates(runs: dict[str, Callable[[], int]], repeat: int) -> dict[str, float]:
    """The highest steps per second of ``repeat`` calls of each run (it returns its steps),
    taken in turns so that a change of the machine's load hits every run alike."""
    rates: dict[str, list[float]] = {name: [] for name in runs}
    for _ in range(repeat):
        for name, run in runs.items():
            started = time.perf_counter()
            steps = run()
            rates[name].append(steps / (time.perf_counter() - started))
    return {name: max(values) for name, values in rates.items()}


def episode_steps(scenario_name: str, actions: np.ndarray) -> Callable[[], int]:
    """The episode step alone: new Episodes as they end, no Gymnasium."""
    scenario = load_scenario(scenario_name)

    def run() -> int:
        episode, seed = Episode(scenario, 0), 0
        for speed, turn in actions:
            if episode.status is not None:
                seed += 1
                episode = Episode(scenario, seed)
            episode.step(Action(float(speed), float(turn)))
        return len(actions)

    return run


def single_steps(scenario_name: str, actions: np.ndarray) -> Callable[[], int]:
    """One environment from gymnasium.make, reset when an episode ends."""
    env = gym.make(ENV_ID, scenario=scenario_name)

    def run() -> int:
        env.reset(seed=0)
        for action in actions:
            _, _, terminated, truncated, _ = env.step(action)
            if terminated or truncated:
                env.reset()
        return len(actions)

    return run


def vector_steps(
    kind: type[gym.vector.VectorEnv], scenario_name: str, actions: np.ndarray, count: int
) -> tuple[Callable[[], int], gym.vector.VectorEnv]:
    """``count`` environments in a vector env of ``kind``; ``actions`` split among them."""
    envs = kind([lambda: gym.make(ENV_ID, scenario=scenario_name)] * count)
    batches = actions[: len(actions) // count * count].reshape(-1, count, 2)

    def run() -> int:
        envs.reset(seed=list(range(count)))
        for batch in batches:
            envs.step(batch)
        return batches.shape[0] * count

    return run, envs


def machine() -> str:
    """CPU model, cores, Python and the library versions."""
    model = platform.processor() or platform.machine()
    try:
        with open("/proc/cpuinfo") as info:
            model = next(line.split(":", 1)[1].strip() for line in info if "model name" in line)
    except (OSError, StopIteration):
        pass
    return (
        f"{model}, {os.cpu_count()} cores; Python {platform.python_version()}, "
        f"numpy {np.__version__}, gymnasium {gym.__version__}, wolfnav {__version__}"
    )


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--scenario", default="paper-dynamic-obstacles")
    parser.add_argument("--steps", type=int, default=20000, help="env steps per measurement")
    parser.add_argument("--envs", type=int, default=2, help="environments in the vector envs")
    parser.add_argument("--repeat", type=int, default=5, help="runs per figure (best taken)")
    args = parser.parse_args()
    probe = gym.make(ENV_ID, scenario=args.scenario)
    space = probe.action_space
    actions = np.random.default_rng(0).uniform(space.low, space.high, (args.steps, 2))
    beams = probe.observation_space.shape[0] - 4
    print(f"machine: {machine()}")
    print(
        f"scenario {args.scenario}, {beams} beams, {args.steps} random-action steps per run, "
        f"best of {args.repeat}; load average before {os.getloadavg()[0]:.2f}"
    )
    episode_steps(args.scenario, actions[:500])()  # compile the kernels before timing
    runs = {
        "sim.Episode alone": episode_steps(args.scenario, actions),
        "single env (gymnasium.make)": single_steps(args.scenario, actions),
    }
    vectors = []
    for kind in (gym.vector.SyncVectorEnv, gym.vector.AsyncVectorEnv):
        run, envs = vector_steps(kind, args.scenario, actions, args.envs)
        run()  # start the workers
        runs[f"{kind.__name__}, {args.envs} envs"] = run
        vectors.append(envs)
    rates = best_rates(runs, args.repeat)
    for envs in vectors:
        envs.close()
    single = rates["single env (gymnasium.make)"]
    for name, rate in rates.items():
        print(f"{name:32s} {rate:9.0f} steps/s  {rate / single:5.2f} x single env")
    print(f"load average after {os.getloadavg()[0]:.2f}")


if __name__ == "__main__":
    main()
