"""The swarm planner's optimiser iterations on eq (5) as compiled loops (see :mod:`wolfnav._jit`).

:func:`gwo_eq5_loops` is the iteration loop of :meth:`wolfnav.optim.gwo.GWO._minimize`
(compiled branch) with the planner's fused eq (5) cost inlined: the ``(r1 − ½)·D`` slabs,
the leader combination (the ``(3, 6) @ (6, n·d)`` product, as BLAS's FMA chains compute it),
the clip to the box, the pack's costs and the leader merge, operation for operation.
:func:`pso_eq5_loops`, :func:`apso_eq5_loops` and :func:`wdo_eq5_loops` are the loops of
:meth:`wolfnav.optim.pso.PSO._minimize`, ``APSO._minimize`` and
:meth:`wolfnav.optim.wdo.WDO._minimize` the same way (APSO's evolutionary factor with
NumPy's pairwise row sums, its fuzzy state and Box–Muller draw in the C library's
``exp``/``log``/``cos``, as Python's ``math`` calls them). The pieces are
:mod:`wolfnav.optim.gwo_kernel`'s, :mod:`wolfnav.optim.pso_kernel`'s and
:func:`wolfnav.planners.cost_kernel.eq5_fused_loops`, so each loop gives its optimiser's
answer bit for bit; they are used only where the fused cost is (its checks of this machine's
NumPy and BLAS passed). One call replaces the optimiser's fifty to a hundred NumPy and
kernel calls per control step. The ``*_run_loops`` are each optimiser's whole run around
its loop (the start too: the initial pack, its costs and bests, the schedules), for a run
drawn in one block. :data:`GWO_EQ5`, :data:`PSO_EQ5`, :data:`APSO_EQ5`, :data:`WDO_EQ5`
and their ``*_RUN`` are them compiled, or ``None`` without Numba.
"""

from __future__ import annotations

import math

import numpy as np

from wolfnav._jit import chain_product_loops, fmax, fmin, helper, kernel, py_max, py_min
from wolfnav.optim.gwo_kernel import (
    CLIP,
    MERGE_LEADERS,
    PACK_MOVES,
    TOP3,
    clip_loops,
    merge_leaders_loops,
    pack_moves_loops,
    top3_loops,
)
from wolfnav.optim.pso import EXPLORATION, adapt_accelerations, apso_inertia, state_memberships
from wolfnav.optim.pso_kernel import (
    PERSONAL_BEST,
    SWARM_MOVE,
    WIND_MOVE,
    personal_best_loops,
    swarm_move_loops,
    wind_move_loops,
)
from wolfnav.planners.cost_kernel import eq5_fused_loops

_FUSED = kernel(eq5_fused_loops)
_PRODUCT = kernel(chain_product_loops)
# What the loop calls: compiled when it is, plain Python in the tests' loops.
_moves = PACK_MOVES if PACK_MOVES is not None else pack_moves_loops
_clip = CLIP if CLIP is not None else clip_loops
_merge = MERGE_LEADERS if MERGE_LEADERS is not None else merge_leaders_loops
_fused = _FUSED if _FUSED is not None else eq5_fused_loops
_product = _PRODUCT if _PRODUCT is not None else chain_product_loops
_swarm_move = SWARM_MOVE if SWARM_MOVE is not None else swarm_move_loops
_personal_best = PERSONAL_BEST if PERSONAL_BEST is not None else personal_best_loops
_wind_move = WIND_MOVE if WIND_MOVE is not None else wind_move_loops


def _costs(X: np.ndarray, cost_args: tuple, out: np.ndarray) -> None:
    """The pack's eq (5) costs into ``out``, NaN and -inf as +inf (``optim.base.evaluate``)."""
    _fused(X, *cost_args, out)
    for i in range(out.shape[0]):
        if not out[i] > -np.inf:
            out[i] = np.inf


_costs = helper(_costs)


