"""The clearance of straight moves as one compiled loop (see :mod:`wolfnav._jit`).

:func:`segment_min_loops` is :func:`wolfnav.planners.sensed.segment_distances` followed by
the minimum over the points, operation for operation; :data:`SEGMENT_MIN` is it compiled,
or ``None`` without Numba. The square root is taken once, of the smallest squared distance:
``sqrt`` is correctly rounded and monotone, so that is the smallest of the distances, bit for
bit.
"""

from __future__ import annotations

import math

import numpy as np

from wolfnav._jit import fmax, fmin, kernel


def segment_min_loops(a: np.ndarray, ends: np.ndarray, q: np.ndarray, out: np.ndarray) -> None:
    """Write to ``out[i]`` the distance from the segment ``a -> ends[i]`` to the nearest of
    the points ``q`` (m, 2), m >= 1."""
    for i in range(ends.shape[0]):
        d0 = ends[i, 0] - a[0]
        d1 = ends[i, 1] - a[1]
        length2 = fmax(d0 * d0 + d1 * d1, 1e-12)
        best = math.inf
        for j in range(q.shape[0]):
            rx = q[j, 0] - a[0]
            ry = q[j, 1] - a[1]
            t = fmin(fmax((rx * d0 + ry * d1) / length2, 0.0), 1.0)
            dx = rx - t * d0
            dy = ry - t * d1
            best = fmin(best, dx * dx + dy * dy)
        out[i] = math.sqrt(best)


SEGMENT_MIN = kernel(segment_min_loops)
