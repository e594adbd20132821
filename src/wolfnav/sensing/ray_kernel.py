"""The ray caster's obstacle kernels as compiled loops (see :mod:`wolfnav._jit`).

:func:`segments_inverse_loops` and :func:`circles_inverse_loops` are
:func:`wolfnav.sensing.lidar._segments_inverse` and ``_circles_inverse`` operation for
operation, their matrix products included: NumPy hands those to BLAS, which on CPUs with
FMA computes each entry as a chain of fused multiply-adds, and the loops compute the same
chain (:func:`wolfnav._jit.fma`). :data:`SEGMENTS_INVERSE` and :data:`CIRCLES_INVERSE`
are them compiled, or ``None`` without Numba or where :func:`wolfnav._jit.blas_is_fma_chain`
finds that this machine's BLAS rounds otherwise. A product with a single row or column is
a matrix-vector product, which BLAS sums another way: those cases (one segment or one
circle in play, one beam), and the rare segments whose line passes through the sensor, are
left to the NumPy code (the kernels return False).
"""

from __future__ import annotations

import math

import numpy as np

from wolfnav._jit import blas_is_fma_chain, fma, fmax, fmin, gated, kernel

# Where the products were checked against OpenBLAS here (every layout, random operands):
# up to 4096 segments and beams; up to 64 circles (with 196 and more circles, OpenBLAS's
# product of the transposed centres rounds some entries otherwise).
MAX_SEGMENTS = 4096
MAX_BEAMS = 4096
MAX_CIRCLES = 64


def segments_inverse_loops(
    seg: np.ndarray,
    o: np.ndarray,
    smap: np.ndarray,
    dirs: np.ndarray,
    max_range: float,
    tol: float,
    cull: bool,
    x: np.ndarray,
    inv_t: np.ndarray,
) -> bool:
    """The largest inverse range per beam over the segments ``seg`` (k, 4), into ``inv_t``;
    ``smap`` is the (6, 4) segment map, ``dirs`` (2, b) the beam directions, ``x`` (6, k)
    scratch. False (nothing written to ``inv_t``) when the NumPy code must answer: a
    segment's line passes within ``tol`` of the origin, fewer than two segments or beams are
    left, or more than :data:`MAX_SEGMENTS` segments or :data:`MAX_BEAMS` beams."""
    k = seg.shape[0]
    nb = dirs.shape[1]
    if k > MAX_SEGMENTS or nb > MAX_BEAMS:
        return False
    keep = np.empty(k, dtype=np.bool_)
    kept = 0
    rel = np.empty(4)
    for j in range(k):
        for a in range(2):
            for c in range(2):
                rel[2 * a + c] = seg[j, 2 * a + c] - o[c]
        for r in range(6):
            acc = 0.0
            for t in range(4):
                acc = fma(smap[r, t], rel[t], acc)
            x[r, j] = acc
        w = rel[0] * x[0, j] + rel[1] * x[1, j]
        length = np.hypot(x[0, j], x[1, j])
        if not abs(w) > tol * length:
            return False
        ok = True
        if cull:
            ok = np.hypot(rel[0] + rel[2], rel[1] + rel[3]) <= length + 2.0 * max_range
        keep[j] = ok
        if ok:
            kept += 1
            for r in range(6):
                x[r, j] = x[r, j] / w
    if kept < 2 or nb < 2:
        return False
    # Segment by segment, every beam in an inner loop (which the compiler vectorises): each
    # beam's maximum still runs over the segments in order.
    first = True
    for j in range(k):
        if not keep[j]:
            continue
        x0, x1, x2, x3, x4, x5 = x[0, j], x[1, j], x[2, j], x[3, j], x[4, j], x[5, j]
        for b in range(nb):
            dx = dirs[0, b]
            dy = dirs[1, b]
            low = fma(x1, dy, fma(x0, dx, 0.0))
            low = fmin(low, fma(x3, dy, fma(x2, dx, 0.0)))
            low = fmin(low, fma(x5, dy, fma(x4, dx, 0.0)))
            inv_t[b] = low if first else fmax(inv_t[b], low)
        first = False
    return True


def circles_inverse_loops(
    rel: np.ndarray, kappa: np.ndarray, cmap: np.ndarray, dirs3: np.ndarray, out: np.ndarray
) -> bool:
    """The largest inverse range per beam over the circles, into ``out``: ``rel`` (3, m)
    the centres relative to the origin and the radii, ``kappa`` (m,) their ``|c|² − r²``
    (all positive), ``cmap`` the (15, 3) circle map, ``dirs3`` (3, b) the directions with a
    row of ones. False (nothing written) with fewer than two circles or beams, or more than
    :data:`MAX_CIRCLES` circles or :data:`MAX_BEAMS` beams."""
    m = rel.shape[1]
    nb = dirs3.shape[1]
    if m < 2 or nb < 2 or m > MAX_CIRCLES or nb > MAX_BEAMS:
        return False
    coef = np.empty((15, m))
    for r in range(15):
        for j in range(m):
            acc = fma(cmap[r, 0], rel[0, j], 0.0)
            acc = fma(cmap[r, 1], rel[1, j], acc)
            coef[r, j] = fma(cmap[r, 2], rel[2, j], acc) / kappa[j]
    form = np.empty(5)
    for b in range(nb):
        best = 0.0
        for j in range(m):
            for f in range(5):
                acc = fma(coef[3 * f, j], dirs3[0, b], 0.0)
                acc = fma(coef[3 * f + 1, j], dirs3[1, b], acc)
                form[f] = fma(coef[3 * f + 2, j], dirs3[2, b], acc)
            low = math.sqrt(fmax(form[1] * form[2], 0.0)) + form[0]
            low = low * (1.0 if form[3] * form[4] >= 0.0 else 0.0)
            best = low if j == 0 else fmax(best, low)
        out[b] = best
    return True


# SEGMENTS_INVERSE and CIRCLES_INVERSE are made at their first access (the probe runs then).
__getattr__ = gated(
    globals(),
    {
        "SEGMENTS_INVERSE": lambda: kernel(segments_inverse_loops) if blas_is_fma_chain() else None,
        "CIRCLES_INVERSE": lambda: kernel(circles_inverse_loops) if blas_is_fma_chain() else None,
    },
)