def gwo_eq5_loops(
    H: np.ndarray,
    C: np.ndarray,
    W: np.ndarray,
    B: np.ndarray,
    XX: np.ndarray,
    LO: np.ndarray,
    HI: np.ndarray,
    Q: np.ndarray,
    cb: np.ndarray,
    top3: np.ndarray,
    hist: np.ndarray,
    best: float,
    cost_args: tuple,
    out: np.ndarray,
) -> float:
    """Run the ``H.shape[0]`` GWO updates of one block on GWO's working arrays and return
    the best cost; ``hist[t]`` gets the best cost after update ``t``.

    ``H``, ``C`` (m, 3, n, d) are the block's ``r1 − ½`` and ``2·r2``, ``W`` (m, 3, 6) its
    combination weights; ``B``, ``XX``, ``LO``, ``HI``, ``Q``, ``cb``, ``top3`` are
    :meth:`~wolfnav.optim.gwo.GWO._minimize`'s (the pack is ``XX[0]``). ``cost_args`` are
    :func:`~wolfnav.planners.cost_kernel.eq5_fused_loops`' arguments between the pack and
    ``out``, the pack's costs.
    """
    nd = XX.shape[1] * XX.shape[2]
    LL = B[:3]
    tmp = B[3:]
    B2 = B.reshape(6, nd)
    XX2 = XX.reshape(3, nd)
    X = XX[0]
    for j in range(H.shape[0]):
        _moves(C[j], LL, XX, H[j], tmp)
        _product(W[j], B2, XX2)
        _clip(XX, LO, HI)
        _fused(X, *cost_args, out)
        if _merge(cb, out, Q, LL, top3):
            best = cb[0]
        hist[j] = best
    return best


GWO_EQ5 = kernel(gwo_eq5_loops)
_gwo_eq5 = GWO_EQ5 if GWO_EQ5 is not None else gwo_eq5_loops
_top3 = TOP3 if TOP3 is not None else top3_loops


def _initial_pack(
    u: np.ndarray, lo: np.ndarray, hi: np.ndarray, x0: np.ndarray, X: np.ndarray, box: tuple
) -> None:
    """``optim.base.initial_population`` into ``X`` (n, d): ``lo + (hi − lo)·u`` (as
    ``rng.uniform(lo, hi)``), ``x0``'s rows first; and ``box`` = (LO, HI) filled with the
    bounds, row by row."""
    LO, HI = box
    n, d = X.shape
    for i in range(n):
        for j in range(d):
            X[i, j] = x0[i, j] if i < x0.shape[0] else lo[j] + (hi[j] - lo[j]) * u[i * d + j]
            LO[i, j] = lo[j]
            HI[i, j] = hi[j]


_initial_pack = helper(_initial_pack)


def _first_min(c: np.ndarray) -> int:
    """``int(c.argmin())`` of costs without NaN: the first smallest."""
    b = 0
    for i in range(c.shape[0]):
        if c[i] < c[b]:
            b = i
    return b


_first_min = helper(_first_min)


