"""The episode loop: a planner drives :class:`~wolfnav.sim.step.Episode` (sense, plan,
move, check) until reached, collision, unreachable, timeout or stuck, and the result is
measured against the oracle's shortest path.

The planner gets an :class:`~wolfnav.planners.base.Observation` each step and is reset
with the episode's planner stream, spawned from the seed beside the sensor noise's, so the
same scenario, planner and seed give the same trajectory bit for bit.
"""

from __future__ import annotations

import time
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from wolfnav import __version__
from wolfnav.errors import ParameterError, WolfnavError
from wolfnav.planners import Planner, PlannerSpec, make
from wolfnav.planners.grid_oracle import grid_shortest_path
from wolfnav.planners.oracle import OraclePath, shortest_path
from wolfnav.sim.metrics import Metrics
from wolfnav.sim.step import Episode, check_seed
from wolfnav.world import Scenario, load_scenario


@dataclass(frozen=True)
class EpisodeResult:
    """Everything one episode produced: the trajectory, timings, metrics, what was sensed.

    ``params`` are the parameters given to the planner's constructor; ``planner_params``
    every parameter the planner ran with (:meth:`~wolfnav.planners.base.Planner.params`
    under this episode's spec: defaults included, those derived from the robot, sensor or
    map as derived), None for a planner that is not a :class:`Planner`.
    ``used_seed`` is False when the episode drew nothing from either of its random streams
    (no sensor noise, and the planner neither drew from its generator nor spawned one from
    it): the seed then reached nothing, and every other seed gives this episode bit for bit.
    """

    scenario: Scenario
    planner: str
    seed: int
    metrics: Metrics
    trajectory: np.ndarray
    times: np.ndarray
    goal_trajectory: np.ndarray
    plan_seconds: np.ndarray
    sense_seconds: np.ndarray
    sensed_points: np.ndarray
    oracle: OraclePath | None
    scans: np.ndarray | None = None
    params: dict[str, Any] = field(default_factory=dict)
    used_seed: bool = True
    planner_params: dict[str, Any] | None = None

    @property
    def status(self) -> str:
        """How the episode ended: reached, collision, unreachable, timeout or stuck."""
        return self.metrics.status

    def to_dict(self) -> dict[str, Any]:
        """The JSON contract: scenario, planner, the parameters it ran with, seed, wolfnav's
        version and every metric."""
        return {
            "scenario": self.scenario.name,
            "planner": self.planner,
            "planner_params": self.planner_params,
            "seed": self.seed,
            "wolfnav_version": __version__,
            **self.metrics.to_dict(),
        }


_ORACLE_CACHE: dict[tuple[int, float, float], tuple[Scenario, OraclePath | None]] = {}


def oracle_path(scenario: Scenario, goal: np.ndarray) -> OraclePath | None:
    """The full-knowledge shortest path from the start to ``goal`` (None if undefined).

    A world with an occupancy grid uses the grid oracle (its cells grown like the shapes;
    see :mod:`wolfnav.planners.grid_oracle`), with the static shapes if there are any.
    """
    key = (id(scenario), float(goal[0]), float(goal[1]))
    cached = _ORACLE_CACHE.get(key)
    if cached is not None and cached[0] is scenario:
        return cached[1]
    world = scenario.world
    try:
        result: OraclePath | None
        if world.grid is not None:
            result = grid_shortest_path(
                world.grid,
                scenario.robot.start,
                goal,
                radius=scenario.robot.radius,
                shapes=world.static_shapely(),
            )
        else:
            result = shortest_path(
                world.static_shapely(),
                scenario.robot.start,
                goal,
                radius=scenario.robot.radius,
                bounds=world.bounds,
            )
    except WolfnavError:
        result = None
    if len(_ORACLE_CACHE) > 256:
        _ORACLE_CACHE.clear()
    _ORACLE_CACHE[key] = (scenario, result)
    return result


