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
"""

from __future__ import annotations

from typing import ClassVar

import numpy as np

from wolfnav.optim.base import (
    CostFunction,
    Optimizer,
    OptimizeResult,
    RunSpec,
    check_choice,
    drawn_at_once,
    evaluate,
    initial_population,
    random_blocks,
    single_block,
    tile,
)
from wolfnav.optim.pso_kernel import WIND_MOVE

__all__ = ["WDO"]


def wind_move(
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
    """One WDO update in place (``U``, ``V``) and into ``X``: parcels ranked by pressure ``p``,
    each pulled toward the best by ``K_pull[rank]`` and turned by the Coriolis term
    ``K_cor[rank]`` on its permuted velocity (the NumPy twin of
    ``pso_kernel.wind_move_loops``)."""
    order = p.argsort(kind="stable")
    k_pull = np.empty((U.shape[0], 1))
    k_cor = np.empty((U.shape[0], 1))
    k_pull[order, 0] = K_pull
    k_cor[order, 0] = K_cor
    V_other = V[np.arange(U.shape[0])[:, None], perm]  # the parcel's velocity, permuted
    t1 = np.multiply(U, g)
    t2 = np.subtract(UB, U)
    np.multiply(t2, k_pull, t2)
    np.multiply(V_other, k_cor, V_other)
    np.multiply(V, keep, V)
    np.subtract(V, t1, V)
    np.add(V, t2, V)
    np.add(V, V_other, V)
    np.maximum(V, -vm, out=V)
    np.minimum(V, vm, out=V)
    np.add(U, V, U)
    np.maximum(U, -1.0, out=U)
    np.minimum(U, 1.0, out=U)
    np.multiply(U, half, out=X)
    np.add(X, mid, X)
    np.maximum(X, LO, out=X)
    np.minimum(X, HI, out=X)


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

    def params(self) -> dict[str, object]:
        """The hyper-parameters of this instance."""
        return {"alpha": self.alpha, "g": self.g, "rt": self.rt, "c": self.c, "max_v": self.max_v}

    def _rates(self) -> tuple[float, ...]:
        """The parameters the ``wdo_run`` hook takes."""
        return (self.rt, self.c, self.alpha, self.g, self.max_v)

    def run_spec(self, n: int, T: int, d: int) -> RunSpec | None:
        """The run of ``_minimize``'s ``wdo_run`` hook: ``2*n*d`` uniforms for the start,
        then ``n*d`` per iteration, and the rates."""
        nd = n * d
        if WIND_MOVE is None or not drawn_at_once(nd, T):
            return None
        return RunSpec("wdo_run", 2 * nd, nd, self._rates())

    def _minimize(
        self,
        f: CostFunction,
        lo: np.ndarray,
        hi: np.ndarray,
        n: int,
        T: int,
        rng: np.random.Generator,
        x0: np.ndarray | None,
    ) -> OptimizeResult:
        d = lo.shape[0]
        nd = n * d
        head, blocks = random_blocks(rng, 2 * nd, nd, T)
        # A cost function may carry a compiled whole run with itself inlined (``wdo_run``,
        # e.g. the swarm planner's eq (5)) for a run drawn in one block; None when it cannot.
        run = getattr(f, "wdo_run", None) if WIND_MOVE is not None else None
        if run is not None:
            whole, blocks = single_block(blocks, T)
            done = None if whole is None else run(head, whole, lo, hi, x0, self._rates())
            if done is not None:
                return self._result(n, T, *done)
        X = initial_population(head[:nd], lo, hi, n, x0)
        half = tile(0.5 * (hi - lo), n)  # x = mid + half·u
        mid = tile(lo + 0.5 * (hi - lo), n)
        LO, HI = tile(lo, n), tile(hi, n)
        U = (X - mid) / half
        np.clip(U, -1.0, 1.0, out=U)
        vm = self.max_v
        V = (2.0 * head[nd:].reshape(n, d) - 1.0) * vm
        p = evaluate(f, X, n, copy=False)
        b = int(p.argmin())
        UB = tile(U[b], n)  # best position so far, tiled
        xb = X[b].copy()
        fb = float(p[b])
        r = np.arange(1.0, n + 1.0)  # pressure ranks
        K_pull = np.abs(1.0 - 1.0 / r) * self.rt  # coefficient of (u_best − u) per rank
        K_cor = self.c / r  # coefficient of the Coriolis term per rank
        keep = 1.0 - self.alpha
        g = self.g
        hist = np.empty(T)
        move = WIND_MOVE if WIND_MOVE is not None else wind_move
        # A cost function may carry a compiled run of these iterations with itself inlined
        # (``wdo_iterations``, e.g. the swarm planner's eq (5)); None when it cannot.
        iterate = getattr(f, "wdo_iterations", None) if WIND_MOVE is not None else None
        coefficients = (K_pull, K_cor, keep, g, vm)
        for t0, mc, R in blocks:
            perms = R.reshape(mc, n, d).argsort(axis=2)
            if iterate is not None:
                p = p.copy()  # the loop overwrites the pressures
                done = iterate(
                    perms, U, V, UB, p, coefficients, half, mid, LO, HI, xb, hist[t0:], fb
                )
                if done is not None:
                    fb = done
                    continue
                iterate = None
            for j in range(mc):
                X = np.empty((n, d))
                move(U, V, UB, p, perms[j], K_pull, K_cor, keep, g, vm, half, mid, LO, HI, X)
                p = evaluate(f, X, n, copy=False)
                b = int(p.argmin())
                if p[b] < fb:
                    fb = float(p[b])
                    UB[:] = U[b]
                    xb = X[b].copy()
                hist[t0 + j] = fb
        return self._result(n, T, xb, fb, hist)
