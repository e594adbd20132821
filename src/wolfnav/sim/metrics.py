"""Episode metrics: the JSON contract of DESIGN.md."""

from __future__ import annotations

import math
from dataclasses import asdict, dataclass

import numpy as np

STATUSES = ("reached", "collision", "unreachable", "timeout", "stuck")


@dataclass(frozen=True)
class Metrics:
    """What one episode measured.

    An episode ends at its first contact, so ``collisions`` is 1 when it ended with status
    ``collision`` and 0 otherwise (kept as a count: it is DESIGN.md's JSON contract, and
    what every results file and table reads); ``collided_with`` says what the robot's disc
    touched then, ``"static"`` (a static obstacle, a wall or an occupied map cell; also
    when a moving obstacle was touched in the same step) or ``"moving"``, and is None
    without a collision. ``min_clearance`` is the smallest distance between the robot's
    disc and any obstacle or wall over the run (negative only at the contact that ended
    it). ``optimal_length`` is the oracle's
    shortest path with the whole static map known, from the start to the target's
    position at the end of the episode, minus the goal tolerance (the robot only has to
    enter the tolerance disc); ``length_ratio`` is ``path_length / optimal_length``.
    ``scen_optimal_length`` (MovingAI runs only) is the ``.scen`` row's octile optimum times
    the map resolution, start to goal cell centre (no tolerance subtracted).
    """

    status: str
    path_length: float
    steps: int
    sim_time: float
    collisions: int
    collided_with: str | None
    min_clearance: float
    total_turn: float
    plan_ms_median: float
    plan_ms_p99: float
    optimal_length: float
    length_ratio: float
    final_distance: float
    scen_optimal_length: float | None = None

    def to_dict(self) -> dict[str, float | int | str | None]:
        """A JSON-ready dict (non-finite floats become None; no ``scen_optimal_length``
        unless the scenario came from a ``.scen`` row)."""
        out: dict[str, float | int | str | None] = {}
        for key, value in asdict(self).items():
            if key == "scen_optimal_length" and value is None:
                continue
            if isinstance(value, float) and not math.isfinite(value):
                out[key] = None
            else:
                out[key] = value
        return out


def path_length(trajectory: np.ndarray) -> float:
    """Length of the driven polyline."""
    return float(np.linalg.norm(np.diff(trajectory[:, :2], axis=0), axis=1).sum())


def total_turn(trajectory: np.ndarray) -> float:
    """Sum of absolute heading changes (rad)."""
    dh = np.diff(trajectory[:, 2])
    return float(np.abs(np.remainder(dh + np.pi, 2 * np.pi) - np.pi).sum())


def percentile_ms(plan_seconds: np.ndarray, q: float) -> float:
    """A percentile of planning times in milliseconds (NaN when there are none)."""
    if plan_seconds.size == 0:
        return math.nan
    return float(np.percentile(plan_seconds, q) * 1e3)
