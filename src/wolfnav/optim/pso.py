"""Particle swarm baseline: inertia-weight PSO (adaptive PSO is in :mod:`wolfnav.optim.apso`).

Both follow the shared interface of ``wolfnav.optim.base`` (one population call per
iteration, the same initial pack as every other algorithm at a given seed).

Conventions shared by both:
- velocities start uniform in ``[−v_max, v_max]`` and are clamped to it after every
  update, with ``v_max = v_max_fraction · (upper − lower)`` per dimension (20 % of the
  range by default, as in Zhan et al.);
- positions leaving the box are clipped to it (velocities are left as they are);
- personal and global bests are elitist (a NaN cost never beats anything).

Random numbers: ``rng.random`` only. The first ``n·d`` doubles are the initial pack,
the next ``n·d`` the initial velocities, then per iteration ``r1`` and ``r2`` (each
``(n, d)``) and, for APSO, five more: the two acceleration rates ``δ1, δ2``, the
elitist-learning dimension and two uniforms turned into the Gaussian by Box–Muller.

One implementation: the update (:func:`swarm_move`) and the bests (:func:`personal_best`)
are compiled loops, run by ``PSO._minimize`` around a user's Python ``f`` and by
the swarm planner's compiled path calculation around eq (5)
(:func:`wolfnav.planners.swarm_step.plan_pso`).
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

__all__ = ["PSO", "first_bests", "global_best", "personal_best", "swarm_move", "swarm_start"]


@jit
def swarm_start(
    u: np.ndarray, lo: np.ndarray, hi: np.ndarray, x0: np.ndarray, v_max: float
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """PSO's and APSO's start from their ``2·n·d`` first uniforms: the pack
    (:func:`~wolfnav.optim.base.initial_pack`), velocities uniform in ``±v_max·(hi − lo)``,
    and that limit per dimension."""
    d = lo.shape[0]
    nd = u.shape[0] // 2
    X = initial_pack(u[:nd], lo, hi, x0)
    vmax = v_max * (hi - lo)
    V = np.empty_like(X)
    for i in range(X.shape[0]):
        for j in range(d):
            V[i, j] = (2.0 * u[nd + i * d + j] - 1.0) * vmax[j]
    return X, V, vmax


@jit
def swarm_move(
    X: np.ndarray,
    V: np.ndarray,
    P: np.ndarray,
    G: np.ndarray,
    r1: np.ndarray,
    r2: np.ndarray,
    c1: float,
    c2: float,
    w: float,
    vmax: np.ndarray,
    lo: np.ndarray,
    hi: np.ndarray,
) -> None:
    """One swarm update in place over ``(n, d)``: ``v ← w·v + c1·r1·(p − x) + c2·r2·(g − x)``
    clamped to ``±vmax``, then ``x ← x + v`` clipped to ``[lo, hi]`` (``P`` the personal
    bests, ``G`` the global best ``(d,)``)."""
    for i in range(X.shape[0]):
        for j in range(X.shape[1]):
            x = X[i, j]
            v = V[i, j] * w + (P[i, j] - x) * r1[i, j] * c1 + (G[j] - x) * r2[i, j] * c2
            v = min(max(v, -vmax[j]), vmax[j])
            V[i, j] = v
            X[i, j] = min(max(x + v, lo[j]), hi[j])


@jit
def personal_best(c: np.ndarray, pc: np.ndarray, P: np.ndarray, X: np.ndarray) -> int:
    """Where ``c < pc``, the agent's position and cost become its personal best (``P``,
    ``pc``, in place); returns the first index of the smallest ``pc``."""
    g = 0
    for i in range(c.shape[0]):
        if c[i] < pc[i]:
            pc[i] = c[i]
            for j in range(X.shape[1]):
                P[i, j] = X[i, j]
        if pc[i] < pc[g]:
            g = i
    return g


@jit
def first_bests(X: np.ndarray, pc: np.ndarray) -> tuple[np.ndarray, int, np.ndarray, float]:
    """The bests of the initial pack ``X`` with costs ``pc``: the personal bests ``P`` (a
    copy of ``X``), the index of the best, the global best ``G`` and its cost."""
    P = X.copy()
    g = personal_best(pc, pc, P, X)
    return P, g, P[g].copy(), pc[g]


@jit
def global_best(
    c: np.ndarray, pc: np.ndarray, P: np.ndarray, X: np.ndarray, G: np.ndarray, gf: float
) -> tuple[int, float]:
    """:func:`personal_best`, then the elitist global best: ``G`` (in place) and its cost
    become the best personal best's if it beats ``gf``. Returns its index and the cost."""
    g = personal_best(c, pc, P, X)
    if pc[g] < gf:
        gf = pc[g]
        for j in range(X.shape[1]):
            G[j] = P[g, j]
    return g, gf


class PSO(Optimizer):
    """Global-best PSO with inertia weight falling linearly from ``w_start`` to ``w_end``.

    ``v ← w_t·v + c1·r1·(pbest − x) + c2·r2·(gbest − x)``, ``x ← x + v``, with
    ``w_t = w_start + (w_end − w_start)·t/(T − 1)`` for the updates ``t = 0 .. T−1`` (so
    the last update uses ``w_end``), ``c1 = c2 = 2`` by default (Shi & Eberhart 1998).
    """

    name: ClassVar[str] = "pso"

    def __init__(
        self,
        w_start: float = 0.9,
        w_end: float = 0.4,
        c1: float = 2.0,
        c2: float = 2.0,
        v_max: float = 0.2,
    ) -> None:
        self.w_start = check_choice("w_start (inertia at the first update)", w_start, 0.0, 2.0)
        self.w_end = check_choice("w_end (inertia at the last update)", w_end, 0.0, 2.0)
        self.c1 = check_choice("c1 (cognitive acceleration)", c1, 0.0, 4.0)
        self.c2 = check_choice("c2 (social acceleration)", c2, 0.0, 4.0)
        self.v_max = check_choice(
            "v_max (velocity limit as a fraction of the range)", v_max, 0.0, 1.0, open_lo=True
        )

    def rates(self) -> tuple[float, float, float, float, float]:
        """``(w_start, w_end, c1, c2, v_max)``, what the swarm planner's compiled run takes."""
        return (self.w_start, self.w_end, self.c1, self.c2, self.v_max)

    @staticmethod
    def draws(n: int, d: int) -> tuple[int, int]:
        """Uniforms of a run: ``2·n·d`` for the start, then ``2·n·d`` per update."""
        return 2 * n * d, 2 * n * d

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
        head, blocks, hist = self._uniforms(rng, *self.draws(n, d), T)
        X, V, vmax = swarm_start(head, lo, hi, x0, self.v_max)
        pc = evaluate(f, X, n)
        P, _, G, gf = first_bests(X, pc)
        for t0, m, block in blocks:
            r = block.reshape(m, 2, n, d)
            for j in range(m):
                t = t0 + j
                w = self.w_start + (self.w_end - self.w_start) * (t / max(T - 1, 1))
                swarm_move(X, V, P, G, r[j, 0], r[j, 1], self.c1, self.c2, w, vmax, lo, hi)
                _, gf = global_best(evaluate(f, X, n), pc, P, X, G, gf)
                hist[t] = gf
        return self._result(n, T, G, float(gf), hist)
