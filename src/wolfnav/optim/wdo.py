"""Wind driven optimization (Bayraktar, Komurcu & Werner 2010; Bayraktar et al. 2013).

The optimizer inside the paper's fuzzy-WDO rival. Air parcels move in the normalised box
``[−1, 1]^d`` (``u = 2·(x − lower)/(upper − lower) − 1``); the pressure of a parcel is
its cost. With ``i`` the parcel's pressure rank (1 = lowest pressure, ranks recomputed
after every evaluation) the velocity update is

    v ← (1 − α)·v − g·u + |1 − 1/i|·RT·(u_best − u) + c·v_other / i

where ``v_other`` is the parcel's own velocity with its dimensions randomly permuted
(the Coriolis term) and ``u_best`` the best position found so far (elitist). Velocities
are clamped to ``[−maxV, maxV]`` and positions to ``[−1, 1]``. Constants default to the
authors' usual values: ``α = 0.4``, ``g = 0.2``, ``RT = 3``, ``c = 0.4``, ``maxV = 0.3``.

Note the ``−g·u`` term pulls every parcel towards the centre of the box, which flatters
WDO on origin-centred test functions; the shifted benchmarks show it.

Random numbers (``rng.random`` only): ``n·d`` for the shared initial pack, ``n·d`` for the
initial velocities (uniform in ``[−maxV, maxV]``), then per iteration ``n·d`` uniforms
whose per-parcel argsort gives the dimension permutations.

One implementation: the update is :func:`wind_move` (compiled), run by ``WDO._minimize``
around a user's Python ``f`` and by the swarm planner's compiled path calculation around
eq (5) (:func:`wolfnav.planners.swarm_step.plan_wdo`).
"""

from __future__ import annotations

from typing import ClassVar

import numpy as np

from wolfnav._jit import jit
from wolfnav.optim.base import (
    CostFunction,
    Optimizer,
    OptimizeResult,
    check_choice,
    evaluate,
    initial_pack,
)

__all__ = ["WDO", "wdo_start", "wind_move"]


@jit
def wdo_start(
    u: np.ndarray, lo: np.ndarray, hi: np.ndarray, x0: np.ndarray, max_v: float
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """WDO's start from its ``2·n·d`` first uniforms: the pack ``X``
    (:func:`~wolfnav.optim.base.initial_pack`), its normalised positions ``U`` in
    ``[−1, 1]`` and the velocities ``V`` uniform in ``±max_v``."""
    d = lo.shape[0]
    nd = u.shape[0] // 2
    X = initial_pack(u[:nd], lo, hi, x0)
    U = np.empty_like(X)
    V = np.empty_like(X)
    for i in range(X.shape[0]):
        for j in range(d):
            half = 0.5 * (hi[j] - lo[j])
            U[i, j] = min(max((X[i, j] - (lo[j] + half)) / half, -1.0), 1.0)
            V[i, j] = (2.0 * u[nd + i * d + j] - 1.0) * max_v
    return X, U, V


@jit
def wind_move(
    U: np.ndarray,
    V: np.ndarray,
    X: np.ndarray,
    p: np.ndarray,
    UB: np.ndarray,
    order_draws: np.ndarray,
    rates: tuple,
    lo: np.ndarray,
    hi: np.ndarray,
) -> None:
    """One WDO update in place: parcels ranked by pressure ``p`` (rank ``i`` = 1 for the
    lowest, a stable sort), ``v ← (1 − α)·v − g·u + |1 − 1/i|·RT·(u_best − u) + c·v_other/i``
    clamped to ``±maxV``, with ``v_other`` the parcel's velocity with its dimensions in the
    order of the argsort of its row of ``order_draws``; ``u ← u + v`` clipped to ``[−1, 1]``
    and ``X`` the positions in the box. ``rates = (rt, c, alpha, g, max_v)``."""
    rt, c, alpha, g, vm = rates
    n, d = U.shape
    rank = np.empty(n)
    order = np.argsort(p, kind="mergesort")
    for r in range(n):
        rank[order[r]] = r + 1.0
    other = np.empty(d)
    for i in range(n):
        perm = np.argsort(order_draws[i])
        for m in range(d):
            other[m] = V[i, perm[m]]
        pull = abs(1.0 - 1.0 / rank[i]) * rt
        coriolis = c / rank[i]
        for m in range(d):
            u = U[i, m]
            v = V[i, m] * (1.0 - alpha) - u * g + (UB[m] - u) * pull + other[m] * coriolis
            v = min(max(v, -vm), vm)
            V[i, m] = v
            u = min(max(u + v, -1.0), 1.0)
            U[i, m] = u
            half = 0.5 * (hi[m] - lo[m])
            X[i, m] = min(max(u * half + (lo[m] + half), lo[m]), hi[m])


class WDO(Optimizer):
    """Wind driven optimization with pressure ranking (see the module docstring)."""

    name: ClassVar[str] = "wdo"

    def __init__(
        self,
        alpha: float = 0.4,
        g: float = 0.2,
        rt: float = 3.0,
        c: float = 0.4,
        max_v: float = 0.3,
    ) -> None:
        self.alpha = check_choice("alpha (friction)", alpha, 0.0, 1.0)
        self.g = check_choice("g (gravitation)", g, 0.0, 10.0)
        self.rt = check_choice("rt (universal gas constant × temperature)", rt, 0.0, 100.0)
        self.c = check_choice("c (Coriolis)", c, 0.0, 10.0)
        self.max_v = check_choice(
            "max_v (velocity limit in the normalised [-1, 1] box)", max_v, 0.0, 2.0, open_lo=True
        )

    def rates(self) -> tuple[float, float, float, float, float]:
        """``(rt, c, alpha, g, max_v)``, what :func:`wind_move` takes."""
        return (self.rt, self.c, self.alpha, self.g, self.max_v)

    @staticmethod
    def draws(n: int, d: int) -> tuple[int, int]:
        """Uniforms of a run: ``2·n·d`` for the start, then ``n·d`` per update."""
        return 2 * n * d, n * d

    def _minimize(
        self,
        f: CostFunction,
        lo: np.ndarray,
        hi: np.ndarray,
        n: int,
        T: int,
        rng: np.random.Generator,
        x0: np.ndarray,
    ) -> OptimizeResult:
        d = lo.shape[0]
        rates = self.rates()
        u, blocks, hist = self._uniforms(rng, *self.draws(n, d), T)
        X, U, V = wdo_start(u, lo, hi, x0, self.max_v)
        p = evaluate(f, X, n)
        b = int(p.argmin())
        UB = U[b].copy()
        xb = X[b].copy()
        fb = float(p[b])
        for t0, m, block in blocks:
            r = block.reshape(m, n, d)
            for j in range(m):
                wind_move(U, V, X, p, UB, r[j], rates, lo, hi)
                p = evaluate(f, X, n)
                b = int(p.argmin())
                if p[b] < fb:
                    fb = float(p[b])
                    UB[:] = U[b]
                    xb = X[b].copy()
                hist[t0 + j] = fb
        return self._result(n, T, xb, fb, hist)
