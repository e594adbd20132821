"""The curved rollouts of DWA's closed-form clearance as compiled loops (see :mod:`wolfnav._jit`).

:func:`arc_near_loops` and :func:`arc_entry_loops` are the per-(pair, point) arithmetic of
:func:`wolfnav.planners.dwa.arc_clearance` for the curved pairs, operation for operation and
in the same order; :data:`ARC_NEAR` and :data:`ARC_ENTRY` are them compiled, or ``None``
without Numba. The ``arctan2`` of every pair and point and the ``arccos`` of the entry
angles stay in NumPy and are passed in (NumPy's SIMD versions round differently from the C
library's on some CPUs), as do the ``cos``/``sin`` of each pair's two end angles.
"""

from __future__ import annotations

import math

import numpy as np

from wolfnav._jit import fmax, fmin, helper, kernel

_TAU = 2 * math.pi


def _remainder(a: float, b: float) -> float:
    """``numpy.remainder`` of two floats: ``fmod`` moved to the sign of ``b``."""
    mod = np.fmod(a, b)
    if mod != 0.0:
        if (b < 0.0) != (mod < 0.0):
            mod += b
    else:
        mod = math.copysign(0.0, b)
    return mod


_remainder = helper(_remainder)


def arc_near_loops(
    qx: np.ndarray,
    qy: np.ndarray,
    angle: np.ndarray,
    r: np.ndarray,
    b0: np.ndarray,
    sign: np.ndarray,
    sweep: np.ndarray,
    ends_trig: np.ndarray,
    need: float,
    min_dist: np.ndarray,
    rows: np.ndarray,
    cols: np.ndarray,
    kappa: np.ndarray,
    gamma: np.ndarray,
) -> int:
    """Closest approach of each curved pair ``i`` to the points, into ``min_dist[i]``, and
    the (pair, point) entries whose point comes within ``need`` of the arc's circle (in
    row-major order, as ``numpy.nonzero`` lists them): their indices, the cosine ``kappa``
    of half the angle the disc of radius ``need`` spans on the circle (before ``arccos``)
    and the point's angle ``gamma`` along the arc. Returns how many entries.

    ``qx``, ``qy`` (n, k) are the points relative to each circle's centre and ``angle``
    their ``arctan2``; ``r``, ``b0``, ``sign``, ``sweep`` (n,) each circle's radius, start
    angle, turning sign and swept angle; ``ends_trig`` (n, 4) the ``cos``, ``sin`` of ``b0``
    and of the end angle ``b0 + sign * sweep``.
    """
    need2 = need * need
    m = 0
    for i in range(qx.shape[0]):
        ri = r[i]
        c0, s0, c1, s1 = ends_trig[i, 0], ends_trig[i, 1], ends_trig[i, 2], ends_trig[i, 3]
        best = math.inf
        for j in range(qx.shape[1]):
            x = qx[i, j]
            y = qy[i, j]
            dist = np.hypot(x, y)
            g = _remainder(sign[i] * (angle[i, j] - b0[i]), _TAU)
            if g <= sweep[i]:
                closest = dist
            else:
                closest = fmax(x * c0 + y * s0, x * c1 + y * s1)
            best = fmin(best, ri * ri + dist * dist - 2.0 * ri * closest)
            if abs(dist - ri) < need:
                rows[m] = i
                cols[m] = j
                kappa[m] = fmin(
                    fmax((ri * ri + dist * dist - need2) / fmax(2.0 * ri * dist, 1e-300), -1.0),
                    1.0,
                )
                gamma[m] = g
                m += 1
        min_dist[i] = math.sqrt(fmax(best, 0.0))
    return m


ARC_NEAR = kernel(arc_near_loops)


def arc_entry_loops(
    rows: np.ndarray,
    alpha: np.ndarray,
    gamma: np.ndarray,
    sweep: np.ndarray,
    rate: np.ndarray,
    entry: np.ndarray,
) -> None:
    """Fold each near entry's first contact into ``entry[pair]`` (``inf`` where none): the
    arc length ``rate * start`` to the angle ``start`` where the disc is entered, when that
    lies within the pair's ``sweep``; ``alpha`` is the ``arccos`` of the entry's ``kappa``."""
    for e in range(rows.shape[0]):
        i = rows[e]
        g = gamma[e]
        a = alpha[e]
        start = 0.0 if g + a >= _TAU else fmax(g - a, 0.0)
        if start <= sweep[i]:
            entry[i] = fmin(entry[i], rate[i] * start)


ARC_ENTRY = kernel(arc_entry_loops)
