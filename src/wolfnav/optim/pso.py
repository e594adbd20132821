"""Particle swarm baselines: inertia-weight PSO and adaptive PSO (Zhan et al. 2009).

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
"""

from __future__ import annotations

import math
from collections.abc import Callable
from typing import ClassVar

import numpy as np

from wolfnav.errors import ParameterError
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
from wolfnav.optim.pso_kernel import PERSONAL_BEST, SWARM_MOVE

__all__ = [
    "APSO",
    "PSO",
    "apso_inertia",
    "classify_state",
    "evolutionary_factor",
    "state_memberships",
]

EXPLORATION, EXPLOITATION, CONVERGENCE, JUMPING_OUT = 1, 2, 3, 4
STATE_NAMES = {1: "exploration", 2: "exploitation", 3: "convergence", 4: "jumping-out"}


def _start(
    f: CostFunction,
    lo: np.ndarray,
    hi: np.ndarray,
    n: int,
    head: np.ndarray,
    v_max_fraction: float,
    x0: np.ndarray | None,
) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """Initial positions, velocities, costs and the velocity limit (shared by PSO, APSO)."""
    d = lo.shape[0]
    nd = n * d
    X = initial_population(head[:nd], lo, hi, n, x0)
    vmax = v_max_fraction * (hi - lo)
    V = (2.0 * head[nd:].reshape(n, d) - 1.0) * vmax
    c = evaluate(f, X, n)
    return X, V, c, vmax, -vmax


