"""mealpy 3's optimizers (``mealpy:OriginalWOA``) behind our ``minimize``.

mealpy evaluates one agent per call, so the cost is called with one row at a time. The
initial pack is ours (:func:`~wolfnav.optim.base.initial_pack`: the same pack as our
optimizers at the same seed, the warm-start rows first), given as mealpy's
``starting_solutions``; mealpy's own generator is seeded with an integer drawn after it.

Budget: mealpy counts the initial pack as ``n`` evaluations, then spends a class-dependent
number per epoch (``n`` for GWO, about ``2n`` for ABC or TLO, one for SA). The number of
epochs is the budget's: ``ceil((n*T) / e)`` with ``e`` the evaluations one epoch of that
class spends at that pack size and dimension, raised while a dry run spends less than the
budget (both measured once per process on a dummy problem), so the algorithm's own
schedule spans its budget. mealpy's ``max_fe``
termination is set to ``n * (T + 1)`` and :class:`~wolfnav.optim.external.budget.Budget`
stops an epoch that would go over it.
"""

from __future__ import annotations

import contextlib
import functools
import io
import math
from collections.abc import Mapping
from typing import Any

import numpy as np

from wolfnav.optim.base import CostFunction, OptimizeResult
from wolfnav.optim.external.adapter import ExternalOptimizer, quiet
from wolfnav.optim.external.budget import Budget, Exhausted, need, start_and_seed

LIBRARY = "mealpy"
_MAX_EPOCHS = 100_000  # mealpy's own upper bound of epoch


@functools.cache
def _classes() -> dict[str, Any]:
    mealpy = need(LIBRARY, "mealpy:NAME")
    with contextlib.redirect_stdout(io.StringIO()):  # it prints when asked to be verbose
        return dict(mealpy.get_all_optimizers(verbose=False))


def _problem(lo: np.ndarray, hi: np.ndarray, cost: Any) -> Any:
    """A mealpy problem over the box whose objective is ``cost(x)`` (no check call)."""
    mealpy = need(LIBRARY, "mealpy:NAME")
    problem = mealpy.Problem(
        bounds=mealpy.FloatVar(lb=lo.tolist(), ub=hi.tolist()),
        minmax="min",
        log_to=None,
        obj_func=cost,
    )
    # mealpy calls the objective once on a random point to count its objectives unless
    # this is known: one objective, weight 1 (that call would spend one of the budget).
    problem._n_objs = 1
    problem.obj_weights = np.ones(1)
    return problem


def _spent(algorithm: str, params: tuple, n: int, d: int, epochs: int) -> int:
    """Evaluations ``epochs`` epochs of ``algorithm`` spend with ``n`` agents in ``d``
    dimensions, on the sphere in [-1, 1]^d (seed 0)."""
    calls = [0]

    def sphere(x: np.ndarray) -> float:
        calls[0] += 1
        return float(np.dot(x, x))

    model = _classes()[algorithm](epoch=epochs, pop_size=n, **dict(params))
    with quiet():
        model.solve(_problem(-np.ones(d), np.ones(d), sphere), seed=0)
    return calls[0]


@functools.cache
def _epochs(algorithm: str, params: tuple, n: int, T: int, d: int) -> int:
    """The epochs that spend the budget ``n * (T + 1)``: ``ceil(n T / e)`` with ``e`` the
    mean evaluations of two epochs, raised (at most three times) while a dry run of that
    many epochs spends less than the budget (a class whose first epochs spend more)."""
    per_epoch = max(1.0, (_spent(algorithm, params, n, d, 2) - n) / 2)
    epochs = max(1, math.ceil(n * T / per_epoch))
    for _ in range(3):
        used = _spent(algorithm, params, n, d, epochs) - n
        if used >= n * T or epochs >= _MAX_EPOCHS:
            break
        epochs = min(_MAX_EPOCHS, math.ceil(epochs * n * T / max(used, 1)))
    return epochs


class MealpyOptimizer(ExternalOptimizer):
    """A mealpy 3 optimizer class, e.g. ``MealpyOptimizer("OriginalWOA")``."""

    library = LIBRARY
    reserved = ("epoch", "pop_size")
    min_agents = 2

    @classmethod
    def classes(cls) -> Mapping[str, Any]:
        """Every optimizer class of mealpy, by class name."""
        return _classes()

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
        start, seed = start_and_seed(rng, lo, hi, n, x0)
        budget = Budget(f, n, T, d)
        try:
            with quiet():
                epochs = _epochs(self.algorithm, tuple(sorted(self.hyper.items())), n, T, d)
                model = self.target()(epoch=epochs, pop_size=n, **self.hyper)
                model.solve(
                    _problem(lo, hi, budget.one),
                    termination={"max_fe": budget.limit},
                    starting_solutions=start,
                    seed=seed,
                )
        except Exhausted:
            pass
        except Exception as exc:  # mealpy's checks of its parameters, or its failures
            raise budget.failure(self.name, exc) from None
        return budget.result(self.name)