def gwo_eq5_run_loops(
    u0: np.ndarray,
    R: np.ndarray,
    lo: np.ndarray,
    hi: np.ndarray,
    x0: np.ndarray,
    W: np.ndarray,
    cost_args: tuple,
    out: np.ndarray,
) -> tuple[np.ndarray, float, np.ndarray]:
    """A whole :meth:`wolfnav.optim.gwo.GWO._minimize` run drawn in one block, from its
    initial uniforms ``u0`` (n·d) and the block ``R`` (``r1`` then ``r2``, 6·n·d·T): the
    initial pack (``x0``'s rows first, (0, d) for none), its costs and leaders, then
    :func:`gwo_eq5_loops`. Returns the best position, its cost and the history, as the
    optimiser's own code computes them."""
    n = out.shape[0]
    d = lo.shape[0]
    nd = n * d
    T = W.shape[0]
    per_iter = 3 * nd
    H = R[: per_iter * T].reshape(T, 3, n, d)
    C = R[per_iter * T : 2 * per_iter * T].reshape(T, 3, n, d)
    for t in range(T):
        for k in range(3):
            for i in range(n):
                for j in range(d):
                    H[t, k, i, j] -= 0.5  # A = 2a·(r1 − ½), eq (9)
                    C[t, k, i, j] += C[t, k, i, j]  # C = 2·r2, eq (10)
    Z = np.empty(3 * d + 3 * nd)
    Q = Z[: 3 * d + nd].reshape(n + 3, d)
    XX = Z[3 * d :].reshape(3, n, d)
    B = np.empty((6, n, d))
    LO = np.empty((3, n, d))
    HI = np.empty((3, n, d))
    X = XX[0]
    _initial_pack(u0, lo, hi, x0, X, (LO[0], HI[0]))
    for k in range(1, 3):
        XX[k] = X
        LO[k] = LO[0]
        HI[k] = HI[0]
    _fused(X, *cost_args, out)
    top3 = np.empty(3, dtype=np.intp)
    _top3(out, top3)
    if not (out[top3[0]] > -np.inf and out[top3[2]] == out[top3[2]]):
        for i in range(n):
            if not out[i] > -np.inf:
                out[i] = np.inf
        _top3(out, top3)
    cb = np.empty(n + 3)
    for k in range(3):
        cb[k] = out[top3[k]]
        for j in range(d):
            Q[k, j] = X[top3[k], j]
            for i in range(n):
                B[k, i, j] = X[top3[k], j]
    hist = np.empty(T)
    best = _gwo_eq5(H, C, W, B, XX, LO, HI, Q, cb, top3, hist, cb[0], cost_args, out)
    return Q[0].copy(), best, hist


GWO_EQ5_RUN = kernel(gwo_eq5_run_loops)


def pso_eq5_loops(
    R: np.ndarray,
    w: np.ndarray,
    X: np.ndarray,
    V: np.ndarray,
    P: np.ndarray,
    GG: np.ndarray,
    G: np.ndarray,
    pc: np.ndarray,
    VMIN: np.ndarray,
    VMAX: np.ndarray,
    LO: np.ndarray,
    HI: np.ndarray,
    hist: np.ndarray,
    gf: float,
    cost_args: tuple,
    out: np.ndarray,
) -> float:
    """Run the ``R.shape[0]`` PSO updates of one block (``R[t]`` the scaled ``c1·r1`` and
    ``c2·r2``, ``w[t]`` the inertia) on PSO's arrays and return the global best cost;
    ``G`` gets the global best position, ``hist[t]`` the best cost after update ``t``."""
    for t in range(R.shape[0]):
        _swarm_move(X, V, P, GG, R[t, 0], R[t, 1], 1.0, 1.0, w[t], VMIN, VMAX, LO, HI)
        _costs(X, cost_args, out)
        g = _personal_best(out, pc, P, X)
        if pc[g] < gf:
            gf = pc[g]
            for j in range(G.shape[0]):
                G[j] = P[g, j]
            for i in range(GG.shape[0]):
                for j in range(G.shape[0]):
                    GG[i, j] = G[j]
        hist[t] = gf
    return gf


PSO_EQ5 = kernel(pso_eq5_loops)
_pso_eq5 = PSO_EQ5 if PSO_EQ5 is not None else pso_eq5_loops


