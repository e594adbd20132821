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

Speed: the planner solves a 1-D, 10 × 10 problem every control step, so the fixed cost
per iteration is what matters. All random numbers are drawn up front, schedules are
cached per ``(variant, T)``, and the iteration is seven numpy calls on small contiguous
arrays plus the leader merge (see ``GWO._minimize``).
"""

from __future__ import annotations

import math
from typing import ClassVar

import numpy as np

from wolfnav.errors import ParameterError
from wolfnav.optim.base import (
    CostFunction,
    Optimizer,
    OptimizeResult,
    RunSpec,
    as_costs,
    check_choice,
    drawn_at_once,
    initial_population,
    random_blocks,
    sanitize,
    single_block,
)
from wolfnav.optim.gwo_kernel import CLIP, MERGE_LEADERS, PACK_MOVES

__all__ = [
    "GWO",
    "MGWO",
    "MGWOA",
    "MGWOW",
    "control_parameter_cosine",
    "control_parameter_linear",
    "leader_weights",
]

_INF = math.inf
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


def _schedule(control: str, adaptive: bool, k: float, T: int) -> np.ndarray:
    """Cached ``_make_schedule`` (a plain dict lookup: the cache is hit every control step)."""
    key = (control, adaptive, k, T)
    W = _SCHEDULES.get(key)
    if W is None:
        if len(_SCHEDULES) >= 256:
            _SCHEDULES.clear()
        W = _SCHEDULES[key] = _make_schedule(control, adaptive, k, T)
    return W


def _make_schedule(control: str, adaptive: bool, k: float, T: int) -> np.ndarray:
    """Per-update combination weights ``(T, 3, 6)``, read-only.

    Row ``W[t, i] = (w(t), −2·a_t·w(t))`` for every ``i``: applied to the stacked
    ``[X_leader (3 slabs); (r1 − ½)·D (3 slabs)]`` it gives
    ``Σ_k w_k·(X_k − A_k·D_k)`` with ``A_k = 2a_t·(r1 − ½)`` (eqs 9, 13, 14/16), and the
    three identical rows write the new pack into all three slabs of the tiled array.
    """
    t = np.arange(T, dtype=float)
    a = control_parameter_linear(t, T) if control == "linear" else control_parameter_cosine(t, T, k)
    w = leader_weights(t) if adaptive else np.full((T, 3), 1.0 / 3.0)
    row = np.concatenate((w, -2.0 * np.asarray(a)[:, None] * w), axis=1)
    W = np.repeat(row[:, None, :], 3, axis=1)
    W.setflags(write=False)
    return W


class GWO(Optimizer):
    """Classic grey wolf optimizer: linear ``a`` (eq 11), equal leader weights (eq 14)."""

    name: ClassVar[str] = "gwo"
    min_agents: ClassVar[int] = 3
    _min_agents_why: ClassVar[str] = " (the pack needs alpha, beta and delta)"
    _control: ClassVar[str] = "linear"
    _adaptive: ClassVar[bool] = False

    def __init__(self) -> None:
        self._k = 2.0

    def run_spec(self, n: int, T: int, d: int) -> RunSpec | None:
        """The run of ``_minimize``'s ``gwo_run`` hook: ``n*d`` uniforms for the pack, then
        ``6*n*d`` per iteration, and the per-update weights ``W``."""
        nd = n * d
        if MERGE_LEADERS is None or not drawn_at_once(6 * nd, T):
            return None
        return RunSpec("gwo_run", nd, 6 * nd, _schedule(self._control, self._adaptive, self._k, T))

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
        Wt = _schedule(self._control, self._adaptive, self._k, T)
        per_iter = 3 * nd  # r1 (or r2) doubles per update
        u0, blocks = random_blocks(rng, nd, 2 * per_iter, T)
        # A cost function may carry a compiled whole run with itself inlined (``gwo_run``,
        # e.g. the swarm planner's eq (5)) for a run drawn in one block; None when it cannot.
        run = getattr(f, "gwo_run", None) if MERGE_LEADERS is not None else None
        if run is not None:
            whole, blocks = single_block(blocks, T)
            done = None if whole is None else run(u0, whole, lo, hi, x0, Wt)
            if done is not None:
                return self._result(n, T, *done)

        # Working memory, laid out so that every hot operation is one numpy call on
        # same-shape contiguous arrays (numpy's fastest path, no broadcasting):
        # - Z holds the leaders Q[:3] (alpha, beta, delta) right before the pack X = Q[3:],
        #   and the pack is tiled three times (XX, one slab per leader);
        # - B stacks the tiled leaders LL (leader k repeated over the agents) on top of
        #   (r1 − ½)·D, so the single product Wt[t] @ B = Σ_k w_k·(X_k − A_k·D_k) is
        #   eq (14) / (16), written to all three slabs of XX at once.
        Z = np.empty(3 * d + 3 * nd)
        Q = Z[: 3 * d + nd].reshape(n + 3, d)
        XX = Z[3 * d :].reshape(3, n, d)
        XX2 = XX.reshape(3, nd)
        X = Q[3:]  # == XX[0]: the pack, (n, d), C-contiguous, what f receives
        B = np.empty((6, n, d))
        LL = B[:3]
        tmp = B[3:]
        B2 = B.reshape(6, nd)
        LO = np.empty((3, n, d))
        HI = np.empty((3, n, d))
        if d == 1:
            lo0 = lo.item(0)
            hi0 = hi.item(0)
            np.multiply(u0.reshape(n, 1), hi0 - lo0, out=X)
            np.add(X, lo0, out=X)  # = rng.uniform(lo, hi, (n, 1)), bit for bit
            LO.fill(lo0)
            HI.fill(hi0)
        else:
            X[:] = initial_population(u0, lo, hi, n, None)
            LO[:] = lo
            HI[:] = hi
        if x0 is not None:
            X[: x0.shape[0]] = x0
        XX[1:] = X

        cb = np.empty(n + 3)  # costs of Q's rows
        c = as_costs(f(X), n)
        o = c.argsort(kind="stable")[:3]
        lc = c.take(o).tolist()
        if not (lc[0] > -_INF and lc[2] == lc[2]):  # NaN or -inf among the best
            c = sanitize(c)
            o = c.argsort(kind="stable")[:3]
            lc = c.take(o).tolist()
        Q3 = Q[:3]
        Q3b = Q[:3, None, :]  # leaders broadcast over the agents
        cb3 = cb[:3]
        X.take(o, axis=0, out=Q3)
        cb3[:] = lc
        LL[:] = Q3b
        best = lc[0]
        hist = np.empty(T)
        # A cost function may carry a compiled run of these iterations with itself inlined
        # (``gwo_iterations``, e.g. the swarm planner's eq (5)); it returns None when it
        # cannot take this problem.
        iterate = getattr(f, "gwo_iterations", None) if MERGE_LEADERS is not None else None

        moves, clip, merge = PACK_MOVES, CLIP, MERGE_LEADERS
        top3 = np.empty(3, dtype=np.intp)
        mul = np.multiply
        sub = np.subtract
        absolute = np.absolute
        dot = np.dot
        maximum = np.maximum
        minimum = np.minimum
        ndarray = np.ndarray
        f64 = np.float64
        shp = (n,)
        for c0, mc, R in blocks:
            H = R[: per_iter * mc].reshape(mc, 3, n, d)
            C = R[per_iter * mc :].reshape(mc, 3, n, d)
            H -= 0.5  # A = 2a·(r1 − ½), eq (9): the factor 2a is in Wt
            C += C  # C = 2·r2, eq (10)
            if iterate is not None:
                done = iterate(H, C, Wt[c0 : c0 + mc], B, XX, LO, HI, Q, cb, top3, hist[c0:], best)
                if done is not None:
                    best = done
                    continue
                iterate = None
            t = c0
            for Hj, Cj, Wj in zip(H, C, Wt[c0 : c0 + mc], strict=True):
                if merge is not None:  # the same steps, compiled (gwo_kernel)
                    moves(Cj, LL, XX, Hj, tmp)
                    dot(Wj, B2, out=XX2)
                    clip(XX, LO, HI)
                    c = f(X)
                    if type(c) is not ndarray or c.shape != shp or c.dtype != f64:
                        c = as_costs(c, n)
                    if merge(cb, c, Q, LL, top3):
                        best = cb.item(0)
                    hist[t] = best
                    t += 1
                    continue
                mul(Cj, LL, tmp)
                sub(tmp, XX, tmp)
                absolute(tmp, tmp)  # D, eq (12)
                mul(tmp, Hj, tmp)
                dot(Wj, B2, out=XX2)  # Σ w_k (X_k − A_k·D_k), eqs (13)-(14) / (16)
                maximum(XX, LO, out=XX)
                minimum(XX, HI, out=XX)
                c = f(X)
                if type(c) is not ndarray or c.shape != shp or c.dtype != f64:
                    c = as_costs(c, n)
                cb[3:] = c
                o = cb.argsort(kind="stable")
                if o[2] != 2:  # somebody beat delta: merge leaders and pack
                    top = o[:3]
                    i0, _, i2 = top.tolist()
                    v0 = cb.item(i0)
                    v2 = cb.item(i2)
                    if not (v0 > -_INF and v2 == v2):  # NaN/-inf among the best
                        cb[3:] = sanitize(c)
                        o = cb.argsort(kind="stable")
                        top = o[:3]
                        v0 = cb.item(int(o[0]))
                    cb.take(top, out=cb3)  # take buffers its output: aliasing is safe
                    Q.take(top, axis=0, out=Q3)
                    LL[:] = Q3b
                    best = v0
                hist[t] = best
                t += 1
        return self._result(n, T, Q[0].copy(), best, hist)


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
