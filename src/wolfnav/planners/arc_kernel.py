"""DWA's compiled loops: the window's velocity grid and the curved rollouts' clearance.

(See :mod:`wolfnav._jit`.) :func:`window_loops` is the grid of
:meth:`wolfnav.planners.dwa.DWAPlanner.window` (``numpy.linspace``'s arithmetic, laid out
as ``numpy.meshgrid`` and ``ravel`` lay it out), :data:`WINDOW` it compiled.

:func:`arc_near_loops` and :func:`arc_entry_loops` are the per-(pair, point) arithmetic of
:func:`wolfnav.planners.dwa.arc_clearance` for the curved pairs, operation for operation and
in the same order, over the entries :func:`arc_candidates_loops` keeps: those that can be a
pair's closest point or come near its arc, whatever the rounding (about a quarter of them on
the built-in maps). :data:`ARC_CANDIDATES`, :data:`ARC_NEAR` and :data:`ARC_ENTRY` are them
compiled, or ``None`` without Numba. The ``arctan2`` of the kept entries and the ``arccos``
of the entry angles stay in NumPy and are passed in (NumPy's SIMD versions round differently
from the C library's on some CPUs; element by element, whatever the array around them), as
do the ``cos``/``sin`` of each pair's two end angles.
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


def _linspace(start: float, stop: float, num: int, out: np.ndarray, at: int, every: int) -> None:
    """``numpy.linspace(start, stop, num)`` (num >= 2) written to ``out[at + i * every]``."""
    div = num - 1
    delta = stop - start
    step = delta / div
    for i in range(num):
        y = (i / div) * delta if step == 0 else i * step  # NumPy's branch for tiny steps
        out[at + i * every] = y + start
    out[at + div * every] = stop


_linspace = helper(_linspace)


def window_loops(
    v_lo: float,
    v_hi: float,
    nv: int,
    w_lo: float,
    w_hi: float,
    nw: int,
    v: np.ndarray,
    w: np.ndarray,
) -> None:
    """Fill ``v``, ``w`` (nv * nw,) with the window's pairs: ``v`` runs over
    ``linspace(v_lo, v_hi, nv)`` fastest, ``w`` over ``linspace(w_lo, w_hi, nw)``."""
    for i in range(nw):
        _linspace(v_lo, v_hi, nv, v, i * nv, 1)
    for j in range(nv):
        _linspace(w_lo, w_hi, nw, w, j, nv)


WINDOW = kernel(window_loops)


# Slack of the bounds that skip (pair, point) entries, relative to r^2 + |q|^2: several times
# the rounding error of the squared distances (about 25 units in the last place, worst case).
_SLACK = 64 * 2.0**-52


def arc_candidates_loops(
    points: np.ndarray,
    cx: np.ndarray,
    cy: np.ndarray,
    r: np.ndarray,
    cos_ends: np.ndarray,
    sin_ends: np.ndarray,
    need: float,
    pairs: np.ndarray,
    qx: np.ndarray,
    qy: np.ndarray,
) -> int:
    """The (pair, point) entries :func:`arc_near_loops` must compute, in row-major order:
    the pairs' indices ``pairs`` and the points relative to each arc's centre ``qx``, ``qy``
    (``points[j] - (cx[i], cy[i])``, as NumPy subtracts them). Returns how many.

    The others cannot matter, whatever the rounding: a point is skipped when it is farther
    from the arc's circle than ``need`` (by a margin far above rounding), so it is no near
    entry, and when a lower bound of its squared distance to the arc, ``(|q| - r)^2``, exceeds
    an upper bound of another point's, ``r^2 + |q|^2 - 2 r max(ends)`` (the arc's closest
    point is at least as close as its nearer end), so it is not the closest. Both bounds
    carry a slack of :data:`_SLACK` ``(r^2 + |q|^2)``. ``cos_ends``, ``sin_ends`` (2n,)
    hold the ``cos``, ``sin`` of every start angle, then of every end angle.
    """
    n = cx.shape[0]
    m = 0
    for i in range(n):
        ri = r[i]
        c0, s0, c1, s1 = cos_ends[i], sin_ends[i], cos_ends[n + i], sin_ends[n + i]
        bound = math.inf
        for j in range(points.shape[0]):
            x = points[j, 0] - cx[i]
            y = points[j, 1] - cy[i]
            s = x * x + y * y
            end = max(x * c0 + y * s0, x * c1 + y * s1)
            bound = min(bound, ri * ri + s - 2.0 * ri * end + _SLACK * (ri * ri + s))
        for j in range(points.shape[0]):
            x = points[j, 0] - cx[i]
            y = points[j, 1] - cy[i]
            s = x * x + y * y
            gap = math.sqrt(s) - ri
            near = abs(gap) < need + 1e-12 * (math.sqrt(s) + ri + need)
            # Skipped only when the bound is certainly exceeded: a NaN or infinite point is
            # kept (the exact loop then gives NaN, as NumPy's minimum does).
            if near or not gap * gap - _SLACK * (ri * ri + s) > bound:
                pairs[m] = i
                qx[m] = x
                qy[m] = y
                m += 1
    return m


ARC_CANDIDATES = kernel(arc_candidates_loops)


def arc_near_loops(
    pairs: np.ndarray,
    qx: np.ndarray,
    qy: np.ndarray,
    angle: np.ndarray,
    r: np.ndarray,
    b0: np.ndarray,
    sign: np.ndarray,
    sweep: np.ndarray,
    cos_ends: np.ndarray,
    sin_ends: np.ndarray,
    need: float,
    min_dist: np.ndarray,
    rows: np.ndarray,
    kappa: np.ndarray,
    gamma: np.ndarray,
) -> int:
    """Closest approach of each curved pair ``i`` to the points, into ``min_dist[i]``, and
    the entries whose point comes within ``need`` of the arc's circle (in row-major order,
    as ``numpy.nonzero`` lists them): their pair, the cosine ``kappa`` of half the angle the
    disc of radius ``need`` spans on the circle (before ``arccos``) and the point's angle
    ``gamma`` along the arc. Returns how many entries.

    The entries are those of :func:`arc_candidates_loops` (pair ``pairs[e]``, the point
    ``qx[e]``, ``qy[e]`` relative to its circle's centre, ``angle[e]`` its ``arctan2``);
    ``r``, ``b0``, ``sign``, ``sweep`` (n,) are each circle's radius, start angle, turning
    sign and swept angle, ``cos_ends``, ``sin_ends`` as there.
    """
    n = r.shape[0]
    need2 = need * need
    m = 0
    e = 0
    for i in range(n):
        ri = r[i]
        c0, s0, c1, s1 = cos_ends[i], sin_ends[i], cos_ends[n + i], sin_ends[n + i]
        best = math.inf
        while e < pairs.shape[0] and pairs[e] == i:
            x = qx[e]
            y = qy[e]
            dist = np.hypot(x, y)
            g = _remainder(sign[i] * (angle[e] - b0[i]), _TAU)
            if g <= sweep[i]:
                closest = dist
            else:
                closest = fmax(x * c0 + y * s0, x * c1 + y * s1)
            best = fmin(best, ri * ri + dist * dist - 2.0 * ri * closest)
            if abs(dist - ri) < need:
                rows[m] = i
                kappa[m] = fmin(
                    fmax((ri * ri + dist * dist - need2) / fmax(2.0 * ri * dist, 1e-300), -1.0),
                    1.0,
                )
                gamma[m] = g
                m += 1
            e += 1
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
