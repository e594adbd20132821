"""The swarm planner's command as one compiled call (see :mod:`wolfnav._jit`).

:func:`command_loops` is :meth:`wolfnav.planners.swarm.SwarmPlanner._command` with its
safety check, operation for operation: the turn towards the chosen heading within the
turn-rate limit, the speed scaled by the alignment left, and the stop when the step would
bring the disc too close to a remembered point. ``math.remainder`` is computed exactly, as
IEEE's remainder is (:func:`remainder`), and Python's ``min`` and ``max`` keep their choice
between equal values. :data:`COMMAND` is it compiled, or ``None`` without Numba.
"""

from __future__ import annotations

import math

import numpy as np

from wolfnav._jit import helper, kernel, py_max, py_min
from wolfnav.planners.clearance_kernel import SEGMENT_MIN, segment_min_loops

_segment_min = SEGMENT_MIN if SEGMENT_MIN is not None else segment_min_loops
_TWO_PI = 2.0 * math.pi


def remainder(x: float, y: float) -> float:
    """``math.remainder(x, y)`` for a finite ``x`` and ``y > 0``: ``x - n*y`` with ``n`` the
    nearest integer to ``x / y``, ties to even, which is exact (so any exact method gives
    Python's result): ``fmod`` (exact), then one exact step of ``y`` (Sterbenz), the parity
    of a tie read off ``fmod(x, 2y)``."""
    r = np.fmod(x, y)
    half = 0.5 * y
    if abs(r) > half or (abs(r) == half and abs(np.fmod(x, 2.0 * y)) >= y):
        r -= math.copysign(y, r)
    return r


remainder = helper(remainder)


def command_loops(
    pose: np.ndarray, phi: float, factor: float, static_pts: np.ndarray, prm: np.ndarray
) -> tuple[float, float]:
    """The speed and turn rate for heading ``phi`` at speed ``factor`` from ``pose``, with
    ``prm`` = (max turn rate, dt, max speed, radius, safety margin); 0 speed when the step
    is unsafe for the ``static_pts``."""
    max_turn, dt, max_speed, radius, margin = prm[0], prm[1], prm[2], prm[3], prm[4]
    heading = pose[2]
    error = remainder(phi - heading, _TWO_PI)
    turn_rate = py_max(-max_turn, py_min(max_turn, error / dt))
    new_heading = heading + turn_rate * dt
    residual = remainder(phi - new_heading, _TWO_PI)
    speed = max_speed * factor * py_max(0.0, math.cos(residual))
    if speed == 0.0 or static_pts.shape[0] == 0:
        return speed, turn_rate
    start = pose[:2].copy()
    travel = speed * dt
    end = np.empty((1, 2))
    end[0, 0] = start[0] + travel * math.cos(new_heading)
    end[0, 1] = start[1] + travel * math.sin(new_heading)
    here2 = np.inf
    for i in range(static_pts.shape[0]):
        rx = static_pts[i, 0] - start[0]
        ry = static_pts[i, 1] - start[1]
        d2 = rx * rx + ry * ry
        if d2 < here2:
            here2 = d2
    need = py_min(radius + 0.5 * margin, math.sqrt(here2) - 1e-9)
    gap = np.empty(1)
    _segment_min(start, end, static_pts, gap)
    return (speed if gap[0] >= need else 0.0), turn_rate


COMMAND = kernel(command_loops)
