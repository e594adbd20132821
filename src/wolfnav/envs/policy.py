"""A wolfnav planner as a policy of :class:`~wolfnav.envs.navigate.NavigateEnv`.

``PlannerPolicy(planner)(env)`` gives the action the planner chooses for the environment's
current step. The planner acts on the episode's own
:class:`~wolfnav.planners.base.Observation` (its pose, the target, the scan, the time) and
is reset with the episode's planner stream at each new episode, exactly as
:func:`wolfnav.simulate` resets and drives it: the environment stepped with these actions
runs the episode ``wolfnav run --seed`` runs, bit for bit. A planner's proof that the
target cannot be reached is passed on with :meth:`NavigateEnv.claim_unreachable`.
"""

from __future__ import annotations

from typing import Any

import gymnasium as gym
import numpy as np

from wolfnav.envs.navigate import NavigateEnv
from wolfnav.errors import ParameterError
from wolfnav.planners import Planner
from wolfnav.sim import Episode
from wolfnav.sim.episode import resolve_planner


class PlannerPolicy:
    """Drive a :class:`NavigateEnv` (or any wrapper of one) with a wolfnav planner.

    ``planner`` is a name from :func:`wolfnav.planners.available` (``params`` go to its
    constructor) or a :class:`~wolfnav.planners.base.Planner`. Call it once per step,
    between ``reset`` / ``step`` calls of the environment.
    """

    def __init__(self, planner: str | Planner = "mgwo", **params: Any) -> None:
        self.name, self.planner = resolve_planner(planner, params)
        self._episode: Episode | None = None

    def __call__(self, env: gym.Env) -> np.ndarray:
        """The planner's (speed, turn rate) for ``env``'s current step."""
        nav = env.unwrapped
        if not isinstance(nav, NavigateEnv):
            raise ParameterError(f"PlannerPolicy drives a NavigateEnv, got {type(nav).__name__}")
        episode = nav.episode
        if episode is None:
            raise ParameterError("reset the environment before asking the policy")
        if episode.observation is None:
            raise ParameterError(f"the episode has ended ({episode.status}); reset the environment")
        if episode is not self._episode:
            self.planner.reset(episode.spec, episode.planner_rng)
            self._episode = episode
        action = self.planner.act(episode.observation)
        if getattr(action, "unreachable", False):
            nav.claim_unreachable()
        return np.array([action.speed, action.turn_rate], dtype=np.float64)
