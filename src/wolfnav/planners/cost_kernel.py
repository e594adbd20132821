"""Eq (5) over the pack as one compiled loop (see :mod:`wolfnav._jit`).

:func:`eq5_loops` is the arithmetic of the NumPy closure built by
:meth:`wolfnav.planners.swarm.SwarmPlanner._cost_function`, operation for operation and in
the same order, for one candidate at a time; only its minima over the points run in four
interleaved lanes that meet at the end, which is the same minimum (a minimum does not depend
on the order, and none of these values is -0, where ``minimum`` would). :data:`EQ5` is it
compiled, or ``None`` without Numba. It takes the pack's headings (``cos``, ``sin``) and
their products with the points (``matmul``) from NumPy. :data:`EQ5_FUSED` computes those
too, where this machine's NumPy is checked to compute them as the loops do (``cos``/``sin``
as the C library's, the products as BLAS's FMA chains:
:func:`wolfnav._jit.blas_is_fma_chain`), else it is ``None``. :data:`EQ5_POINTS` is
:func:`eq5_points_loops` compiled, where ``einsum`` is checked to sum as it does, else
``None``.
"""

from __future__ import annotations

import math

import numpy as np

from wolfnav._jit import (
    blas_is_fma_chain,
    fma,
    fmax,
    fmin,
    gated,
    helper,
    kernel,
    trig,
    trig_matches_numpy,
)


def _static_terms(
    projection: float, r2: float, scaled: bool, sign: float, span: float
) -> tuple[float, float]:
    """A static point's squared distance from the swept segment (``t`` clipped to it) and
    from the segment's far end, ``|r|^2 - t (2 r.u - t)`` at ``t`` and at ``t = span``."""
    p = projection * sign if scaled else projection
    t = fmin(fmax(p, 0.0), span)
    twice = p * 2.0
    return r2 - (twice - t) * t, r2 - (twice - span) * span


_static_terms = helper(_static_terms)


def _moving_term(projection: float, m2: float, frac: float, reach: float) -> float:
    """A moving point's squared distance from the robot at its fraction of the move."""
    f = frac * reach
    return m2 - f * (2.0 * projection - f)


_moving_term = helper(_moving_term)


