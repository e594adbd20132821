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

import itertools
import math
import operator
from abc import ABC, abstractmethod
from collections.abc import Callable, Iterator
from dataclasses import dataclass
from typing import Any, ClassVar, NamedTuple

import numpy as np

from wolfnav.errors import ParameterError

__all__ = [
    "CostFunction",
    "OptimizeResult",
    "Optimizer",
    "RunSpec",
    "check_bounds",
    "check_x0",
    "evaluate",
    "initial_population",
    "random_blocks",
    "tile",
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


class RunSpec(NamedTuple):
    """How an optimizer hands a whole run to a cost function's compiled run hook (``hook``,
    e.g. ``f.gwo_run``; see the optimizers' ``_minimize``): all of its ``head + per_iter *
    T`` uniforms drawn by one ``rng.random`` call, the first ``head`` for the start, and the
    optimizer's parameters ``params`` in the form the hook takes them.

    A caller that holds such a hook's kernel itself (the swarm planner's eq (5)) runs it with
    these draws and parameters, which is the optimizer's run without its Python around it.
    (A named tuple: the planner asks for one every control step.)
    """

    hook: str
    head: int
    per_iter: int
    params: Any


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


_SCALAR_BOUNDS: dict[tuple[float, float], tuple[np.ndarray, np.ndarray]] = {}


def _scalar_bounds(lower: float, upper: float) -> tuple[np.ndarray, np.ndarray]:
    """Read-only ``(1,)`` bound arrays for scalar bounds, cached (the planner's hot path)."""
    key = (lower, upper)
    pair = _SCALAR_BOUNDS.get(key)
    if pair is None:
        try:
            ok = lower < upper and math.isfinite(float(upper) - float(lower))
        except OverflowError:
            ok = False
        if not ok:
            raise ParameterError(
                f"bounds must be finite with lower < upper, got lower={lower!r}, upper={upper!r}"
            )
        lo = np.array([float(lower)])
        hi = np.array([float(upper)])
        lo.setflags(write=False)
        hi.setflags(write=False)
        if len(_SCALAR_BOUNDS) >= 1024:
            _SCALAR_BOUNDS.clear()
        pair = _SCALAR_BOUNDS[key] = (lo, hi)
    return pair


def check_bounds(lower: object, upper: object) -> tuple[np.ndarray, np.ndarray]:
    """Validate the search box; returns float arrays ``(lo, hi)`` of shape ``(d,)``.

    ``lower`` and ``upper`` are array-likes of shape ``(d,)``; a scalar means ``d = 1``.
    Bounds must be finite with ``lower < upper`` in every dimension.
    """
    tl = type(lower)
    if (tl is float or tl is int) and (type(upper) is float or type(upper) is int):
        return _scalar_bounds(lower, upper)  # type: ignore[arg-type]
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
    if lo.ndim != 1 or hi.ndim != 1 or lo.shape != hi.shape or lo.shape[0] == 0:
        raise ParameterError(
            f"lower and upper must have the same shape (d,) with d >= 1, got shapes "
            f"{lo.shape} and {hi.shape}; pass one bound per dimension, e.g. "
            f"lower=np.full(d, -5.0), upper=np.full(d, 5.0)"
        )
    if lo.shape[0] <= 4:  # the planner's case: cheaper in Python than two reductions
        ok = all(a < b and b - a < _INF for a, b in zip(lo.tolist(), hi.tolist(), strict=True))
    else:
        span = hi - lo
        ok = bool(span.min() > 0.0 and span.max() < _INF)
    if not ok:
        with np.errstate(over="ignore", invalid="ignore"):
            span = hi - lo
        bad = np.flatnonzero(~((span > 0.0) & np.isfinite(span)))
        raise ParameterError(
            f"bounds must be finite with lower < upper in every dimension; dimension(s) "
            f"{bad.tolist()} have lower={lo[bad].tolist()}, upper={hi[bad].tolist()}"
        )
    return lo, hi


def check_x0(x0: object, lo: np.ndarray, hi: np.ndarray, n: int) -> np.ndarray:
    """Warm-start positions as a ``(k, d)`` array clipped into the box, ``k <= n``."""
    d = lo.shape[0]
    if type(x0) is np.ndarray and x0.shape == lo.shape and x0.dtype == np.float64 and d <= 16:
        row = x0.tolist()  # the planner's warm start: one point, checked in Python
        if not all(math.isfinite(v) for v in row):
            raise ParameterError("x0 must be finite; remove the NaN/inf rows or pass x0=None")
        los = lo.tolist()
        his = hi.tolist()
        return np.array([[min(max(v, a), b) for v, a, b in zip(row, los, his, strict=True)]])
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
    if arr.size <= 16:  # the planner's warm start: one heading, cheaper in Python
        los = lo.tolist()
        his = hi.tolist()
        rows = arr.tolist()
        if not all(math.isfinite(v) for row in rows for v in row):
            raise ParameterError("x0 must be finite; remove the NaN/inf rows or pass x0=None")
        return np.array(
            [[min(max(v, a), b) for v, a, b in zip(row, los, his, strict=True)] for row in rows]
        )
    if not np.isfinite(arr).all():
        raise ParameterError("x0 must be finite; remove the NaN/inf rows or pass x0=None")
    np.maximum(arr, lo, out=arr)
    np.minimum(arr, hi, out=arr)
    return arr


def initial_population(
    u: np.ndarray, lo: np.ndarray, hi: np.ndarray, n: int, x0: np.ndarray | None
) -> np.ndarray:
    """The initial pack ``(n, d)`` from ``n*d`` uniforms, warm-start rows put first.

    ``lo + (hi - lo) * u`` reproduces ``rng.uniform(lo, hi, size=(n, d))`` exactly.
    """
    X = lo + (hi - lo) * u.reshape(n, lo.shape[0])
    if x0 is not None:
        X[: x0.shape[0]] = x0
    return X


# At most this many random doubles are held at once; longer runs draw them in chunks.
CHUNK_DOUBLES = 1 << 19


def _chunk_iterations(per_iter: int, T: int) -> int:
    """How many iterations' uniforms :func:`random_blocks` draws at once."""
    return max(1, min(T, CHUNK_DOUBLES // max(per_iter, 1)))


def drawn_at_once(per_iter: int, T: int) -> bool:
    """Whether :func:`random_blocks` draws a run of ``T`` iterations in a single call
    (:func:`_chunk_iterations` is ``T``, written out: asked every control step)."""
    return 1 <= T <= max(1, CHUNK_DOUBLES // max(per_iter, 1))


def random_blocks(
    rng: np.random.Generator, head: int, per_iter: int, T: int
) -> tuple[np.ndarray, Iterator[tuple[int, int, np.ndarray]]]:
    """All the uniforms of a run: ``head`` doubles, then ``per_iter`` per iteration.

    Returns the head and an iterator of ``(t0, m, block)`` chunks covering iterations
    ``t0 .. t0+m−1`` with ``block`` holding ``m·per_iter`` doubles. Small runs make a
    single ``rng.random`` call; large ones draw chunk by chunk (lazily, in order), which
    bounds memory. The chunk length depends only on ``per_iter`` and ``T``.
    """
    m = _chunk_iterations(per_iter, T)
    if m == T:
        blk = rng.random(head + per_iter * T)
        return blk[:head], iter(((0, T, blk[head:]),))
    first = rng.random(head)

    def chunks() -> Iterator[tuple[int, int, np.ndarray]]:
        for t0 in range(0, T, m):
            mc = min(m, T - t0)
            yield t0, mc, rng.random(per_iter * mc)

    return first, chunks()


def single_block(
    blocks: Iterator[tuple[int, int, np.ndarray]], T: int
) -> tuple[np.ndarray | None, Iterator[tuple[int, int, np.ndarray]]]:
    """The block of a run of ``T`` iterations drawn in one piece (None when it was drawn in
    chunks), and the blocks to iterate over when that block is not used up."""
    first = next(blocks)
    return (first[2] if first[1] == T else None), itertools.chain((first,), blocks)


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


def sanitize(c: np.ndarray) -> np.ndarray:
    """A copy of ``c`` with NaN and ``-inf`` replaced by ``+inf`` (the worst cost)."""
    return np.where(c > -_INF, c, _INF)


def evaluate(f: CostFunction, X: np.ndarray, n: int, copy: bool = True) -> np.ndarray:
    """Costs of the population ``X`` as a ``(n,)`` float array, NaN/-inf -> +inf.

    With ``copy=False`` the array may be ``f``'s own return value (which may even be a view
    of ``X``): use it before ``X`` changes.
    """
    c = f(X)
    if type(c) is not np.ndarray or c.shape != (n,) or c.dtype != np.float64:
        c = as_costs(c, n)
    m = c.min()
    if m != m or m == -_INF:  # a NaN or -inf is present
        return sanitize(c)
    return c.copy() if copy else c


def tile(v: np.ndarray, n: int) -> np.ndarray:
    """``v`` (``(d,)``) repeated as ``n`` rows, contiguous: same-shape operands are numpy's
    fast path, which matters for the small populations of the planner."""
    out = np.empty((n, v.shape[0]))
    out[:] = v
    return out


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
    settings_version: int = 0

    def __setattr__(self, name: str, value: object) -> None:
        """Set an attribute and count it in ``settings_version``: what caches a run
        description of these settings (the swarm planner's compiled step) checks."""
        object.__setattr__(self, name, value)
        object.__setattr__(self, "settings_version", self.settings_version + 1)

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
        xw = None if x0 is None else check_x0(x0, lo, hi, n)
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
        x0: np.ndarray | None,
    ) -> OptimizeResult:
        """Run on validated inputs (``lo``, ``hi`` float ``(d,)``; ``n``, ``T`` ints)."""

    def run_spec(self, n: int, T: int, d: int) -> RunSpec | None:
        """How this optimizer hands a run of a pack of ``n`` over ``T`` iterations in ``d``
        dimensions to a cost function's compiled run hook (:class:`RunSpec`), or None when
        it would not (no such hook, no compiled kernels, or uniforms drawn in chunks)."""
        return None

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
        """The hyper-parameters of this instance (as passed to ``make``)."""
        return {}
