"""Other libraries' optimizers behind our minimize: names, budget, determinism, messages."""

from __future__ import annotations

import sys

import numpy as np
import pytest

from wolfnav import optim
from wolfnav.errors import ParameterError


def shifted_sphere(X: np.ndarray) -> np.ndarray:
    return ((X - np.array([1.3, -0.7])) ** 2).sum(axis=1)


class Counting:
    """Counts the rows the optimizer asked to evaluate, over all calls."""

    def __init__(self) -> None:
        self.rows = 0
        self.calls = 0

    def __call__(self, X: np.ndarray) -> np.ndarray:
        self.calls += 1
        self.rows += X.shape[0]
        return shifted_sphere(X)


# One optimizer per library that converges on a smooth bowl, with the worst distance to
# the optimum measured over seeds 0-4 at 20 agents x 30 iterations: mealpy OriginalGWO
# 3.2e-3, niapy GreyWolfOptimizer 4.1e-3, nevergrad CMA 6.5e-6 (the box is 10 wide).
CONVERGING = {
    "mealpy:OriginalGWO": 0.03,
    "niapy:GreyWolfOptimizer": 0.04,
    "nevergrad:CMA": 1e-4,
}
SOME = ["mealpy:OriginalWOA", "mealpy:OriginalABC", "niapy:DifferentialEvolution", "nevergrad:PSO"]


def library(name: str) -> None:
    pytest.importorskip(name.partition(":")[0], reason=f"{name} needs the metaheuristics extra")


@pytest.mark.parametrize("name", list(CONVERGING))
def test_reaches_the_optimum_of_a_bowl(name: str) -> None:
    library(name)
    opt = optim.make(name)
    for seed in range(5):
        res = opt.minimize(
            shifted_sphere, [-5, -5], [5, 5], n_agents=20, n_iter=30,
            rng=np.random.default_rng(seed),
        )  # fmt: skip
        assert np.hypot(*(res.x - [1.3, -0.7])) < CONVERGING[name], (name, seed, res.x)
        assert res.fun == pytest.approx(float(shifted_sphere(res.x[None])[0]))
        assert res.history.shape == (30,) and np.all(np.diff(res.history) <= 0)


@pytest.mark.parametrize("name", [*CONVERGING, *SOME])
@pytest.mark.parametrize(("n", "T"), [(10, 10), (7, 3)])
def test_spends_exactly_our_budget(name: str, n: int, T: int) -> None:
    library(name)
    native = optim.make("mgwo").minimize(
        shifted_sphere, [-5, -5], [5, 5], n_agents=n, n_iter=T, rng=np.random.default_rng(0)
    )
    f = Counting()
    res = optim.make(name).minimize(
        f, [-5, -5], [5, 5], n_agents=n, n_iter=T, rng=np.random.default_rng(0)
    )
    assert f.rows == res.n_evals == native.n_evals == n * (T + 1)
    assert res.nit == T and res.algorithm == name


@pytest.mark.parametrize("name", [*CONVERGING, *SOME])
def test_same_seed_same_result(name: str) -> None:
    library(name)
    opt = optim.make(name)

    def run(seed: int) -> np.ndarray:
        res = opt.minimize(
            shifted_sphere, [-5, -5], [5, 5], n_agents=10, n_iter=10,
            rng=np.random.default_rng(seed),
        )  # fmt: skip
        return np.concatenate([res.x, res.history])

    assert np.array_equal(run(3), run(3))
    assert not np.array_equal(run(3), run(4))


@pytest.mark.parametrize("name", [*CONVERGING, "mealpy:OriginalWOA"])
def test_warm_start_is_never_lost(name: str) -> None:
    library(name)
    best = np.array([1.3, -0.7])
    for seed in range(3):
        res = optim.make(name).minimize(
            shifted_sphere, [-5, -5], [5, 5], n_agents=10, n_iter=2,
            rng=np.random.default_rng(seed), x0=best,
        )  # fmt: skip
        assert res.fun == 0.0 and np.array_equal(res.x, best)


