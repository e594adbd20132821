"""Adaptive PSO of Zhan, Zhang, Li & Chung (2009, IEEE TSMC-B 39(6)).

Conventions as :mod:`wolfnav.optim.pso` (velocity limit, clipping, elitist bests, the
shared initial pack). Random numbers (``rng.random`` only): ``2·n·d`` for the start, then
per iteration ``r1`` and ``r2`` (each ``(n, d)``) and five more: the two acceleration
rates ``δ1, δ2``, the elitist-learning dimension and two uniforms turned into the Gaussian
by Box–Muller.

One implementation: an iteration's update is :func:`apso_update` (compiled), run by
``APSO._minimize`` around a user's Python ``f`` and by the swarm planner's compiled path
calculation around eq (5) (:func:`wolfnav.planners.swarm_step.plan_apso`).
"""

from __future__ import annotations

import math
from typing import ClassVar

import numpy as np

from wolfnav._jit import jit
from wolfnav.errors import ParameterError
from wolfnav.optim.base import (
    CostFunction,
    Optimizer,
    OptimizeResult,
    check_choice,
    evaluate,
)
from wolfnav.optim.pso import first_bests, global_best, swarm_move, swarm_start

__all__ = [
    "APSO",
    "apso_inertia",
    "apso_update",
    "classify_state",
    "evolutionary_factor",
    "state_memberships",
]

EXPLORATION, EXPLOITATION, CONVERGENCE, JUMPING_OUT = 1, 2, 3, 4


@jit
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


@jit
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


@jit
def apso_inertia(f: float) -> float:
    """Adaptive inertia ``w(f) = 1 / (1 + 1.5·e^(−2.6 f))``, in [0.4, 0.9] for f in [0, 1]."""
    return 1.0 / (1.0 + 1.5 * math.exp(-2.6 * f))


@jit
def adapt_accelerations(
    state: int, c1: float, c2: float, d1: float, d2: float
) -> tuple[float, float]:
    """APSO's acceleration update for the evolutionary ``state`` with rates ``d1``, ``d2``:
    raised or lowered per state (halved for the slight changes), clamped to [1.5, 2.5] and
    rescaled to sum 4 when their sum exceeds 4."""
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
    c1 = min(max(c1, 1.5), 2.5)
    c2 = min(max(c2, 1.5), 2.5)
    if c1 + c2 > 4.0:
        scale = 4.0 / (c1 + c2)
        c1 *= scale
        c2 *= scale
    return c1, c2


@jit
def evolutionary_factor(X: np.ndarray, g: int) -> float:
    """``f = (d_g − d_min) / (d_max − d_min)`` from the agents' mean distances to the others.

    ``d_i`` is the mean Euclidean distance of agent ``i`` to the other agents, ``g`` the
    index of the agent holding the global best; 0 when all ``d_i`` are equal.
    """
    n, d = X.shape
    dm = np.zeros(n)  # n·d_i: the 1/(n − 1) cancels in f
    for i in range(n):
        for k in range(n):
            s = 0.0
            for j in range(d):
                s += (X[i, j] - X[k, j]) ** 2
            dm[i] += math.sqrt(s)
    lo = dm.min()
    span = dm.max() - lo
    if not span > 0.0:
        return 0.0
    return min(max((dm[g] - lo) / span, 0.0), 1.0)


@jit
def apso_update(
    X: np.ndarray,
    V: np.ndarray,
    P: np.ndarray,
    G: np.ndarray,
    c: np.ndarray,
    g: int,
    carried: tuple,
    r1: np.ndarray,
    r2: np.ndarray,
    extra: np.ndarray,
    sigma: float,
    rates: tuple,
    vmax: np.ndarray,
    lo: np.ndarray,
    hi: np.ndarray,
) -> tuple[int, float, float]:
    """One APSO update in place (``X``, ``V``): the evolutionary state from the factor,
    the adaptive inertia and accelerations, the swarm move, and in the convergence state
    elitist learning in the worst particle's slot (``c`` the last costs). ``carried =
    (state, c1, c2)``, returned updated; ``extra`` the update's five uniforms, ``sigma`` its
    learning width, ``rates = (δ_min, δ_max − δ_min)``."""
    state, c1, c2 = carried
    dlo, dspan = rates
    fe = evolutionary_factor(X, g)
    state = classify_state(fe, state)
    c1, c2 = adapt_accelerations(state, c1, c2, dlo + dspan * extra[0], dlo + dspan * extra[1])
    swarm_move(X, V, P, G, r1, r2, c1, c2, apso_inertia(fe), vmax, lo, hi)
    if state == CONVERGENCE:
        d = X.shape[1]
        k = min(int(extra[2] * d), d - 1)
        z = math.sqrt(-2.0 * math.log(1.0 - extra[3])) * math.cos(2.0 * math.pi * extra[4])
        worst = np.argmax(c)
        for j in range(d):
            X[worst, j] = G[j]
        X[worst, k] = min(max(G[k] + (hi[k] - lo[k]) * sigma * z, lo[k]), hi[k])
    return state, c1, c2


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

    def rates(self) -> tuple[float, float, float, float, float, float]:
        """``(c_start, delta_min, delta_max, sigma_max, sigma_min, v_max)``, what
        the swarm planner's compiled run takes."""
        return (
            self.c_start,
            self.delta_min,
            self.delta_max,
            self.sigma_max,
            self.sigma_min,
            self.v_max,
        )

    @staticmethod
    def draws(n: int, d: int) -> tuple[int, int]:
        """Uniforms of a run: ``2·n·d`` for the start, then ``2·n·d + 5`` per update."""
        return 2 * n * d, 2 * n * d + 5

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
        nd = n * d
        u, blocks, hist = self._uniforms(rng, *self.draws(n, d), T)
        X, V, vmax = swarm_start(u, lo, hi, x0, self.v_max)
        pc = evaluate(f, X, n)
        c = pc.copy()
        P, g, G, gf = first_bests(X, pc)
        carried = (EXPLORATION, self.c_start, self.c_start)
        rates = (self.delta_min, self.delta_max - self.delta_min)
        for t0, m, block in blocks:
            r = block.reshape(m, -1)
            r1 = r[:, :nd].reshape(m, n, d)
            r2 = r[:, nd : 2 * nd].reshape(m, n, d)
            for j in range(m):
                t = t0 + j
                sigma = self.sigma_max - (self.sigma_max - self.sigma_min) * (t / T)
                step = (X, V, P, G, c, g, carried, r1[j], r2[j], r[j, 2 * nd :], sigma, rates)
                carried = apso_update(*step, vmax, lo, hi)
                c = evaluate(f, X, n)
                g, gf = global_best(c, pc, P, X, G, gf)
                hist[t] = gf
        return self._result(n, T, G, float(gf), hist)
