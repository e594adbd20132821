"""The optimizer interface: result object, base class, parameter checks, cost handling.

Every optimizer minimises ``f`` over a box with one vectorised call per population
evaluation: ``f`` takes the whole population ``(n, d)`` and returns ``(n,)`` costs, and is
called exactly ``n_iter + 1`` times (once for the initial pack, once per iteration), so
``n_evals == n_agents * (n_iter + 1)``.

Shared initial pack: every algorithm draws its random numbers for a run from the ``rng``
it is given, and the first ``n_agents * d`` doubles it draws are the initial population,
``lower + (upper - lower) * u`` with ``u`` of shape ``(n_agents, d)``, bit-for-bit what
``rng.uniform(lower, upper, size=(n_agents, d))`` returns. At a given seed every
algorithm therefore starts from the same pack, which is what makes paired statistics
over seeds fair.

Non-finite costs: NaN, ``+inf`` and ``-inf`` are all treated as ``+inf`` (the worst), so
they never reach ``res.x`` or ``res.fun`` while any finite cost has been seen.
"""

from __future__ import annotations

import inspect
import math
import operator
from abc import ABC, abstractmethod
from collections.abc import Callable, Iterator
from dataclasses import dataclass
from typing import Any, ClassVar

import numpy as np

from wolfnav._jit import jit
from wolfnav.errors import ParameterError

__all__ = [
    "CostFunction",
    "OptimizeResult",
    "Optimizer",
    "check_bounds",
    "check_x0",
    "evaluate",
    "initial_pack",
    "random_blocks",
]

CostFunction = Callable[[np.ndarray], Any]
"""``f(X)`` with ``X`` of shape ``(n, d)`` returns ``n`` costs (array-like of shape ``(n,)``)."""

_INF = math.inf


@dataclass(frozen=True, slots=True)
class OptimizeResult:
    """Outcome of one ``minimize`` run (shaped like ``scipy.optimize.OptimizeResult``).

    ``x`` is the best position found ``(d,)``, ``fun`` its cost, ``nit`` the number of
    iterations, ``n_evals`` the number of cost evaluations (``n_agents * (nit + 1)``) and
    ``history`` the best cost after each iteration ``(nit,)``, non-increasing.
    """

    x: np.ndarray
    fun: float
    nit: int
    n_evals: int
    history: np.ndarray
    algorithm: str


def _count(name: str, value: object, minimum: int, why: str) -> int:
    """A positive integer parameter (bools rejected), at least ``minimum``."""
    if isinstance(value, bool):
        raise ParameterError(f"{name} must be an integer >= {minimum}{why}, got {value!r}")
    try:
        ivalue = operator.index(value)  # type: ignore[arg-type]
    except TypeError:
        raise ParameterError(
            f"{name} must be an integer >= {minimum}{why}, got {value!r} "
            f"({type(value).__name__}); pass e.g. {name}=10"
        ) from None
    if ivalue < minimum:
        raise ParameterError(f"{name} must be an integer >= {minimum}{why}, got {ivalue}")
    return ivalue


def check_bounds(lower: object, upper: object) -> tuple[np.ndarray, np.ndarray]:
    """Validate the search box; returns float arrays ``(lo, hi)`` of shape ``(d,)``.

    ``lower`` and ``upper`` are array-likes of shape ``(d,)``; a scalar means ``d = 1``.
    Bounds must be finite with ``lower < upper`` in every dimension.
    """
    try:
        lo = np.asarray(lower, dtype=float)
        hi = np.asarray(upper, dtype=float)
    except (TypeError, ValueError):
        raise ParameterError(
            f"lower and upper must be numbers or 1-D arrays of numbers, got {lower!r} and "
            f"{upper!r}; pass e.g. lower=[-5, -5], upper=[5, 5]"
        ) from None
    if lo.ndim == 0:
        lo = lo.reshape(1)
    if hi.ndim == 0:
        hi = hi.reshape(1)
    lo, hi = np.ascontiguousarray(lo), np.ascontiguousarray(hi)
    if lo.ndim != 1 or hi.ndim != 1 or lo.shape != hi.shape or lo.shape[0] == 0:
        raise ParameterError(
            f"lower and upper must have the same shape (d,) with d >= 1, got shapes "
            f"{lo.shape} and {hi.shape}; pass one bound per dimension, e.g. "
            f"lower=np.full(d, -5.0), upper=np.full(d, 5.0)"
        )
    with np.errstate(over="ignore", invalid="ignore"):
        span = hi - lo
    if not (span.min() > 0.0 and span.max() < _INF):
        bad = np.flatnonzero(~((span > 0.0) & np.isfinite(span)))
        raise ParameterError(
            f"bounds must be finite with lower < upper in every dimension; dimension(s) "
            f"{bad.tolist()} have lower={lo[bad].tolist()}, upper={hi[bad].tolist()}"
        )
    return lo, hi


