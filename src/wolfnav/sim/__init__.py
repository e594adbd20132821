"""The episode loop, collision checks, metrics and the trajectory record."""

from __future__ import annotations

from wolfnav.sim.episode import EpisodeResult, planner_spec, simulate
from wolfnav.sim.metrics import STATUSES, Metrics

__all__ = ["STATUSES", "EpisodeResult", "Metrics", "planner_spec", "simulate"]
