"""NiaPy's optimizers (``niapy:GreyWolfOptimizer``) behind our ``minimize``.

NiaPy evaluates one solution per call, through its ``Task``, which stops the run at
``max_evals = n * (T + 1)`` (its algorithms' schedules, e.g. GWO's ``a``, are driven by
that count). The initial pack is ours (the same pack as our optimizers at the same seed,
warm-start rows first) for every class that builds its population with NiaPy's standard
initialisation; a class with its own keeps it, and then the warm start is not used.
NiaPy's generator is seeded with an integer drawn from the run's generator.
"""

from __future__ import annotations

import functools
import importlib
from collections.abc import Callable, Mapping
from typing import Any

import numpy as np

from wolfnav.errors import ParameterError
from wolfnav.optim.base import CostFunction, OptimizeResult
from wolfnav.optim.external.adapter import ExternalOptimizer, quiet
from wolfnav.optim.external.budget import Budget, Exhausted, need, start_and_seed

LIBRARY = "niapy"
_GROUPS = ("basic", "modified", "other")


@functools.cache
def _classes() -> dict[str, Any]:
    base = need(LIBRARY, "niapy:NAME")
    algorithm = importlib.import_module("niapy.algorithms").Algorithm
    found: dict[str, Any] = {}
    for group in _GROUPS:
        module = importlib.import_module(f"{base.__name__}.algorithms.{group}")
        for name in getattr(module, "__all__", ()):
            obj = getattr(module, name, None)
            if isinstance(obj, type) and issubclass(obj, algorithm):
                found[name] = obj
    return found


@functools.cache
def _problem_class() -> type:
    problems = importlib.import_module("niapy.problems")

    class CostProblem(problems.Problem):  # type: ignore[misc,name-defined]
        """A box problem whose objective is a Python function of one point."""

        def __init__(self, lo: np.ndarray, hi: np.ndarray, cost: Callable) -> None:
            super().__init__(dimension=lo.shape[0], lower=lo, upper=hi)
            self.cost = cost

        def _evaluate(self, x: np.ndarray) -> float:
            return self.cost(x)

    return CostProblem


def _starter(start: np.ndarray) -> Callable[..., tuple[np.ndarray, np.ndarray]]:
    """NiaPy's initialisation function returning ``start`` as the population (rows as
    arrays, or as the class's individuals)."""

    def init(task: Any, population_size: int, rng: Any, individual_type: Any = None, **_: Any):
        if individual_type is None:
            pop = start.copy()
            return pop, np.array([task.eval(x) for x in pop])
        pop = np.empty(start.shape[0], dtype=object)
        for i, x in enumerate(start):
            pop[i] = individual_type(x=x.copy(), task=task, rng=rng, e=True)
        return pop, np.array([ind.f for ind in pop])

    return init


class NiapyOptimizer(ExternalOptimizer):
    """A NiaPy algorithm class, e.g. ``NiapyOptimizer("GreyWolfOptimizer")``."""

    library = LIBRARY
    reserved = ("population_size", "seed", "initialization_function", "callbacks")
    min_agents = 2

    @classmethod
    def classes(cls) -> Mapping[str, Any]:
        """Every algorithm class of niapy.algorithms.basic, .modified and .other."""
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
        task_cls = importlib.import_module("niapy.task").Task
        standard = importlib.import_module("niapy.algorithms.algorithm")
        try:
            algo = self.target()(population_size=n, seed=seed, **self.hyper)
        except (TypeError, ValueError) as exc:
            raise ParameterError(f"{self.name}: {exc}") from None
        own = (standard.default_numpy_init, standard.default_individual_init)
        if algo.initialization_function in own and getattr(algo, "population_size", n) == n:
            algo.initialization_function = _starter(start)
        task = task_cls(problem=_problem_class()(lo, hi, budget.one), max_evals=budget.limit)
        try:
            with quiet():
                algo.run(task)
            # Outside the main process NiaPy keeps an exception instead of raising it.
            kept = getattr(algo, "exception", None)
            if kept is not None:
                raise kept
        except Exhausted:
            pass
        except Exception as exc:
            raise budget.failure(self.name, exc) from None
        return budget.result(self.name)