def _swarm_start(
    u: np.ndarray,
    lo: np.ndarray,
    hi: np.ndarray,
    x0: np.ndarray,
    v_max: float,
    cost_args: tuple,
    arrays: tuple,
) -> int:
    """PSO's and APSO's start (``wolfnav.optim.pso._start``) into ``arrays`` = (X, V, P, GG,
    G, c, LO, HI, VMAX, VMIN): the pack from the uniforms ``u`` (``x0``'s rows first), the
    velocities, the costs ``c``, the personal and global bests; returns the best's index."""
    X, V, P, GG, G, c, LO, HI, VMAX, VMIN = arrays
    n, d = X.shape
    nd = n * d
    _initial_pack(u, lo, hi, x0, X, (LO, HI))
    for i in range(n):
        for j in range(d):
            vmax = v_max * (hi[j] - lo[j])
            V[i, j] = (2.0 * u[nd + i * d + j] - 1.0) * vmax
            VMAX[i, j] = vmax
            VMIN[i, j] = -vmax
            P[i, j] = X[i, j]
    _costs(X, cost_args, c)
    g = _first_min(c)
    for j in range(d):
        G[j] = P[g, j]
        for i in range(n):
            GG[i, j] = P[g, j]
    return g


_swarm_start = helper(_swarm_start)


def _swarm_arrays(n: int, d: int) -> tuple:
    """The arrays of :func:`_swarm_start` for a pack of ``n`` in ``d`` dimensions."""
    return (
        np.empty((n, d)),
        np.empty((n, d)),
        np.empty((n, d)),
        np.empty((n, d)),
        np.empty(d),
        np.empty(n),
        np.empty((n, d)),
        np.empty((n, d)),
        np.empty((n, d)),
        np.empty((n, d)),
    )


_swarm_arrays = helper(_swarm_arrays)


def pso_eq5_run_loops(
    u: np.ndarray,
    R: np.ndarray,
    lo: np.ndarray,
    hi: np.ndarray,
    x0: np.ndarray,
    rates: tuple,
    cost_args: tuple,
    out: np.ndarray,
) -> tuple[np.ndarray, float, np.ndarray]:
    """A whole :meth:`wolfnav.optim.pso.PSO._minimize` run drawn in one block: ``u`` the
    initial uniforms, ``R`` the block, ``rates`` = (w_start, w_end, c1, c2, v_max); the
    start, the inertia schedule and scaled ``c1·r1``, ``c2·r2``, then
    :func:`pso_eq5_loops`. Returns the best position, its cost and the history."""
    w_start, w_end, c1, c2, v_max = rates
    n = out.shape[0]
    d = lo.shape[0]
    T = R.shape[0] // (2 * n * d)
    arrays = _swarm_arrays(n, d)
    X, V, P, GG, G, c, LO, HI, VMAX, VMIN = arrays
    g = _swarm_start(u, lo, hi, x0, v_max, cost_args, arrays)
    R4 = R.reshape(T, 2, n, d)
    for t in range(T):
        for i in range(n):
            for j in range(d):
                R4[t, 0, i, j] *= c1
                R4[t, 1, i, j] *= c2
    denom = max(T - 1, 1)
    w = np.empty(T)
    for t in range(T):
        w[t] = w_start + (w_end - w_start) * (t / denom)
    hist = np.empty(T)
    gf = _pso_eq5(R4, w, X, V, P, GG, G, c, VMIN, VMAX, LO, HI, hist, c[g], cost_args, out)
    return G, gf, hist


PSO_EQ5_RUN = kernel(pso_eq5_run_loops)


def wdo_eq5_loops(
    perms: np.ndarray,
    U: np.ndarray,
    V: np.ndarray,
    UB: np.ndarray,
    p: np.ndarray,
    coefficients: tuple,
    half: np.ndarray,
    mid: np.ndarray,
    LO: np.ndarray,
    HI: np.ndarray,
    xb: np.ndarray,
    hist: np.ndarray,
    fb: float,
    cost_args: tuple,
    X: np.ndarray,
) -> float:
    """Run the ``perms.shape[0]`` WDO updates of one block on WDO's arrays (``p`` the
    pressures, overwritten; ``coefficients`` = (K_pull, K_cor, keep, g, vm)) and return
    the best pressure; ``xb`` gets the best position, ``hist[t]`` the best pressure after
    update ``t``. ``X`` is scratch for the new positions."""
    K_pull, K_cor, keep, g, vm = coefficients
    out = np.empty(p.shape[0])
    for t in range(perms.shape[0]):
        _wind_move(U, V, UB, p, perms[t], K_pull, K_cor, keep, g, vm, half, mid, LO, HI, X)
        _costs(X, cost_args, out)
        b = 0
        for i in range(out.shape[0]):
            p[i] = out[i]
            if out[i] < out[b]:
                b = i
        if p[b] < fb:
            fb = p[b]
            for i in range(UB.shape[0]):
                for j in range(UB.shape[1]):
                    UB[i, j] = U[b, j]
            for j in range(xb.shape[0]):
                xb[j] = X[b, j]
        hist[t] = fb
    return fb


