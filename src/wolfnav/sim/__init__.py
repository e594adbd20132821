"""The episode: its step (:class:`Episode`), the loop a planner drives (:func:`simulate`),
collision checks, metrics and the trajectory record."""

from __future__ import annotations

from wolfnav.sim.episode import EpisodeResult, episode_result, simulate
from wolfnav.sim.metrics import STATUSES, Metrics
from wolfnav.sim.step import Episode, planner_spec

__all__ = [
    "STATUSES",
    "Episode",
    "EpisodeResult",
    "Metrics",
    "episode_result",
    "planner_spec",
    "simulate",
]
