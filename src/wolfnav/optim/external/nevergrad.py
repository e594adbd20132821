"""Nevergrad's optimizers (``nevergrad:CMA``) behind our ``minimize``, in batches.

Nevergrad's ask/tell interface runs with ``num_workers = n``: each round asks for ``n``
candidates, evaluates them with one vectorised call of the cost and tells the costs back,
until ``budget = n * (T + 1)`` evaluations are spent. Its parametrization (an array in the
box) draws from a ``RandomState`` seeded with an integer drawn from the run's generator.
The warm-start rows are ``suggest``-ed, so they are the first candidates asked; the rest
of the first round is nevergrad's own (its optimizers choose their initial points).
"""

from __future__ import annotations

import functools
import importlib
from collections.abc import Mapping
from typing import Any

import numpy as np

from wolfnav.optim.base import CostFunction, OptimizeResult
from wolfnav.optim.external.adapter import ExternalOptimizer, quiet
from wolfnav.optim.external.budget import Budget, library_seed, need

LIBRARY = "nevergrad"


@functools.cache
def _classes() -> dict[str, Any]:
    need(LIBRARY, "nevergrad:NAME")
    return dict(importlib.import_module("nevergrad.optimization").registry)


class NevergradOptimizer(ExternalOptimizer):
    """A nevergrad optimizer of its registry, e.g. ``NevergradOptimizer("CMA")``."""

    library = LIBRARY
    reserved = ("parametrization", "budget", "num_workers")
    min_agents = 1

    @classmethod
    def classes(cls) -> Mapping[str, Any]:
        """nevergrad's optimizer registry, by name."""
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
        p = importlib.import_module("nevergrad.parametrization.parameter")
        budget = Budget(f, n, T, lo.shape[0])
        param = p.Array(init=0.5 * (lo + hi), lower=lo, upper=hi)
        param.random_state = np.random.RandomState(library_seed(rng))
        try:
            with quiet():
                opt = self.target()(
                    parametrization=param, budget=budget.limit, num_workers=n, **self.hyper
                )
                for row in x0:
                    opt.suggest(row)
                while budget.left:
                    asked = [opt.ask() for _ in range(min(n, budget.left))]
                    costs = budget.rows(np.array([c.value for c in asked]))
                    for cand, cost in zip(asked, costs, strict=True):
                        opt.tell(cand, float(cost))
        except Exception as exc:
            raise budget.failure(self.name, exc) from None
        return budget.result(self.name)