def eq5_loops(
    x: np.ndarray,
    dirs: np.ndarray,
    proj: np.ndarray,
    r2: np.ndarray,
    mproj: np.ndarray,
    m2: np.ndarray,
    frac: np.ndarray,
    prm: np.ndarray,
    out: np.ndarray,
) -> None:
    """Write the eq (5) cost of each row of ``x`` (heading, optional speed factor) to ``out``.

    ``dirs`` holds ``(cos phi, sin phi)``, ``proj`` (pack x static points) and ``mproj``
    (pack x predicted moving points) the dot products of ``dirs`` with the points relative
    to the robot, ``r2`` and ``m2`` those points' squared distances, ``frac`` the fraction
    of the move at each prediction; no static (moving) points: ``r2`` (``m2``) empty.
    ``prm`` holds the step's constants: look-ahead, carrot offset ``(wx, wy)`` from the
    robot, carrot cost-to-go, heading, ``alpha1..3``, radius, clearance floor, infeasibility
    penalty, and the squared static and moving clearance limits.
    """
    lookahead, wx, wy, carrot_cost, heading = prm[0], prm[1], prm[2], prm[3], prm[4]
    a1, a2, a3, radius, floor, penalty = prm[5], prm[6], prm[7], prm[8], prm[9], prm[10]
    static_limit2, moving_limit2 = prm[11], prm[12]
    scaled = x.shape[1] > 1
    n_static = r2.shape[0]
    n_moving = m2.shape[0]
    for i in range(x.shape[0]):
        phi = x[i, 0]
        reach = lookahead * x[i, 1] if scaled else lookahead
        total = a1 * (np.hypot(dirs[i, 0] * reach - wx, dirs[i, 1] * reach - wy) + carrot_cost)
        total += a3 * abs(phi - heading)
        clear2 = math.inf
        violation = 0.0
        if n_static:
            if scaled:
                sign = 1.0 if reach > 0.0 else (-1.0 if reach < 0.0 else reach * 0.0)
                span = abs(reach)
            else:
                sign, span = 1.0, lookahead
            # The minima run in four lanes (points j, j+1, j+2, j+3), which the CPU overlaps,
            # then meet: the same minimum, as no value is -0 (r2 is a sum of squares).
            s0 = s1 = s2 = s3 = c0 = c1 = c2 = c3 = math.inf
            n4 = n_static - n_static % 4
            for j in range(0, n4, 4):
                a, b = _static_terms(proj[i, j], r2[j], scaled, sign, span)
                s0, c0 = fmin(s0, a), fmin(c0, b)
                a, b = _static_terms(proj[i, j + 1], r2[j + 1], scaled, sign, span)
                s1, c1 = fmin(s1, a), fmin(c1, b)
                a, b = _static_terms(proj[i, j + 2], r2[j + 2], scaled, sign, span)
                s2, c2 = fmin(s2, a), fmin(c2, b)
                a, b = _static_terms(proj[i, j + 3], r2[j + 3], scaled, sign, span)
                s3, c3 = fmin(s3, a), fmin(c3, b)
            for j in range(n4, n_static):
                a, b = _static_terms(proj[i, j], r2[j], scaled, sign, span)
                s0, c0 = fmin(s0, a), fmin(c0, b)
            seg2 = fmin(fmin(s0, s1), fmin(s2, s3))
            clear2 = fmin(fmin(c0, c1), fmin(c2, c3))
            violation = fmax(static_limit2 - seg2, 0.0)
        if n_moving:
            q0 = q1 = q2 = q3 = math.inf
            n4 = n_moving - n_moving % 4
            for j in range(0, n4, 4):
                q0 = fmin(q0, _moving_term(mproj[i, j], m2[j], frac[j], reach))
                q1 = fmin(q1, _moving_term(mproj[i, j + 1], m2[j + 1], frac[j + 1], reach))
                q2 = fmin(q2, _moving_term(mproj[i, j + 2], m2[j + 2], frac[j + 2], reach))
                q3 = fmin(q3, _moving_term(mproj[i, j + 3], m2[j + 3], frac[j + 3], reach))
            for j in range(n4, n_moving):
                q0 = fmin(q0, _moving_term(mproj[i, j], m2[j], frac[j], reach))
            d2 = fmin(fmin(q0, q1), fmin(q2, q3))
            violation = violation + fmax(moving_limit2 - d2, 0.0)
            clear2 = fmin(clear2, d2)
        if n_static or n_moving:
            total += a2 / (fmax(math.sqrt(clear2), floor) - radius)
            if violation > 0:
                total = penalty + total + 100.0 * violation
        out[i] = total


EQ5 = kernel(eq5_loops)


def eq5_fused_loops(
    x: np.ndarray,
    rel_t: np.ndarray,
    r2: np.ndarray,
    mrel_t: np.ndarray,
    m2: np.ndarray,
    frac: np.ndarray,
    prm: np.ndarray,
    dirs: np.ndarray,
    proj: np.ndarray,
    mproj: np.ndarray,
    out: np.ndarray,
) -> None:
    """:func:`eq5_loops` with the headings' ``cos``/``sin`` and their products with the
    static (``rel_t``, (2, k)) and moving (``mrel_t``) points computed here, as NumPy's
    ``cos``/``sin`` and BLAS compute them (only used where both are checked to agree, and
    for products of at least two rows and two columns: BLAS's FMA chains)."""
    trig(x[:, 0], dirs)
    for i in range(x.shape[0]):
        for j in range(rel_t.shape[1]):
            proj[i, j] = fma(dirs[i, 1], rel_t[1, j], fma(dirs[i, 0], rel_t[0, j], 0.0))
        for j in range(mrel_t.shape[1]):
            mproj[i, j] = fma(dirs[i, 1], mrel_t[1, j], fma(dirs[i, 0], mrel_t[0, j], 0.0))
    eq5(x, dirs, proj, r2, mproj, m2, frac, prm, out)


