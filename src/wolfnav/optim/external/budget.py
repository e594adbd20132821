"""What every adapter shares: the evaluation budget, counted and enforced, and the result.

A library sees eq (5) (or any cost) through :class:`Budget`: it counts the calls actually
made, keeps the best point, records the best cost after every ``n`` evaluations (the
history of one of our iterations) and stops the library with :class:`Exhausted` when it
asks for more than ``n * (T + 1)`` evaluations, the budget of wolfnav's optimizers. The
libraries' own termination (mealpy's ``max_fe``, niapy's ``max_evals``, nevergrad's
``budget``) is set to the same number; the counter is the backstop for a library that
checks it only at the end of an epoch.
"""

from __future__ import annotations

import importlib
import math
from types import ModuleType

import numpy as np

from wolfnav.errors import ParameterError
from wolfnav.optim.base import CostFunction, OptimizeResult, evaluate, initial_pack

EXTRA = "metaheuristics"


class Exhausted(Exception):
    """Raised into a library's loop when it asks for an evaluation over the budget."""


class MissingLibrary(ParameterError):
    """An external optimizer was asked for and its library is not installed."""


class LibraryFailure(ParameterError):
    """A library's optimizer raised on a problem (its own checks of the pack size or the
    dimension, or a bug of the library): the cost function was not at fault."""


def need(library: str, name: str) -> ModuleType:
    """Import ``library`` for the optimizer ``name``, or say which extra installs it."""
    try:
        return importlib.import_module(library)
    except ImportError:
        raise MissingLibrary(f"{name} needs {library}: pip install 'wolfnav[{EXTRA}]'") from None


class Budget:
    """The cost ``f`` of a run with ``n`` agents and ``T`` iterations, as the library calls it.

    ``rows(X)`` evaluates a batch ``(k, d)``, ``one(x)`` a single point ``(d,)``; both count
    and raise :class:`Exhausted` once ``limit = n * (T + 1)`` evaluations are spent.
    """

    def __init__(self, f: CostFunction, n: int, T: int, d: int) -> None:
        self.f, self.n, self.T = f, n, T
        self.limit = n * (T + 1)
        self.used = 0
        self.x = np.full(d, np.nan)
        self.fun = math.inf
        self._after: list[float] = []  # best cost after n*(t+2) evaluations, t = 0..T-1
        self.cost_raised = False

    @property
    def left(self) -> int:
        """Evaluations still allowed."""
        return self.limit - self.used

    def rows(self, X: np.ndarray) -> np.ndarray:
        """Costs of the batch ``X`` ``(k, d)``, ``k <= left`` (NaN and -inf read as +inf)."""
        X = np.ascontiguousarray(X, dtype=float)
        k = X.shape[0]
        if k > self.left:
            raise Exhausted
        try:
            costs = evaluate(self.f, X, k)
        except BaseException:
            self.cost_raised = True
            raise
        for i in range(k):
            self._seen(X[i], float(costs[i]))
        return costs

    def one(self, x: np.ndarray) -> float:
        """The cost of one point ``(d,)``."""
        return float(self.rows(np.asarray(x, dtype=float).reshape(1, -1))[0])

    def _seen(self, x: np.ndarray, cost: float) -> None:
        self.used += 1
        if cost < self.fun or not np.isfinite(self.x[0]):
            self.fun = cost
            self.x = x.copy()
        if self.used > self.n and (self.used - self.n) % self.n == 0:
            self._after.append(self.fun)

    def failure(self, name: str, exc: BaseException) -> BaseException:
        """What to raise for ``exc`` from the library's run: the cost's own exception as it
        is, the library's as a one-line :class:`LibraryFailure`."""
        if self.cost_raised or isinstance(exc, KeyboardInterrupt | SystemExit):
            return exc
        return LibraryFailure(f"{name} failed on this problem: {type(exc).__name__}: {exc}")

    def result(self, algorithm: str) -> OptimizeResult:
        """The best point seen, ``n_evals`` the calls made and the history per ``n`` calls.

        ``nit`` is ``T`` (the nominal iterations); a library that stopped short leaves the
        rest of the history at its last best cost.
        """
        hist = np.full(self.T, self.fun)
        done = self._after[: self.T]
        hist[: len(done)] = done
        return OptimizeResult(
            x=self.x, fun=self.fun, nit=self.T, n_evals=self.used, history=hist, algorithm=algorithm
        )


def library_seed(rng: np.random.Generator) -> int:
    """An integer seed for a library, drawn from the run's generator."""
    return int(rng.integers(2**31 - 1))


def start_and_seed(
    rng: np.random.Generator, lo: np.ndarray, hi: np.ndarray, n: int, x0: np.ndarray
) -> tuple[np.ndarray, int]:
    """Our initial pack of ``n`` (the warm start ``x0`` first), the pack our optimizers
    start from at this seed, and then the library's seed, drawn in that order."""
    start = initial_pack(rng.random(n * lo.shape[0]), lo, hi, x0)
    return start, library_seed(rng)
