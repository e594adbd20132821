"""Wrapping angles into (−π, π] as one compiled loop (see :mod:`wolfnav._jit`).

:func:`wrap_loops` is the array branch of :func:`wolfnav.robot.kinematics.wrap_angle`
(of ``a + offset``: the lidar's beam angles are its relative angles plus the heading),
operation for operation: ``fmod`` by the float ``2π`` (exact in every implementation),
then one correction by ±2π, so it returns NumPy's result bit for bit. :func:`wrap_one` is the same
for one angle (the compiled kernels' scalar wrap). :data:`WRAP` is it compiled, or ``None``
without Numba.
"""

from __future__ import annotations

import math

import numpy as np

from wolfnav._jit import helper, kernel

_TWO_PI = 2.0 * math.pi
_PI = math.pi


def wrap_one(v: float) -> float:
    """One angle wrapped into (−π, π]; NaN if it is not finite (``fmod`` would give NaN)."""
    if not math.isfinite(v):
        return np.nan
    v = np.fmod(v, _TWO_PI)
    if v > _PI:
        v -= _TWO_PI
    if v <= -_PI:
        v += _TWO_PI
    return v


wrap_one = helper(wrap_one)


def wrap_loops(a: np.ndarray, offset: float, shift: bool, out: np.ndarray) -> None:
    """Write ``a`` (n,), plus ``offset`` if ``shift``, wrapped into (−π, π] to ``out`` (n,);
    non-finite angles give NaN."""
    for i in range(a.shape[0]):
        out[i] = wrap_one(a[i] + offset if shift else a[i])


WRAP = kernel(wrap_loops)