def _params_of(agent: Any, spec: PlannerSpec) -> dict[str, Any] | None:
    """``agent.params(spec)``, every parameter a :class:`Planner` runs with; None for another
    object (any object with ``reset`` and ``act`` may drive an episode)."""
    return agent.params(spec) if isinstance(agent, Planner) else None


def resolve_planner(planner: str | Planner, params: dict[str, Any]) -> tuple[str, Any]:
    """(name, planner object) of ``planner``: a name from :func:`wolfnav.planners.available`
    made with ``params``, or any object with ``reset`` and ``act`` (then without params)."""
    if isinstance(planner, str):
        return planner, make(planner, **params)
    if not (callable(getattr(planner, "reset", None)) and callable(getattr(planner, "act", None))):
        raise ParameterError(
            f"planner must be a name from wolfnav.planners.available() or a Planner, "
            f"got {type(planner).__name__}"
        )
    if params:
        raise ParameterError("planner parameters go to make(); pass a name to use them")
    return getattr(planner, "name", type(planner).__name__), planner


def simulate(
    scenario: Scenario | str,
    planner: str | Planner = "mgwo",
    seed: int = 0,
    *,
    max_steps: int | None = None,
    record_scans: bool = False,
    oracle: bool = True,
    **params: Any,
) -> EpisodeResult:
    """Run one episode and measure it.

    ``scenario`` is a :class:`Scenario`, a built-in name or a path; ``planner`` a name
    from :func:`wolfnav.planners.available` (``params`` go to its constructor) or a
    :class:`Planner`. ``max_steps`` overrides the scenario's; ``record_scans`` keeps every
    scan's ranges for animations; ``oracle=False`` skips the shortest-path yardstick.
    """
    if not isinstance(scenario, Scenario):
        scenario = load_scenario(scenario)
    check_seed(seed)
    name, agent = resolve_planner(planner, params)
    episode = Episode(
        scenario, seed, max_steps=max_steps, record_scans=record_scans, driver=f"planner {name!r}"
    )
    planner_rng = episode.planner_rng
    planner_state = planner_rng.bit_generator.state
    planner_params = _params_of(agent, episode.spec)
    agent.reset(episode.spec, planner_rng)
    plan_seconds = np.empty(episode.max_steps)
    while episode.status is None:
        started = time.perf_counter()
        action = agent.act(episode.observation)
        plan_seconds[episode.steps] = time.perf_counter() - started
        episode.step(action)
    return episode_result(
        episode,
        name,
        best=oracle_path(scenario, episode.goal) if oracle else None,
        plan_seconds=plan_seconds[: episode.steps],
        sensed_points=agent.sensed_points(),
        params=dict(params),
        planner_params=planner_params,
        used_seed=scenario.sensor.noise_std > 0
        or episode.planner_seq.n_children_spawned > 0
        or planner_rng.bit_generator.state != planner_state,
    )


def episode_result(
    episode: Episode,
    planner: str,
    *,
    best: OraclePath | None = None,
    plan_seconds: np.ndarray | None = None,
    sensed_points: np.ndarray | None = None,
    params: dict[str, Any] | None = None,
    planner_params: dict[str, Any] | None = None,
    used_seed: bool = True,
) -> EpisodeResult:
    """The record of ``episode`` so far, driven by ``planner`` (a name): its trajectory,
    timings and metrics (:meth:`Episode.metrics` with the oracle's path ``best``)."""
    plan = np.empty(0) if plan_seconds is None else plan_seconds
    steps = episode.steps
    return EpisodeResult(
        scenario=episode.scenario,
        planner=planner,
        seed=episode.seed,
        metrics=episode.metrics(best, plan),
        trajectory=episode.trajectory,
        times=np.arange(steps + 1) * episode.dt,
        goal_trajectory=episode.goal_trajectory,
        plan_seconds=plan,
        sense_seconds=episode.sense_seconds,
        sensed_points=np.empty((0, 2)) if sensed_points is None else sensed_points,
        oracle=best,
        scans=episode.scans,
        params={} if params is None else params,
        planner_params=planner_params,
        used_seed=used_seed,
    )
