"""The swarm planner's optimiser iterations on eq (5) as compiled loops (see :mod:`wolfnav._jit`).

:func:`gwo_eq5_loops` is the iteration loop of :meth:`wolfnav.optim.gwo.GWO._minimize`
(compiled branch) with the planner's fused eq (5) cost inlined: the ``(r1 − ½)·D`` slabs,
the leader combination (the ``(3, 6) @ (6, n·d)`` product, as BLAS's FMA chains compute it),
the clip to the box, the pack's costs and the leader merge, operation for operation.
:func:`pso_eq5_loops` and :func:`wdo_eq5_loops` are the loops of
:meth:`wolfnav.optim.pso.PSO._minimize` and :meth:`wolfnav.optim.wdo.WDO._minimize` the same
way. The pieces are :mod:`wolfnav.optim.gwo_kernel`'s, :mod:`wolfnav.optim.pso_kernel`'s and
:func:`wolfnav.planners.cost_kernel.eq5_fused_loops`, so each loop gives its optimiser's
answer bit for bit; they are used only where the fused cost is (its checks of this machine's
NumPy and BLAS passed). One call replaces the optimiser's fifty to a hundred NumPy and
kernel calls per control step. :data:`GWO_EQ5`, :data:`PSO_EQ5` and :data:`WDO_EQ5` are
them compiled, or ``None`` without Numba.
"""

from __future__ import annotations

import numpy as np

from wolfnav._jit import chain_product_loops, helper, kernel
from wolfnav.optim.gwo_kernel import (
    CLIP,
    MERGE_LEADERS,
    PACK_MOVES,
    clip_loops,
    merge_leaders_loops,
    pack_moves_loops,
)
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
