"""Unicycle kinematics of the robot: the paper's position update, eqs (1)-(2).

The paper moves the robot by ``X_next = X + V·cos θ`` and ``Y_next = Y + V·sin θ`` where
θ is the heading chosen for the step. Here the step is split into two ordered parts so
that the limits of a real platform apply: first the heading turns by ``turn_rate·dt``
(the turn rate clipped to ``±max_turn_rate``), then the robot drives ``speed·dt`` along
the *new* heading (speed clipped to ``±max_speed``; a negative speed backs off, the
paper's "negative velocity"). ``V`` of eqs (1)-(2) is therefore ``speed·dt``.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike, NDArray

from wolfnav._jit import jit
from wolfnav.errors import ParameterError
from wolfnav.robot.angle_kernel import wrap_loops, wrap_one

__all__ = ["Unicycle", "unicycle_step", "wrap_angle"]


def wrap_angle(a: ArrayLike) -> NDArray[np.float64] | float:
    """Wrap angles (radians) into the half-open interval (−π, π].

    Works element-wise on arrays; a scalar in gives a Python float out. ``−π`` maps to
    ``π`` so that every direction has exactly one representative. Angles already in
    range come back unchanged, bit for bit, and the others are reduced exactly modulo
    the float ``2π`` (:mod:`wolfnav.robot.angle_kernel`), so repeated wrapping never
    drifts. Non-finite angles give NaN.
    """
    arr = np.asarray(a, dtype=np.float64)
    if arr.ndim == 0:
        return float(wrap_one(float(arr)))
    flat = np.ascontiguousarray(arr).reshape(-1)
    out = np.empty(flat.shape[0])
    wrap_loops(flat, out)
    return out.reshape(arr.shape)


@jit
def unicycle_step(
    x: float,
    y: float,
    heading: float,
    speed: float,
    turn_rate: float,
    max_speed: float,
    max_turn_rate: float,
    dt: float,
) -> tuple[float, float, float]:
    """Eqs (1)-(2) with a platform's limits: the heading turns by the clipped
    ``turn_rate·dt`` and is wrapped, then the robot drives the clipped ``speed·dt`` (the
    paper's ``V``) along the new heading. Returns the new ``(x, y, heading)``."""
    v = min(max(speed, -max_speed), max_speed)
    w = min(max(turn_rate, -max_turn_rate), max_turn_rate)
    theta = wrap_one(heading + w * dt)
    dist = v * dt
    return x + dist * math.cos(theta), y + dist * math.sin(theta), theta


def _positive(name: str, value: float, *, allow_inf: bool = False) -> float:
    try:
        v = float(value)
    except (TypeError, ValueError):
        raise ParameterError(f"{name} must be a number, got {value!r}") from None
    if math.isnan(v) or v <= 0.0 or (math.isinf(v) and not allow_inf):
        kind = "positive" if allow_inf else "positive and finite"
        raise ParameterError(f"{name} must be {kind}, got {value!r}")
    return v


def _finite_scalar(name: str, value: float) -> float:
    try:
        v = float(value)
    except (TypeError, ValueError):
        raise ParameterError(f"{name} must be a number, got {value!r}") from None
    if not math.isfinite(v):
        raise ParameterError(f"{name} must be finite, got {value!r}")
    return v


def _pose(pose: ArrayLike) -> NDArray[np.float64]:
    p = np.asarray(pose, dtype=np.float64)
    if p.shape != (3,) or not np.isfinite(p).all():
        raise ParameterError(f"pose must be a finite (x, y, heading) triple, got {pose!r}")
    return p


@dataclass(frozen=True)
class Unicycle:
    """A disc robot of ``radius`` driven by a speed and a turn rate, both bounded.

    ``max_turn_rate`` may be ``inf`` (the robot can face any heading within one step);
    ``radius`` and ``max_speed`` must be positive and finite.
    """

    radius: float
    max_speed: float
    max_turn_rate: float

    def __post_init__(self) -> None:
        object.__setattr__(self, "radius", _positive("radius", self.radius))
        object.__setattr__(self, "max_speed", _positive("max_speed", self.max_speed))
        object.__setattr__(
            self,
            "max_turn_rate",
            _positive("max_turn_rate", self.max_turn_rate, allow_inf=True),
        )

    def step(self, pose: ArrayLike, speed: float, turn_rate: float, dt: float) -> NDArray:
        """Advance ``pose`` = (x, y, heading) by one control step of length ``dt``, eqs (1)-(2).

        Order: the heading turns first by the clipped ``turn_rate·dt`` and is wrapped to
        (−π, π]; the position then moves by the clipped ``speed·dt`` along the new heading.
        Returns a new (3,) array.
        """
        p = _pose(pose)
        dt = _positive("dt", dt)
        return self.advance(
            p, _finite_scalar("speed", speed), _finite_scalar("turn_rate", turn_rate), dt
        )

    def advance(
        self, pose: NDArray[np.float64], speed: float, turn_rate: float, dt: float
    ) -> NDArray:
        """:meth:`step` without checking its inputs (the simulator's, already checked): a
        float64 (3,) ``pose``, finite ``speed`` and ``turn_rate``, a positive ``dt``."""
        x, y, theta = pose.tolist()
        limits = (self.max_speed, self.max_turn_rate)
        return np.array(unicycle_step(x, y, theta, float(speed), float(turn_rate), *limits, dt))

    def turn_rate_toward(
        self, heading: ArrayLike, target_heading: ArrayLike, dt: float
    ) -> NDArray[np.float64] | float:
        """Turn rate that steers from ``heading`` toward ``target_heading`` in one step.

        The shortest way round (``wrap(target − heading) / dt``), clipped to
        ``±max_turn_rate``. Vectorised over either argument.
        """
        dt = _positive("dt", dt)
        rate = np.asarray(wrap_angle(np.subtract(target_heading, heading))) / dt
        out = np.clip(rate, -self.max_turn_rate, self.max_turn_rate)
        if out.ndim == 0:
            return float(out)
        return out

    def predict(
        self, pose: ArrayLike, headings: ArrayLike, speed: ArrayLike, dt: float
    ) -> NDArray[np.float64]:
        """Positions (n, 2) reached in one step when each heading of ``headings`` is commanded.

        For the planner's candidate headings φ: the turn is the one of
        :meth:`turn_rate_toward` (so a φ beyond the turn-rate limit is only partly
        reached), ``speed`` (scalar or (n,)) is clipped to ``±max_speed``, and the
        result equals ``step(pose, speed, turn_rate_toward(pose[2], φ, dt), dt)[:2]``
        for every candidate (:func:`unicycle_step` of each).
        """
        p = _pose(pose)
        dt = _positive("dt", dt)
        phi = np.asarray(headings, dtype=np.float64)
        if phi.ndim != 1 or not np.isfinite(phi).all():
            raise ParameterError("headings must be a finite 1-D array")
        v = np.asarray(speed, dtype=np.float64)
        if v.ndim > 1 or (v.ndim == 1 and v.shape != phi.shape) or not np.isfinite(v).all():
            raise ParameterError("speed must be a finite scalar or an array shaped like headings")
        speeds = np.broadcast_to(v, phi.shape).tolist()
        rates = np.asarray(self.turn_rate_toward(p[2], phi, dt)).tolist()
        x, y, theta = p.tolist()
        limits = (self.max_speed, self.max_turn_rate)
        out = np.empty((phi.shape[0], 2))
        for i, (vi, wi) in enumerate(zip(speeds, rates, strict=True)):
            out[i] = unicycle_step(x, y, theta, vi, wi, *limits, dt)[:2]
        return out