def test_nevergrad_asks_in_batches_of_the_pack() -> None:
    library("nevergrad:CMA")
    f = Counting()
    optim.make("nevergrad:CMA").minimize(
        f, [-5, -5], [5, 5], n_agents=10, n_iter=10, rng=np.random.default_rng(0)
    )
    assert f.calls == 11 and f.rows == 110


@pytest.mark.parametrize(
    ("name", "close"),
    [
        ("mealpy:OriginalWoa", None),  # the case is forgiven when unambiguous
        ("mealpy:OrignalWOA", "mealpy:OriginalWOA"),
        ("niapy:GreyWolfOptimiser", "niapy:GreyWolfOptimizer"),
        ("nevergrad:CMAA", "nevergrad:CMA"),
    ],
)
def test_unknown_names_list_close_matches(name: str, close: str | None) -> None:
    library(name)
    if close is None:
        assert optim.make(name).name == "mealpy:OriginalWOA"
        return
    with pytest.raises(ParameterError, match="close matches") as err:
        optim.make(name)
    assert close in str(err.value) and "\n" not in str(err.value)


def test_parameters_are_checked_against_the_library_class() -> None:
    library("mealpy:OriginalWOA")
    assert optim.make("mealpy:OriginalGWO").params() == {"algorithm": "OriginalGWO"}
    assert optim.make("mealpy:OriginalDE", wf=0.5).params()["wf"] == 0.5
    with pytest.raises(ParameterError, match="no parameter"):
        optim.make("mealpy:OriginalWOA", wf=0.5)
    with pytest.raises(ParameterError, match="set by wolfnav"):
        optim.make("mealpy:OriginalWOA", pop_size=50)
    with pytest.raises(ParameterError, match="leave out algorithm"):
        optim.make("mealpy:OriginalWOA", algorithm="OriginalGWO")


@pytest.mark.parametrize("name", ["mealpy:OriginalWOA", "niapy:GreyWolfOptimizer", "nevergrad:CMA"])
def test_missing_library_names_the_extra(name: str, monkeypatch: pytest.MonkeyPatch) -> None:
    lib = name.partition(":")[0]
    monkeypatch.setitem(sys.modules, lib, None)  # what an absent package looks like to import
    with pytest.raises(optim.external.MissingLibrary) as err:
        optim.make(name)
    assert str(err.value) == f"{name} needs {lib}: pip install 'wolfnav[metaheuristics]'"
    assert isinstance(err.value, ParameterError)


def test_bad_external_names() -> None:
    for name in ("mealpy:", "mealpy: "):
        with pytest.raises(ParameterError, match="mealpy:CLASS"):
            optim.make(name)
    with pytest.raises(ParameterError, match="mealpy:CLASS"):
        optim.make("scipy:minimize")  # not an adapter's library: an unknown native name


def test_a_library_failure_is_one_line_and_the_cost_s_own_error_passes() -> None:
    library("mealpy:OriginalBSO")
    with pytest.raises(optim.external.LibraryFailure) as err:  # it wants at least 10 agents
        optim.make("mealpy:OriginalBSO").minimize(
            shifted_sphere, [-5, -5], [5, 5], n_agents=4, n_iter=3, rng=np.random.default_rng(0)
        )
    assert str(err.value).startswith("mealpy:OriginalBSO failed on this problem: ")
    assert "\n" not in str(err.value)

    def broken(X: np.ndarray) -> np.ndarray:
        raise ZeroDivisionError("the cost's own bug")

    for name in CONVERGING:
        library(name)
        with pytest.raises(ZeroDivisionError, match="own bug"):
            optim.make(name).minimize(
                broken, [-5, -5], [5, 5], n_agents=10, n_iter=3, rng=np.random.default_rng(0)
            )
