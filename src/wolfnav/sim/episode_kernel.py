"""The episode's stuck rule as one compiled loop (see :mod:`wolfnav._jit`).

The rule asks whether every position of the last ``stuck_window`` seconds lies less than
``stuck_progress`` from the first of them: ``np.linalg.norm(recent - recent[0], axis=1)``
over a few hundred rows, every control step. :func:`stayed_loops` computes the same
distances (``sqrt(dx*dx + dy*dy)``, NumPy's sum of two squares) and stops at the first one
that is not below the bound, which gives the same answer. :data:`STAYED` is it compiled, or
``None`` without Numba.
"""

from __future__ import annotations

import math

import numpy as np

from wolfnav._jit import kernel


def stayed_loops(trajectory: np.ndarray, start: int, stop: int, progress: float) -> bool:
    """Whether rows ``start .. stop - 1`` of ``trajectory`` (n, >= 2) all lie less than
    ``progress`` from row ``start`` (a NaN distance is not less)."""
    x0 = trajectory[start, 0]
    y0 = trajectory[start, 1]
    for i in range(start, stop):
        dx = trajectory[i, 0] - x0
        dy = trajectory[i, 1] - y0
        if not math.sqrt(dx * dx + dy * dy) < progress:
            return False
    return True


STAYED = kernel(stayed_loops)


def stayed(trajectory: np.ndarray, start: int, stop: int, progress: float) -> bool:
    """The stuck rule over rows ``start .. stop - 1`` (compiled, or NumPy's norm)."""
    if STAYED is not None:
        return bool(STAYED(trajectory, start, stop, progress))
    recent = trajectory[start:stop, :2]
    return bool(np.linalg.norm(recent - recent[0], axis=1).max() < progress)