WDO_EQ5 = kernel(wdo_eq5_loops)
_wdo_eq5 = WDO_EQ5 if WDO_EQ5 is not None else wdo_eq5_loops


def wdo_eq5_run_loops(
    u: np.ndarray,
    R: np.ndarray,
    lo: np.ndarray,
    hi: np.ndarray,
    x0: np.ndarray,
    rates: tuple,
    cost_args: tuple,
    out: np.ndarray,
) -> tuple[np.ndarray, float, np.ndarray]:
    """A whole :meth:`wolfnav.optim.wdo.WDO._minimize` run drawn in one block, in one or
    two dimensions: ``u`` the initial uniforms, ``R`` the block (the dimension orders are
    its argsort per agent, ties, of probability 2**-53, kept in order), ``rates`` = (rt, c,
    alpha, g, max_v); the start, then :func:`wdo_eq5_loops`. Returns the best position, its
    cost and the history."""
    rt, c, alpha, g, vm = rates
    n = out.shape[0]
    d = lo.shape[0]
    nd = n * d
    T = R.shape[0] // nd
    X = np.empty((n, d))
    U = np.empty((n, d))
    V = np.empty((n, d))
    half = np.empty((n, d))
    mid = np.empty((n, d))
    LO = np.empty((n, d))
    HI = np.empty((n, d))
    _initial_pack(u, lo, hi, x0, X, (LO, HI))
    for i in range(n):
        for j in range(d):
            half[i, j] = 0.5 * (hi[j] - lo[j])
            mid[i, j] = lo[j] + half[i, j]
            U[i, j] = fmin(fmax((X[i, j] - mid[i, j]) / half[i, j], -1.0), 1.0)
            V[i, j] = (2.0 * u[nd + i * d + j] - 1.0) * vm
    p = np.empty(n)
    _costs(X, cost_args, p)
    b = _first_min(p)
    UB = np.empty((n, d))
    xb = np.empty(d)
    for j in range(d):
        xb[j] = X[b, j]
        for i in range(n):
            UB[i, j] = U[b, j]
    K_pull = np.empty(n)
    K_cor = np.empty(n)
    for i in range(n):
        r = i + 1.0
        K_pull[i] = abs(1.0 - 1.0 / r) * rt
        K_cor[i] = c / r
    R3 = R.reshape(T, n, d)
    perms = np.zeros((T, n, d), dtype=np.intp)
    if d == 2:
        for t in range(T):
            for i in range(n):
                swap = R3[t, i, 1] < R3[t, i, 0]
                perms[t, i, 0] = 1 if swap else 0
                perms[t, i, 1] = 0 if swap else 1
    hist = np.empty(T)
    coefficients = (K_pull, K_cor, 1.0 - alpha, g, vm)
    fb = _wdo_eq5(perms, U, V, UB, p, coefficients, half, mid, LO, HI, xb, hist, p[b], cost_args, X)
    return xb, fb, hist


WDO_EQ5_RUN = kernel(wdo_eq5_run_loops)


# The largest pack :func:`apso_eq5_loops` takes: its row sums are one block of NumPy's
# pairwise summation (longer rows split into blocks, which the loop does not do).
APSO_MAX_PACK = 128


