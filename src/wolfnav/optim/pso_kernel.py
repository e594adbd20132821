"""The PSO and WDO iterations' bookkeeping as compiled loops (see :mod:`wolfnav._jit`).

Pieces of :meth:`wolfnav.optim.pso.PSO._minimize`, ``APSO._minimize`` and
:meth:`wolfnav.optim.wdo.WDO._minimize`, operation for operation: the velocity and position
update with their clips (:func:`swarm_move_loops`, twelve NumPy calls), the personal-best
update with the global-best index (:func:`personal_best_loops`, four) and WDO's ranked
update (:func:`wind_move_loops`, about twenty). :data:`SWARM_MOVE`, :data:`PERSONAL_BEST`
and :data:`WIND_MOVE` are them compiled, or ``None`` without Numba.
"""

from __future__ import annotations

import numpy as np

from wolfnav._jit import fmax, fmin, kernel


def swarm_move_loops(
    X: np.ndarray,
    V: np.ndarray,
    P: np.ndarray,
    GG: np.ndarray,
    R1: np.ndarray,
    R2: np.ndarray,
    s1: float,
    s2: float,
    w: float,
    VMIN: np.ndarray,
    VMAX: np.ndarray,
    LO: np.ndarray,
    HI: np.ndarray,
) -> None:
    """In place over ``(n, d)``: ``V = clip(V·w + (P − X)·R1·s1 + (GG − X)·R2·s2)`` to
    ``[VMIN, VMAX]``, then ``X = clip(X + V)`` to ``[LO, HI]`` (products left to right)."""
    for i in range(X.shape[0]):
        for j in range(X.shape[1]):
            x = X[i, j]
            t1 = (P[i, j] - x) * R1[i, j] * s1
            t2 = (GG[i, j] - x) * R2[i, j] * s2
            v = fmin(fmax(V[i, j] * w + t1 + t2, VMIN[i, j]), VMAX[i, j])
            V[i, j] = v
            X[i, j] = fmin(fmax(x + v, LO[i, j]), HI[i, j])


def personal_best_loops(c: np.ndarray, pc: np.ndarray, P: np.ndarray, X: np.ndarray) -> int:
    """Where ``c < pc`` (no NaN in ``pc``), copy the agent's position into ``P`` and its
    cost into ``pc``; return the first index of the smallest ``pc``."""
    g = 0
    for i in range(c.shape[0]):
        if c[i] < pc[i]:
            pc[i] = c[i]
            for j in range(P.shape[1]):
                P[i, j] = X[i, j]
        if pc[i] < pc[g]:
            g = i
    return g


SWARM_MOVE = kernel(swarm_move_loops)
PERSONAL_BEST = kernel(personal_best_loops)


def wind_move_loops(
    U: np.ndarray,
    V: np.ndarray,
    UB: np.ndarray,
    p: np.ndarray,
    perm: np.ndarray,
    K_pull: np.ndarray,
    K_cor: np.ndarray,
    keep: float,
    g: float,
    vm: float,
    half: np.ndarray,
    mid: np.ndarray,
    LO: np.ndarray,
    HI: np.ndarray,
    X: np.ndarray,
) -> None:
    """One WDO update of :meth:`wolfnav.optim.wdo.WDO._minimize` over ``(n, d)``: rank the
    parcels by pressure ``p`` (a stable sort; no NaN in ``p``), ``V = clip(V·keep − U·g +
    (UB − U)·K_pull[rank] + V[i, perm[i]]·K_cor[rank])`` to ``±vm``, ``U = clip(U + V)`` to
    ``±1`` and ``X = clip(U·half + mid)`` to ``[LO, HI]``."""
    n, d = U.shape
    order = np.empty(n, dtype=np.int64)
    for i in range(n):
        v = i
        k = i
        while k > 0 and p[order[k - 1]] > p[v]:
            order[k] = order[k - 1]
            k -= 1
        order[k] = v
    pull = np.empty(n)
    cor = np.empty(n)
    for r in range(n):
        pull[order[r]] = K_pull[r]
        cor[order[r]] = K_cor[r]
    other = np.empty(d)
    for i in range(n):
        for m in range(d):
            other[m] = V[i, perm[i, m]]
        for m in range(d):
            u = U[i, m]
            v = V[i, m] * keep - u * g + (UB[i, m] - u) * pull[i] + other[m] * cor[i]
            v = fmin(fmax(v, -vm), vm)
            V[i, m] = v
            u = fmin(fmax(u + v, -1.0), 1.0)
            U[i, m] = u
            X[i, m] = fmin(fmax(u * half[i, m] + mid[i, m], LO[i, m]), HI[i, m])


WIND_MOVE = kernel(wind_move_loops)
