"""Wrapping angles into (−π, π], compiled (see :mod:`wolfnav._jit`).

``fmod`` by the float ``2π`` is exact, and the one correction by ±2π that follows is exact
too (Sterbenz's lemma), so wrapping an angle twice gives the same float and an angle already
in range comes back unchanged. :func:`wolfnav.robot.kinematics.wrap_angle` is the
NumPy-facing entry point.
"""

from __future__ import annotations

import math

import numpy as np

from wolfnav._jit import jit

TWO_PI = 2.0 * math.pi


@jit
def wrap_one(x: float) -> float:
    """One angle wrapped into (−π, π]; NaN if it is not finite."""
    if not math.isfinite(x):
        return math.nan
    x = np.fmod(x, TWO_PI)  # exact; Numba has no math.fmod
    if x > math.pi:
        x -= TWO_PI
    elif x <= -math.pi:
        x += TWO_PI
    return x


@jit
def wrap_loops(angles: np.ndarray, out: np.ndarray) -> None:
    """Write ``angles`` (n,) wrapped into (−π, π] to ``out`` (n,)."""
    for i in range(angles.shape[0]):
        out[i] = wrap_one(angles[i])