def eq5_points_loops(
    static_pts: np.ndarray,
    moving_pts: np.ndarray,
    moving_vel: np.ndarray,
    px: float,
    py: float,
    taus: np.ndarray,
    horizon: float,
) -> tuple[np.ndarray, np.ndarray, float, np.ndarray, np.ndarray, np.ndarray, float]:
    """The points part of :meth:`~wolfnav.planners.swarm.SwarmPlanner._cost_function`: the
    static points relative to the robot ``(px, py)`` as ``(2, k)`` and their squared
    distances with their minimum; the moving points predicted at each of ``taus`` (stacked
    over the times) likewise, the move's fraction at each, and the smallest squared distance
    of the moving points now. Squares are ``x*x + y*y``, as NumPy's ``einsum`` sums two
    products (checked where this is used: :func:`_einsum_is_plain`)."""
    k = static_pts.shape[0]
    rel_t = np.empty((2, k))
    r2 = np.empty(k)
    r2_min = math.inf
    for i in range(k):
        x = static_pts[i, 0] - px
        y = static_pts[i, 1] - py
        rel_t[0, i] = x
        rel_t[1, i] = y
        r2[i] = x * x + y * y
        r2_min = fmin(r2_min, r2[i])
    m = moving_pts.shape[0]
    count = taus.shape[0] * m
    m_t = np.empty((2, count))
    m2 = np.empty(count)
    frac = np.empty(count)
    now_min = math.inf
    for i in range(m):
        x = moving_pts[i, 0] - px
        y = moving_pts[i, 1] - py
        now_min = fmin(now_min, x * x + y * y)
        for a in range(taus.shape[0]):
            fx = x + moving_vel[i, 0] * taus[a]
            fy = y + moving_vel[i, 1] * taus[a]
            j = a * m + i
            m_t[0, j] = fx
            m_t[1, j] = fy
            m2[j] = fx * fx + fy * fy
            frac[j] = taus[a] / horizon
    return rel_t, r2, r2_min, m_t, m2, frac, now_min


def _einsum_is_plain() -> bool:
    """Whether NumPy's ``einsum("ij,ij->i")`` of two columns is ``x*x + y*y`` here (no fused
    multiply-add), on random rows of the sizes the planner sees."""
    rng = np.random.default_rng(11)
    for n in (1, 2, 3, 5, 8, 13, 64, 300, 4096):
        rows = rng.normal(size=(n, 2)) * rng.choice((1e-3, 1.0, 40.0, 1e5), size=(n, 1))
        plain = rows[:, 0] * rows[:, 0] + rows[:, 1] * rows[:, 1]
        if not np.array_equal(np.einsum("ij,ij->i", rows, rows), plain):
            return False
    return True


# The products were checked against OpenBLAS here (every size up to these, random
# operands); beyond them the unfused kernel is used.
FUSED_MAX_PACK = 128
FUSED_MAX_POINTS = 8192

# What the fused loops call: compiled when they are, plain Python in the tests' loops.
eq5 = EQ5 if EQ5 is not None else eq5_loops
# EQ5_FUSED is made at its first access (the probes run then).
__getattr__ = gated(
    globals(),
    {
        "EQ5_FUSED": lambda: (
            kernel(eq5_fused_loops)
            if EQ5 is not None and blas_is_fma_chain() and trig_matches_numpy()
            else None
        ),
        "EQ5_POINTS": lambda: (
            kernel(eq5_points_loops) if EQ5 is not None and _einsum_is_plain() else None
        ),
    },
)
