"""Grey wolf optimizer (Mirjalili et al. 2014) and the paper's two modifications.

Paper → code (the paper's own numbering; DESIGN.md "Optimizer interface"):

- eqs (7)–(10), (12)–(13): for each leader ``k`` in (alpha, beta, delta), agent ``i`` and
  dimension ``j``: ``A = 2a·r1 − a``, ``C = 2·r2`` (independent ``r1``, ``r2`` per leader,
  agent and dimension; the paper prints ``r1`` twice, ``r2`` is meant),
  ``D = |C·X_k − X|``, ``X_k' = X_k − A·D``.
- eq (14): classic update, the mean of the three leader moves; eq (16) with (17)–(22):
  the weighted sum ``wα·X1 + wβ·X2 + wδ·X3`` (without the misprinted ``÷ 6``).
- eq (11): linear control parameter ``a`` from 2 to 0; eq (15): cosine schedule.

Iteration convention: the ``T = n_iter`` position updates are numbered ``t = 0 .. T−1``
and update ``t`` uses ``a_t = a(t, T)`` and weights ``w(t)``, so the first update uses
``a = 2`` (and ``w = (1, 0, 0)``) and the last ``a = a(T−1, T) > 0``, as in Mirjalili's
reference code (``a = 2 − l·2/Max_iter`` for ``l = 0 .. Max_iter−1``).

Leaders are elitist: after each evaluation the old alpha, beta, delta and the new pack
are merged and the three best (ties keep the older) become the new leaders. Positions
leaving the box are clipped to it.

Random numbers: a run draws ``n·d + 6·n·d·T`` doubles with ``rng.random``: first the
initial pack ``u`` (``(n, d)``, see ``wolfnav.optim.base``), then ``r1`` for all updates as
an array ``(T, 3, n, d)`` (update, leader, agent, dimension), then ``r2`` likewise. Runs
with more than ~half a million random numbers draw them in chunks of ``m`` updates
(``r1`` then ``r2`` per chunk), which bounds memory; ``m`` depends only on ``n``, ``d``
and ``T``, so results stay reproducible.

One implementation: the update (:func:`gwo_move`) and the leaders (:func:`first_leaders`,
:func:`merge_leaders`) are compiled loops, run by two short drivers: ``GWO._minimize``
calls a user's Python ``f`` between them, the swarm planner's compiled path calculation
(:func:`wolfnav.planners.swarm_step.plan_gwo`) eq (5). The schedules ``a_t`` and ``w(t)`` are
computed once per run by :func:`schedule` from eqs (11), (15) and (17)–(22).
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
    initial_pack,
)

__all__ = [
    "GWO",
    "MGWO",
    "MGWOA",
    "MGWOW",
    "control_parameter_cosine",
    "control_parameter_linear",
    "first_leaders",
    "gwo_move",
    "leader_weights",
    "merge_leaders",
    "schedule",
]

_THETA_MAX = math.acos(1.0 / 3.0)


def control_parameter_linear(t: float | np.ndarray, T: int) -> float | np.ndarray:
    """Classic control parameter, eq (11): ``a = 2 − 2·t/T`` (2 at ``t = 0``, 0 at ``t = T``)."""
    if np.ndim(t):
        return 2.0 - 2.0 * np.asarray(t, dtype=float) / T
    return 2.0 - 2.0 * t / T


def control_parameter_cosine(t: float | np.ndarray, T: int, k: float = 2.0) -> float | np.ndarray:
    """Adaptive control parameter, eq (15): ``a = 1 − cos((1 − t/T)^k · π)``.

    Falls from 2 (``t = 0``) to 0 (``t = T``) along a cosine curve; ``k`` (= 2 in the
    paper) sets how long ``a`` stays high (exploration) before it drops.
    """
    if np.ndim(t):
        return 1.0 - np.cos((1.0 - np.asarray(t, dtype=float) / T) ** k * np.pi)
    return 1.0 - math.cos((1.0 - t / T) ** k * math.pi)


def leader_weights(t: float | np.ndarray) -> np.ndarray:
    """Adaptive variable weights ``(wα, wβ, wδ)`` at iteration ``t``, eqs (17)–(22).

    ``θ = (2/π)·acos(1/3)·atan(t)``, ``φ = ½·atan(t)``, ``wα = cos θ``,
    ``wβ = ½·sin θ·cos φ``, ``wδ = 1 − wα − wβ`` (Gao & Zhao 2019, VW-GWO). The weights
    sum to 1, satisfy ``wα ≥ wβ ≥ wδ``, start at (1, 0, 0) and tend to (⅓, ⅓, ⅓). ``t``
    is the iteration counter itself, as in the paper, so the weights are close to equal
    after a few tens of iterations whatever ``n_iter`` is. Note ``wδ`` is slightly
    negative just after the start (−0.083 at ``t = 1``): the delta move is then
    extrapolated away from, not towards. Returns shape ``(3,)`` for a scalar ``t``,
    ``(..., 3)`` for an array.
    """
    at = np.arctan(np.asarray(t, dtype=float))
    theta = (2.0 / np.pi) * _THETA_MAX * at
    phi = 0.5 * at
    wa = np.cos(theta)
    wb = 0.5 * np.sin(theta) * np.cos(phi)
    return np.stack((wa, wb, 1.0 - wa - wb), axis=-1)


_SCHEDULES: dict[tuple[str, bool, float, int], np.ndarray] = {}


def schedule(control: str, adaptive: bool, k: float, T: int) -> np.ndarray:
    """The per-update ``(a_t, wα, wβ, wδ)`` of a run of ``T`` updates, ``(T, 4)``: ``a_t``
    by eq (11) (``control="linear"``) or eq (15) (``"cosine"``, exponent ``k``), the weights
    by eqs (17)–(22) (``adaptive``) or ⅓ each (eq 14). Cached (the planner asks every step)."""
    key = (control, adaptive, k, T)
    S = _SCHEDULES.get(key)
    if S is None:
        t = np.arange(T, dtype=float)
        a = (
            control_parameter_linear(t, T)
            if control == "linear"
            else control_parameter_cosine(t, T, k)
        )
        w = leader_weights(t) if adaptive else np.full((T, 3), 1.0 / 3.0)
        S = np.ascontiguousarray(np.column_stack((a, w)))
        if len(_SCHEDULES) >= 256:
            _SCHEDULES.clear()
        _SCHEDULES[key] = S
    return S


@jit
def gwo_move(
    X: np.ndarray,
    leaders: np.ndarray,
    r1: np.ndarray,
    r2: np.ndarray,
    at: np.ndarray,
    lo: np.ndarray,
    hi: np.ndarray,
) -> None:
    """One position update of the pack ``X`` ``(n, d)`` in place, eqs (7)–(14)/(16).

    ``leaders`` ``(3, d)`` are alpha, beta, delta; ``r1``, ``r2`` ``(3, n, d)`` the uniforms
    per leader, agent and dimension; ``at = (a, wα, wβ, wδ)`` the update's row of
    :func:`schedule`. New positions are clipped to the box ``[lo, hi]``.
    """
    a = at[0]
    for i in range(X.shape[0]):
        for j in range(X.shape[1]):
            x = X[i, j]
            new = 0.0
            for k in range(3):
                A = 2.0 * a * r1[k, i, j] - a  # eq (9)
                C = 2.0 * r2[k, i, j]  # eq (10)
                D = abs(C * leaders[k, j] - x)  # eq (12)
                new += at[1 + k] * (leaders[k, j] - A * D)  # eq (13), weighted: (14)/(16)
            X[i, j] = min(max(new, lo[j]), hi[j])


@jit
def first_leaders(X: np.ndarray, c: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """The pack's three best as alpha, beta, delta ``(3, d)`` and their costs (ties: the
    earlier agent, as a stable sort ranks them; ``c`` without NaN)."""
    leaders = np.empty((3, X.shape[1]))
    leader_costs = np.empty(3)
    taken = np.zeros(X.shape[0], dtype=np.bool_)
    for k in range(3):
        b = -1
        for i in range(X.shape[0]):
            if not taken[i] and (b < 0 or c[i] < c[b]):
                b = i
        taken[b] = True
        leader_costs[k] = c[b]
        for j in range(X.shape[1]):
            leaders[k, j] = X[b, j]
    return leaders, leader_costs


@jit
def merge_leaders(
    leaders: np.ndarray, leader_costs: np.ndarray, X: np.ndarray, c: np.ndarray
) -> None:
    """Elitist leaders: the three best of the current leaders and the pack ``X`` with costs
    ``c`` (no NaN), ties keeping the older, as a stable sort of leaders then pack ranks
    them. In place, in ``leaders`` and ``leader_costs``."""
    for i in range(X.shape[0]):
        p = 3
        while p > 0 and c[i] < leader_costs[p - 1]:
            p -= 1
        for q in range(2, p, -1):  # the leaders from p on step down a rank
            leader_costs[q] = leader_costs[q - 1]
            for j in range(X.shape[1]):
                leaders[q, j] = leaders[q - 1, j]
        if p < 3:
            leader_costs[p] = c[i]
            for j in range(X.shape[1]):
                leaders[p, j] = X[i, j]


class GWO(Optimizer):
    """Classic grey wolf optimizer: linear ``a`` (eq 11), equal leader weights (eq 14)."""

    name: ClassVar[str] = "gwo"
    min_agents: ClassVar[int] = 3
    _min_agents_why: ClassVar[str] = " (the pack needs alpha, beta and delta)"
    _control: ClassVar[str] = "linear"
    _adaptive: ClassVar[bool] = False

    def __init__(self) -> None:
        self._k = 2.0

    def schedule(self, T: int) -> np.ndarray:
        """This variant's ``(a_t, wα, wβ, wδ)`` for a run of ``T`` updates (:func:`schedule`)."""
        return schedule(self._control, self._adaptive, self._k, T)

    @staticmethod
    def draws(n: int, d: int) -> tuple[int, int]:
        """Uniforms of a run: ``n·d`` for the pack, then ``6·n·d`` per update (r1, r2)."""
        return n * d, 6 * n * d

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
        sched = self.schedule(T)
        u0, blocks, hist = self._uniforms(rng, *self.draws(n, d), T)
        X = initial_pack(u0, lo, hi, x0)
        leaders, leader_costs = first_leaders(X, evaluate(f, X, n))
        for t0, m, block in blocks:
            r = block.reshape(2, m, 3, n, d)  # r1 of the chunk's updates, then r2
            for j in range(m):
                gwo_move(X, leaders, r[0, j], r[1, j], sched[t0 + j], lo, hi)
                merge_leaders(leaders, leader_costs, X, evaluate(f, X, n))
                hist[t0 + j] = leader_costs[0]
        return self._result(n, T, leaders[0].copy(), float(leader_costs[0]), hist)


class MGWOA(GWO):
    """GWO with the adaptive (cosine) control parameter of eq (15) only."""

    name: ClassVar[str] = "mgwo-a"
    _control: ClassVar[str] = "cosine"

    def __init__(self, k: float = 2.0) -> None:
        if isinstance(k, bool):
            raise ParameterError(f"k must be a number > 0 (the paper uses k=2), got {k!r}")
        self._k = check_choice("k (eq 15 exponent, the paper uses 2)", k, 0.0, 100.0, open_lo=True)

    def params(self) -> dict[str, object]:
        """The hyper-parameters of this instance."""
        return {"k": self._k}


class MGWOW(GWO):
    """GWO with the adaptive variable leader weights of eqs (16)–(22) only."""

    name: ClassVar[str] = "mgwo-w"
    _adaptive: ClassVar[bool] = True


class MGWO(MGWOA):
    """The paper's method: cosine control parameter (eq 15) and variable weights (eq 16)."""

    name: ClassVar[str] = "mgwo"
    _adaptive: ClassVar[bool] = True