def swarm_move(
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
    """In place: ``V = clip(V·w + (P − X)·R1·s1 + (GG − X)·R2·s2)`` to ``[VMIN, VMAX]``, then
    ``X = clip(X + V)`` to ``[LO, HI]`` (the NumPy twin of ``pso_kernel.swarm_move_loops``)."""
    t1 = np.subtract(P, X)
    np.multiply(t1, R1, t1)
    np.multiply(t1, s1, t1)
    t2 = np.subtract(GG, X)
    np.multiply(t2, R2, t2)
    np.multiply(t2, s2, t2)
    np.multiply(V, w, V)
    np.add(V, t1, V)
    np.add(V, t2, V)
    np.maximum(V, VMIN, out=V)
    np.minimum(V, VMAX, out=V)
    np.add(X, V, X)
    np.maximum(X, LO, out=X)
    np.minimum(X, HI, out=X)


def personal_best(c: np.ndarray, pc: np.ndarray, P: np.ndarray, X: np.ndarray) -> int:
    """Where ``c < pc``, copy the agent into ``P``/``pc``; the index of the best ``pc`` (the
    NumPy twin of ``pso_kernel.personal_best_loops``)."""
    better = np.less(c, pc)
    np.copyto(P, X, where=better[:, None])
    np.copyto(pc, c, where=better)
    return int(pc.argmin())


def _kernels() -> tuple[Callable[..., None], Callable[..., int]]:
    """The move and personal-best steps: compiled (``pso_kernel``) or NumPy's."""
    move = SWARM_MOVE if SWARM_MOVE is not None else swarm_move
    return move, PERSONAL_BEST if PERSONAL_BEST is not None else personal_best


def apso_slabs(
    whole: np.ndarray, n: int, d: int, T: int
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """APSO's uniforms of a run drawn at once, ``(T, 2*n*d + 5)``, and the two ``(T, n, d)``
    views of its ``r1`` and ``r2`` (what the ``apso_run`` hook takes after the head)."""
    nd = n * d
    R = whole.reshape(T, 2 * nd + 5)
    return R, R[:, :nd].reshape(T, n, d), R[:, nd : 2 * nd].reshape(T, n, d)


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

    def params(self) -> dict[str, object]:
        """The hyper-parameters of this instance."""
        return {
            "w_start": self.w_start,
            "w_end": self.w_end,
            "c1": self.c1,
            "c2": self.c2,
            "v_max": self.v_max,
        }

    def _rates(self) -> tuple[float, ...]:
        """The parameters the ``pso_run`` hook takes."""
        return (self.w_start, self.w_end, self.c1, self.c2, self.v_max)

    def run_spec(self, n: int, T: int, d: int) -> RunSpec | None:
        """The run of ``_minimize``'s ``pso_run`` hook: ``2*n*d`` uniforms for the start,
        then ``2*n*d`` per iteration, and the rates."""
        nd = n * d
        if SWARM_MOVE is None or not drawn_at_once(2 * nd, T):
            return None
        return RunSpec("pso_run", 2 * nd, 2 * nd, self._rates())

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
        head, blocks = random_blocks(rng, 2 * nd, 2 * nd, T)
        # A cost function may carry a compiled whole run with itself inlined (``pso_run``,
        # e.g. the swarm planner's eq (5)) for a run drawn in one block; None when it cannot.
        run = getattr(f, "pso_run", None) if SWARM_MOVE is not None else None
        if run is not None:
            whole, blocks = single_block(blocks, T)
            done = None if whole is None else run(head, whole, lo, hi, x0, self._rates())
            if done is not None:
                return self._result(n, T, *done)
        X, V, c, vmax, _ = _start(f, lo, hi, n, head, self.v_max, x0)
        LO, HI, VMAX = tile(lo, n), tile(hi, n), tile(vmax, n)
        VMIN = -VMAX
        P = X.copy()
        pc = c
        g = int(pc.argmin())
        G = P[g].copy()
        GG = tile(G, n)
        gf = float(pc[g])
        weights = self.w_start + (self.w_end - self.w_start) * (np.arange(T) / max(T - 1, 1))
        w = weights.tolist()
        hist = np.empty(T)
        move, best = _kernels()
        # A cost function may carry a compiled run of these iterations with itself inlined
        # (``pso_iterations``, e.g. the swarm planner's eq (5)); None when it cannot.
        iterate = getattr(f, "pso_iterations", None) if SWARM_MOVE is not None else None
        for t0, mc, R in blocks:
            R = R.reshape(mc, 2, n, d)
            R[:, 0] *= self.c1
            R[:, 1] *= self.c2
            if iterate is not None:
                span = slice(t0, t0 + mc)
                done = iterate(
                    R, weights[span], X, V, P, GG, G, pc, VMIN, VMAX, LO, HI, hist[span], gf
                )
                if done is not None:
                    gf = done
                    continue
                iterate = None
            for t, (R1, R2) in enumerate(zip(R[:, 0], R[:, 1], strict=True), t0):
                move(X, V, P, GG, R1, R2, 1.0, 1.0, w[t], VMIN, VMAX, LO, HI)
                g = best(evaluate(f, X, n, copy=False), pc, P, X)
                if pc[g] < gf:
                    gf = float(pc[g])
                    G = P[g].copy()
                    GG[:] = G
                hist[t] = gf
        return self._result(n, T, G, gf, hist)


def state_memberships(f: float) -> tuple[float, float, float, float]:
    """Fuzzy memberships of the evolutionary factor ``f`` in S1..S4 (Zhan et al. 2009, Fig. 6).

    S1 exploration, S2 exploitation, S3 convergence, S4 jumping-out; piecewise linear,
    each point of [0, 1] belongs to one state or to two neighbouring ones.
    """
    if f <= 0.4:
        s1 = 0.0
    elif f <= 0.6:
        s1 = 5.0 * f - 2.0
    elif f <= 0.7:
        s1 = 1.0
    elif f <= 0.8:
        s1 = -10.0 * f + 8.0
    else:
        s1 = 0.0
    if f <= 0.2:
        s2 = 0.0
    elif f <= 0.3:
        s2 = 10.0 * f - 2.0
    elif f <= 0.4:
        s2 = 1.0
    elif f <= 0.6:
        s2 = -5.0 * f + 3.0
    else:
        s2 = 0.0
    if f <= 0.1:
        s3 = 1.0
    elif f <= 0.3:
        s3 = -5.0 * f + 1.5
    else:
        s3 = 0.0
    s4 = 0.0 if f <= 0.7 else (5.0 * f - 3.5 if f <= 0.9 else 1.0)
    return s1, s2, s3, s4


def classify_state(f: float, previous: int) -> int:
    """Evolutionary state (1..4) for the factor ``f``, given the previous state.

    Where ``f`` lies in one membership function only, that state. In an overlap of two
    (S2/S3 for 0.2 < f < 0.3, S1/S2 for 0.4 < f < 0.6, S1/S4 for 0.7 < f < 0.8) the
    previous state is kept when it is one of the two, which is how Zhan et al. use the
    state history and the S1→S2→S3→S4→S1 sequence to stop the state from flickering;
    otherwise the state with the larger membership wins (ties: the lower state number).
    This overlap rule is our reading of the paper's rule base.
    """
    mu = state_memberships(f)
    cand = [s + 1 for s in range(4) if mu[s] > 0.0]
    if len(cand) == 1:
        return cand[0]
    if previous in cand:
        return previous
    return max(cand, key=lambda s: (mu[s - 1], -s))


def apso_inertia(f: float) -> float:
    """Adaptive inertia ``w(f) = 1 / (1 + 1.5·e^(−2.6 f))``, in [0.4, 0.9] for f in [0, 1]."""
    return 1.0 / (1.0 + 1.5 * math.exp(-2.6 * f))


def adapt_accelerations(
    state: int, c1: float, c2: float, d1: float, d2: float
) -> tuple[float, float]:
    """APSO's acceleration update for the evolutionary ``state`` with rates ``d1``, ``d2``:
    raised or lowered per state (halved for the slight changes), clamped to [1.5, 2.5] and
    rescaled to sum 4 when their sum exceeds 4. (The clamps are written as Python's
    ``min(max(c, 1.5), 2.5)`` evaluates them, so the compiled loop can call this too.)"""
    if state == EXPLORATION:
        c1 += d1
        c2 -= d2
    elif state == EXPLOITATION:
        c1 += 0.5 * d1
        c2 -= 0.5 * d2
    elif state == CONVERGENCE:
        c1 += 0.5 * d1
        c2 += 0.5 * d2
    else:
        c1 -= d1
        c2 += d2
    c1 = 1.5 if 1.5 > c1 else c1
    c1 = 2.5 if 2.5 < c1 else c1
    c2 = 1.5 if 1.5 > c2 else c2
    c2 = 2.5 if 2.5 < c2 else c2
    if c1 + c2 > 4.0:
        scale = 4.0 / (c1 + c2)
        c1 *= scale
        c2 *= scale
    return c1, c2


def evolutionary_factor(X: np.ndarray, g: int) -> float:
    """``f = (d_g − d_min) / (d_max − d_min)`` from the agents' mean distances to the others.

    ``d_i`` is the mean Euclidean distance of agent ``i`` to the other agents, ``g`` the
    index of the agent holding the global best; 0 when all ``d_i`` are equal.
    """
    if X.shape[1] == 1:
        x = X[:, 0]
        dist = np.abs(x[:, None] - x)
    else:
        diff = X[:, None, :] - X
        dist = np.sqrt(np.einsum("ijk,ijk->ij", diff, diff))
    dm = dist.sum(axis=1).tolist()  # n·d_i: the 1/(n − 1) cancels in f
    lo = min(dm)
    span = max(dm) - lo
    if not span > 0.0:
        return 0.0
    return min(max((dm[g] - lo) / span, 0.0), 1.0)


class APSO(Optimizer):
    """Adaptive PSO of Zhan, Zhang, Li & Chung (2009, IEEE TSMC-B 39(6)).

    Each iteration: evolutionary-state estimation (the factor ``f`` from mean distances,
    fuzzy classification into exploration / exploitation / convergence / jumping-out,
    see ``classify_state``), adaptive inertia ``w = 1/(1 + 1.5 e^(−2.6 f))``, adaptive
    acceleration: per state ``c1``/``c2`` are raised or lowered by rates ``δ ~ U[0.05,
    0.1]`` (halved for "slight" changes), clamped to [1.5, 2.5] and rescaled to sum 4
    when their sum exceeds 4.

    Elitist learning in the convergence state: one random dimension ``k`` of gbest is
    perturbed, ``p_k += (upper_k − lower_k)·N(0, σ²)`` with σ falling linearly from
    ``sigma_max`` to ``sigma_min``, and clipped. The paper evaluates this point with one
    extra evaluation and lets it replace gbest if better, the worst particle otherwise.
    Here it takes the worst particle's slot (the worst cost of the previous evaluation)
    in the same population call, so ``n_evals`` stays ``n·(T+1)`` and ``f`` is called once
    per iteration: if it is better it becomes gbest through that particle's pbest, and
    in any case it has replaced the worst particle.
    """

    name: ClassVar[str] = "apso"

    def __init__(
        self,
        c_start: float = 2.0,
        delta_min: float = 0.05,
        delta_max: float = 0.1,
        sigma_max: float = 1.0,
        sigma_min: float = 0.1,
        v_max: float = 0.2,
    ) -> None:
        self.c_start = check_choice("c_start (initial c1 = c2)", c_start, 1.5, 2.0)
        self.delta_min = check_choice("delta_min (acceleration rate)", delta_min, 0.0, 0.5)
        self.delta_max = check_choice("delta_max (acceleration rate)", delta_max, 0.0, 0.5)
        if self.delta_max < self.delta_min:
            raise ParameterError(
                f"delta_max={self.delta_max} must be >= delta_min={self.delta_min}; swap them"
            )
        self.sigma_max = check_choice("sigma_max (elitist learning)", sigma_max, 0.0, 10.0)
        self.sigma_min = check_choice("sigma_min (elitist learning)", sigma_min, 0.0, 10.0)
        if self.sigma_max < self.sigma_min:
            raise ParameterError(
                f"sigma_max={self.sigma_max} must be >= sigma_min={self.sigma_min}; swap them"
            )
        self.v_max = check_choice(
            "v_max (velocity limit as a fraction of the range)", v_max, 0.0, 1.0, open_lo=True
        )

    def params(self) -> dict[str, object]:
        """The hyper-parameters of this instance."""
        return {
            "c_start": self.c_start,
            "delta_min": self.delta_min,
            "delta_max": self.delta_max,
            "sigma_max": self.sigma_max,
            "sigma_min": self.sigma_min,
            "v_max": self.v_max,
        }

    def _rates(self) -> tuple[float, ...]:
        """The parameters the ``apso_run`` hook takes."""
        return (
            self.c_start,
            self.delta_min,
            self.delta_max,
            self.sigma_max,
            self.sigma_min,
            self.v_max,
        )

    def run_spec(self, n: int, T: int, d: int) -> RunSpec | None:
        """The run of ``_minimize``'s ``apso_run`` hook: ``2*n*d`` uniforms for the start,
        then ``2*n*d + 5`` per iteration (:func:`apso_slabs` splits them), and the rates."""
        nd = n * d
        if SWARM_MOVE is None or not drawn_at_once(2 * nd + 5, T):
            return None
        return RunSpec("apso_run", 2 * nd, 2 * nd + 5, self._rates())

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
        per_iter = 2 * nd + 5
        head, blocks = random_blocks(rng, 2 * nd, per_iter, T)
        # As PSO's (``apso_run``).
        run = getattr(f, "apso_run", None) if SWARM_MOVE is not None else None
        if run is not None:
            whole, blocks = single_block(blocks, T)
            if whole is not None:
                R, *slabs = apso_slabs(whole, n, d, T)
                done = run(head, R, *slabs, lo, hi, x0, self._rates())
                if done is not None:
                    return self._result(n, T, *done)
        X, V, c, vmax, _ = _start(f, lo, hi, n, head, self.v_max, x0)
        LO, HI, VMAX = tile(lo, n), tile(hi, n), tile(vmax, n)
        VMIN = -VMAX
        span = (hi - lo).tolist()
        los, his = lo.tolist(), hi.tolist()
        P = X.copy()
        pc = c.copy()
        g = int(pc.argmin())
        G = P[g].copy()
        GG = tile(G, n)
        gf = float(pc[g])
        c1 = c2 = self.c_start
        state = EXPLORATION
        dlo = self.delta_min
        dspan = self.delta_max - self.delta_min
        widths = self.sigma_max - (self.sigma_max - self.sigma_min) * (np.arange(T) / T)
        sigma = widths.tolist()
        hist = np.empty(T)
        move, best = _kernels()
        # A cost function may carry a compiled run of these iterations with itself inlined
        # (``apso_iterations``, e.g. the swarm planner's eq (5)); None when it cannot.
        iterate = getattr(f, "apso_iterations", None) if SWARM_MOVE is not None else None
        for t0, mc, R in blocks:
            R = R.reshape(mc, per_iter)
            R1 = R[:, :nd].reshape(mc, n, d)
            R2 = R[:, nd : 2 * nd].reshape(mc, n, d)
            if iterate is not None:
                done = iterate(
                    R,
                    R1,
                    R2,
                    widths[t0 : t0 + mc],
                    (dlo, dspan),
                    (lo, hi, hi - lo),
                    (X, V, P, GG, G, pc, c, VMIN, VMAX, LO, HI),
                    hist[t0:],
                    (gf, g, state, c1, c2),
                )
                if done is not None:
                    gf, g, state, c1, c2 = done
                    continue
                iterate = None
            extra = R[:, 2 * nd :].tolist()
            for j in range(mc):
                u_d1, u_d2, u_k, u_b1, u_b2 = extra[j]
                fe = evolutionary_factor(X, g)
                state = classify_state(fe, state)
                w = apso_inertia(fe)
                c1, c2 = adapt_accelerations(state, c1, c2, dlo + dspan * u_d1, dlo + dspan * u_d2)
                move(X, V, P, GG, R1[j], R2[j], c1, c2, w, VMIN, VMAX, LO, HI)
                if state == CONVERGENCE:  # elitist learning, in the worst particle's slot
                    k = min(int(u_k * d), d - 1)
                    z = math.sqrt(-2.0 * math.log(1.0 - u_b1)) * math.cos(2.0 * math.pi * u_b2)
                    worst = int(c.argmax())
                    X[worst] = G
                    xk = G[k] + span[k] * sigma[t0 + j] * z
                    X[worst, k] = min(max(xk, los[k]), his[k])
                c = evaluate(f, X, n)
                g = best(c, pc, P, X)
                if pc[g] < gf:
                    gf = float(pc[g])
                    G = P[g].copy()
                    GG[:] = G
                hist[t0 + j] = gf
        return self._result(n, T, G, gf, hist)
