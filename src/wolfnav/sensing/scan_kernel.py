"""A scan's own arithmetic as compiled loops (see :mod:`wolfnav._jit`).

:func:`ranges_loops` turns the largest inverse ranges into ranges and hits, as the end of
:func:`wolfnav.sensing.lidar._cast` and :meth:`~wolfnav.sensing.lidar.Lidar.read` do it (three
NumPy calls and a comparison), and :func:`hit_points_loops` is
:meth:`~wolfnav.sensing.lidar.Scan.points` (the hit beams' ranges along their directions).
Both use ``+ - * /`` and comparisons only, so they give NumPy's values bit for bit.
:data:`RANGES` and :data:`HIT_POINTS` are them compiled, or ``None`` without Numba.
"""

from __future__ import annotations

import numpy as np

from wolfnav._jit import fmax, fmin, kernel


def ranges_loops(inv_t: np.ndarray, floor: float, max_range: float, hits: np.ndarray) -> None:
    """In place: ``inv_t = min(1 / max(inv_t, floor), max_range)`` (NumPy's NaN rules), and
    ``hits = inv_t < max_range``."""
    for b in range(inv_t.shape[0]):
        r = fmin(1.0 / fmax(inv_t[b], floor), max_range)
        inv_t[b] = r
        hits[b] = r < max_range


def hit_points_loops(
    origin: np.ndarray, ranges: np.ndarray, hits: np.ndarray, dirs: np.ndarray, out: np.ndarray
) -> int:
    """Write ``origin + range * (cos, sin)`` of every hit beam to ``out`` (in beam order);
    return how many. ``dirs`` is (2, b)."""
    n = 0
    for b in range(ranges.shape[0]):
        if hits[b]:
            out[n, 0] = origin[0] + ranges[b] * dirs[0, b]
            out[n, 1] = origin[1] + ranges[b] * dirs[1, b]
            n += 1
    return n


RANGES = kernel(ranges_loops)
HIT_POINTS = kernel(hit_points_loops)