def check_x0(x0: object, lo: np.ndarray, hi: np.ndarray, n: int) -> np.ndarray:
    """Warm-start positions as a ``(k, d)`` array clipped into the box, ``k <= n``."""
    d = lo.shape[0]
    try:
        arr = np.array(x0, dtype=float, ndmin=1)
    except (TypeError, ValueError):
        raise ParameterError(f"x0 must be a (d,) or (k, d) array of numbers, got {x0!r}") from None
    if arr.ndim == 1:
        arr = arr.reshape(1, -1) if arr.shape[0] == d else arr.reshape(-1, 1)
    if arr.ndim != 2 or arr.shape[1] != d or not 1 <= arr.shape[0] <= n:
        raise ParameterError(
            f"x0 must have shape ({d},) or (k, {d}) with 1 <= k <= n_agents={n}, got shape "
            f"{np.shape(x0)}"
        )
    if not np.isfinite(arr).all():
        raise ParameterError("x0 must be finite; remove the NaN/inf rows or pass x0=None")
    return np.ascontiguousarray(np.minimum(np.maximum(arr, lo), hi))


@jit
def initial_pack(u: np.ndarray, lo: np.ndarray, hi: np.ndarray, x0: np.ndarray) -> np.ndarray:
    """The initial pack ``(n, d)`` from ``n*d`` uniforms ``u``: ``lo + (hi - lo) * u``, which
    is ``rng.uniform(lo, hi, size=(n, d))`` bit for bit, with the warm-start rows ``x0``
    ``(k, d)`` put first."""
    d = lo.shape[0]
    n = u.shape[0] // d
    X = np.empty((n, d))
    for i in range(n):
        for j in range(d):
            X[i, j] = x0[i, j] if i < x0.shape[0] else lo[j] + (hi[j] - lo[j]) * u[i * d + j]
    return X


# At most this many random doubles are held at once; longer runs draw them in chunks.
CHUNK_DOUBLES = 1 << 19