def _pairwise_sum(a: np.ndarray, n: int) -> float:
    """NumPy's pairwise sum of ``a[:n]`` for ``n <= 128`` (one block: 8 partial sums), as
    a reduction along a contiguous axis computes it. (Longer rows split into blocks; the
    loops take packs of at most 128, and stay free of recursion, which Numba's cache does
    not take.)"""
    if n < 8:
        res = 0.0
        for i in range(n):
            res += a[i]
        return res
    r0, r1, r2, r3, r4, r5, r6, r7 = a[0], a[1], a[2], a[3], a[4], a[5], a[6], a[7]
    i = 8
    while i < n - n % 8:
        r0 += a[i]
        r1 += a[i + 1]
        r2 += a[i + 2]
        r3 += a[i + 3]
        r4 += a[i + 4]
        r5 += a[i + 5]
        r6 += a[i + 6]
        r7 += a[i + 7]
        i += 8
    res = ((r0 + r1) + (r2 + r3)) + ((r4 + r5) + (r6 + r7))
    while i < n:
        res += a[i]
        i += 1
    return res


_pairwise_sum = helper(_pairwise_sum)


def _evolutionary_factor(X: np.ndarray, g: int) -> float:
    """:func:`wolfnav.optim.pso.evolutionary_factor` of a pack of one or two dimensions and
    at most 128 agents."""
    n = X.shape[0]
    row = np.empty(n)
    dm = np.empty(n)
    for i in range(n):
        for j in range(n):
            if X.shape[1] == 1:
                row[j] = abs(X[i, 0] - X[j, 0])
            else:
                dx = X[i, 0] - X[j, 0]
                dy = X[i, 1] - X[j, 1]
                row[j] = math.sqrt(dx * dx + dy * dy)
        dm[i] = 0.0 + _pairwise_sum(row, n)
    lo = dm[0]
    hi = dm[0]
    for i in range(1, n):
        lo = py_min(lo, dm[i])
        hi = py_max(hi, dm[i])
    span = hi - lo
    if not span > 0.0:
        return 0.0
    return py_min(py_max((dm[g] - lo) / span, 0.0), 1.0)


_evolutionary_factor = helper(_evolutionary_factor, inline=False)


def _classify(f: float, previous: int) -> int:
    """:func:`wolfnav.optim.pso.classify_state`: the one state, else the previous one if it
    is a candidate, else the larger membership (ties: the lower state)."""
    mu = _memberships(f)
    count = 0
    only = previous
    for s in range(4):
        if mu[s] > 0.0:
            count += 1
            only = s + 1
    if count == 1:
        return only
    if count == 0 or mu[previous - 1] > 0.0:
        return previous
    best = 0
    for s in range(1, 4):
        if mu[s] > mu[best]:
            best = s
    return best + 1


_memberships = helper(state_memberships)
_inertia = helper(apso_inertia)
_accelerations = helper(adapt_accelerations)
_classify = helper(_classify)


