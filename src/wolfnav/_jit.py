"""Optional compiled kernels: the NumPy code's own arithmetic, fused into one call.

A control step of the swarm planner is a few hundred NumPy calls on arrays of ten to a
hundred numbers, so its time is NumPy's fixed cost per call, not arithmetic. With the
``fast`` extra (`Numba <https://numba.pydata.org>`_) installed, the hottest chains of
those calls run as one compiled loop each.

A kernel is written as plain loops over the same IEEE-exact operations (``+ - * /``,
``sqrt``, ``abs``, comparisons, and ``numpy.hypot``) in the same order as the
NumPy code it replaces, with NumPy's rules for NaN (``minimum``/``maximum`` propagate it)
and without fast-math, so it returns the NumPy result bit for bit (a NaN result is NaN in
both, but its sign bit may differ: NumPy's reductions return the positive NaN, a loop
whichever NaN arose; every consumer treats any NaN alike): trajectories do not depend on
whether Numba is installed (each kernel's test compares it with the NumPy code, and
``benchmarks/trajectory_hashes.py`` compares whole episodes). What a kernel cannot
reproduce exactly, it leaves to NumPy: BLAS products (whose summation order and fused
multiply-adds depend on the CPU), the pack's ``cos``/``sin`` and ``math.dist``.

Set the environment variable ``WOLFNAV_JIT=0`` to use the NumPy code alone.
"""

from __future__ import annotations

import os
from collections.abc import Callable
from typing import Any

try:  # pragma: no cover - depends on the installed extras
    import numba
except ImportError:  # pragma: no cover
    numba = None


def enabled() -> bool:
    """Whether compiled kernels are used: Numba importable and ``WOLFNAV_JIT`` not ``0``."""
    return numba is not None and os.environ.get("WOLFNAV_JIT", "1") != "0"


def kernel(fn: Callable[..., Any]) -> Callable[..., Any] | None:
    """``fn`` compiled in nopython mode (cached on disk, NumPy's error model: ``sqrt`` of a
    negative number is NaN, not an exception), or ``None`` when kernels are off."""
    if not enabled():
        return None
    try:
        return numba.njit(cache=True, error_model="numpy")(fn)
    except RuntimeError:  # pragma: no cover - no writable cache location: compile per process
        return numba.njit(error_model="numpy")(fn)


def fmax(a: float, b: float) -> float:
    """``numpy.maximum`` of two floats: NaN if either is NaN, ``b`` when they are equal."""
    return a if (a > b or a != a) else b


def fmin(a: float, b: float) -> float:
    """``numpy.minimum`` of two floats: NaN if either is NaN, ``b`` when they are equal."""
    return a if (a < b or a != a) else b


def helper(fn: Callable[..., Any], inline: bool = True) -> Callable[..., Any]:
    """``fn`` compiled for the kernels that call it (inlined into them, or as a function of
    its own when ``inline`` is false), or ``fn`` itself when kernels are off (the
    plain-Python kernels then call it as it is)."""
    if not enabled():
        return fn
    return numba.njit(inline="always" if inline else "never", error_model="numpy")(fn)


fmax = helper(fmax)
fmin = helper(fmin)