def random_blocks(
    rng: np.random.Generator, head: int, per_iter: int, T: int
) -> tuple[np.ndarray, Iterator[tuple[int, int, np.ndarray]]]:
    """All the uniforms of a run: ``head`` doubles, then ``per_iter`` per iteration.

    Returns the head and an iterator of ``(t0, m, block)`` chunks covering iterations
    ``t0 .. t0+m−1`` with ``block`` holding ``m·per_iter`` doubles. Small runs make a
    single ``rng.random`` call (what the swarm planner's compiled step draws); large ones
    draw chunk by chunk (lazily, in order), which bounds memory. The chunk length depends
    only on ``per_iter`` and ``T``.
    """
    m = max(1, min(T, CHUNK_DOUBLES // max(per_iter, 1)))
    if m == T:
        blk = rng.random(head + per_iter * T)
        return blk[:head], iter(((0, T, blk[head:]),))
    first = rng.random(head)

    def chunks() -> Iterator[tuple[int, int, np.ndarray]]:
        for t0 in range(0, T, m):
            mc = min(m, T - t0)
            yield t0, mc, rng.random(per_iter * mc)

    return first, chunks()


def _bad_costs(c: object, n: int) -> ParameterError:
    shape = np.shape(c) if not isinstance(c, np.ndarray) else c.shape
    return ParameterError(
        f"the cost function returned shape {shape}; it must return one cost per row of "
        f"the (n, d) population, shape ({n},)"
    )


def as_costs(c: object, n: int) -> np.ndarray:
    """``f``'s return value as a float array of shape ``(n,)`` (no copy if already one)."""
    try:
        arr = np.asarray(c, dtype=float)
    except (TypeError, ValueError):
        raise _bad_costs(c, n) from None
    if arr.shape != (n,):
        raise _bad_costs(arr, n)
    return arr


def evaluate(f: CostFunction, X: np.ndarray, n: int) -> np.ndarray:
    """Costs of the population ``X`` as a new ``(n,)`` float array, NaN/-inf -> +inf."""
    c = f(X)
    if type(c) is not np.ndarray or c.shape != (n,) or c.dtype != np.float64:
        c = as_costs(c, n)
    m = c.min()
    if m != m or m == -_INF:  # a NaN or -inf is present
        return np.where(c > -_INF, c, _INF)
    return c.copy()


def check_choice(name: str, value: float, lo: float, hi: float, *, open_lo: bool = False) -> float:
    """A real hyper-parameter in ``[lo, hi]`` (``(lo, hi]`` with ``open_lo``)."""
    if isinstance(value, bool):
        raise ParameterError(f"{name} must be a number, got {value!r}")
    try:
        v = float(value)
    except (TypeError, ValueError):
        raise ParameterError(f"{name} must be a number, got {value!r}") from None
    ok = (lo < v if open_lo else lo <= v) and v <= hi
    if not ok:
        left = "(" if open_lo else "["
        raise ParameterError(f"{name} must lie in {left}{lo}, {hi}], got {v!r}")
    return v


class Optimizer(ABC):
    """Base of every optimizer: checks the arguments, then runs ``_minimize``.

    Subclasses set ``name`` and ``min_agents`` and implement ``_minimize`` on validated
    inputs. Instances hold only hyper-parameters, so one instance can serve many runs.
    """

    name: ClassVar[str] = ""
    min_agents: ClassVar[int] = 2
    _min_agents_why: ClassVar[str] = ""

    def minimize(
        self,
        f: CostFunction,
        lower: object,
        upper: object,
        *,
        n_agents: int,
        n_iter: int,
        rng: np.random.Generator,
        x0: object = None,
    ) -> OptimizeResult:
        """Minimise ``f`` over the box ``[lower, upper]``.

        ``f`` maps the population ``(n_agents, d)`` to ``(n_agents,)`` costs and is called
        ``n_iter + 1`` times. It receives a view of the optimizer's working memory: it
        must neither modify nor keep it. ``x0`` (``(d,)`` or ``(k, d)``, ``k <=
        n_agents``) replaces the first rows of the initial pack after clipping into the
        box, so the result is never worse than ``f(x0)``.
        """
        if not callable(f):
            raise ParameterError(
                f"f must be callable (n, d) -> (n,), got {type(f).__name__}; pass a function"
            )
        if type(rng) is not np.random.Generator and not isinstance(rng, np.random.Generator):
            raise ParameterError(
                f"rng must be a numpy.random.Generator, got {type(rng).__name__}; pass "
                f"rng=numpy.random.default_rng(seed)"
            )
        lo, hi = check_bounds(lower, upper)
        n = n_agents
        if type(n) is not int or n < self.min_agents:
            n = _count("n_agents", n_agents, self.min_agents, self._min_agents_why)
        T = n_iter
        if type(T) is not int or T < 1:
            T = _count("n_iter", n_iter, 1, "")
        xw = np.empty((0, lo.shape[0])) if x0 is None else check_x0(x0, lo, hi, n)
        return self._minimize(f, lo, hi, n, T, rng, xw)

    @abstractmethod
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
        """Run on validated inputs (``lo``, ``hi`` float ``(d,)``; ``n``, ``T`` ints; ``x0``
        the warm-start rows ``(k, d)``, ``k = 0`` for none)."""

    def _result(
        self, n: int, T: int, x: np.ndarray, fun: float, hist: np.ndarray
    ) -> OptimizeResult:
        """The result of a run of ``T`` iterations of a pack of ``n``."""
        return OptimizeResult(
            x=x, fun=fun, nit=T, n_evals=n * (T + 1), history=hist, algorithm=self.name
        )

    def __repr__(self) -> str:
        params = ", ".join(f"{k}={v!r}" for k, v in self.params().items())
        return f"{type(self).__name__}({params})"

    def params(self) -> dict[str, object]:
        """The hyper-parameters of this instance (as passed to ``make``): by default the
        attributes named as the constructor's parameters."""
        names = inspect.signature(type(self).__init__).parameters
        return {k: getattr(self, k) for k in names if k != "self"}

    @staticmethod
    def _uniforms(
        rng: np.random.Generator, head: int, per_iter: int, T: int
    ) -> tuple[np.ndarray, Iterator[tuple[int, int, np.ndarray]], np.ndarray]:
        """A run's start: its uniforms (:func:`random_blocks` with the algorithm's counts,
        ``draws(n, d)`` of wolfnav's optimizers) and the empty history ``(T,)``."""
        first, blocks = random_blocks(rng, head, per_iter, T)
        return first, blocks, np.empty(T)