def apso_eq5_loops(
    R: np.ndarray,
    R1: np.ndarray,
    R2: np.ndarray,
    sigma: np.ndarray,
    rates: tuple,
    box: tuple,
    swarm: tuple,
    hist: np.ndarray,
    carried: tuple,
    cost_args: tuple,
) -> tuple:
    """Run the ``R.shape[0]`` APSO updates of one block and return the carried state
    ``(gf, g, state, c1, c2)``; ``hist[t]`` gets the best cost after update ``t``.

    ``R`` (m, per update) holds the block's uniforms, ``R1``, ``R2`` their ``r1``, ``r2``
    slabs (m, n, d), ``sigma`` the elitist-learning widths; ``rates`` = (delta_min, its
    span), ``box`` = (lower, upper, their span) per dimension; ``swarm`` = (X, V, P, GG, G,
    pc, c, VMIN, VMAX, LO, HI), APSO's arrays (``c`` the last costs, overwritten)."""
    dlo, dspan = rates
    los, his, span = box
    X, V, P, GG, G, pc, c, VMIN, VMAX, LO, HI = swarm
    gf, g, state, c1, c2 = carried
    n, d = X.shape
    nd = n * d
    for t in range(R.shape[0]):
        u_d1, u_d2, u_k = R[t, 2 * nd], R[t, 2 * nd + 1], R[t, 2 * nd + 2]
        u_b1, u_b2 = R[t, 2 * nd + 3], R[t, 2 * nd + 4]
        fe = _evolutionary_factor(X, g)
        state = _classify(fe, state)
        w = _inertia(fe)
        c1, c2 = _accelerations(state, c1, c2, dlo + dspan * u_d1, dlo + dspan * u_d2)
        _swarm_move(X, V, P, GG, R1[t], R2[t], c1, c2, w, VMIN, VMAX, LO, HI)
        if state == 3:  # elitist learning, in the worst particle's slot
            k = min(int(u_k * d), d - 1)
            z = math.sqrt(-2.0 * math.log(1.0 - u_b1)) * math.cos(2.0 * math.pi * u_b2)
            worst = 0
            for i in range(n):
                if c[i] > c[worst]:
                    worst = i
            for j in range(d):
                X[worst, j] = G[j]
            xk = G[k] + span[k] * sigma[t] * z
            X[worst, k] = py_min(py_max(xk, los[k]), his[k])
        _costs(X, cost_args, c)
        g = _personal_best(c, pc, P, X)
        if pc[g] < gf:
            gf = pc[g]
            for j in range(d):
                G[j] = P[g, j]
            for i in range(n):
                for j in range(d):
                    GG[i, j] = G[j]
        hist[t] = gf
    return gf, g, state, c1, c2


APSO_EQ5 = kernel(apso_eq5_loops)
_apso_eq5 = APSO_EQ5 if APSO_EQ5 is not None else apso_eq5_loops


def apso_eq5_run_loops(
    u: np.ndarray,
    R: np.ndarray,
    R1: np.ndarray,
    R2: np.ndarray,
    lo: np.ndarray,
    hi: np.ndarray,
    x0: np.ndarray,
    rates: tuple,
    cost_args: tuple,
) -> tuple[np.ndarray, float, np.ndarray]:
    """A whole :meth:`wolfnav.optim.pso.APSO._minimize` run drawn in one block: ``u`` the
    initial uniforms, ``R`` (T, per update) the block and ``R1``, ``R2`` its slabs,
    ``rates`` = (c_start, delta_min, delta_max, sigma_max, sigma_min, v_max); the start and
    the elitist-learning widths, then :func:`apso_eq5_loops` from the exploration state.
    Returns the best position, its cost and the history."""
    c_start, delta_min, delta_max, sigma_max, sigma_min, v_max = rates
    n, d = R1.shape[1], R1.shape[2]
    T = R.shape[0]
    arrays = _swarm_arrays(n, d)
    X, V, P, GG, G, pc, LO, HI, VMAX, VMIN = arrays
    g = _swarm_start(u, lo, hi, x0, v_max, cost_args, arrays)
    c = pc.copy()
    span = np.empty(d)
    for j in range(d):
        span[j] = hi[j] - lo[j]
    sigma = np.empty(T)
    for t in range(T):
        sigma[t] = sigma_max - (sigma_max - sigma_min) * (t / T)
    hist = np.empty(T)
    swarm = (X, V, P, GG, G, pc, c, VMIN, VMAX, LO, HI)
    carried = (pc[g], g, EXPLORATION, c_start, c_start)
    rate = (delta_min, delta_max - delta_min)
    done = _apso_eq5(R, R1, R2, sigma, rate, (lo, hi, span), swarm, hist, carried, cost_args)
    return G, done[0], hist


APSO_EQ5_RUN = kernel(apso_eq5_run_loops)
