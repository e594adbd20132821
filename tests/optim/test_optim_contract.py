"""The interface contract every optimizer keeps (all seven algorithms)."""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from wolfnav.errors import ParameterError
from wolfnav.optim import OptimizeResult, available, make
from wolfnav.optim.functions import get_function

ALL = available()


def test_available_names() -> None:
    assert ALL == ("gwo", "mgwo-a", "mgwo-w", "mgwo", "pso", "apso", "wdo")


class Counting:
    """Cost wrapper: counts calls, keeps copies of the populations it saw."""

    def __init__(self, f) -> None:
        self.f = f
        self.calls: list[np.ndarray] = []

    def __call__(self, X: np.ndarray) -> np.ndarray:
        self.calls.append(np.array(X, copy=True))
        return self.f(X)


def sphere(X: np.ndarray) -> np.ndarray:
    return (X * X).sum(axis=1)


# 5-D sphere on [-100, 100]^5, 20 agents x 100 iterations. Measured worst final cost over
# seeds 0..19: gwo 4.9e-15, mgwo-a 2.5e-8, mgwo-w 2.1e-14, mgwo 1.5e-6, pso 6.0e-3,
# apso 7.8e-9, wdo 7.0e-6 (the start is ~1e4). Tolerances sit 10-200x above those.
SPHERE_TOL = {
    "gwo": 1e-12,
    "mgwo-a": 1e-6,
    "mgwo-w": 1e-12,
    "mgwo": 1e-4,
    "pso": 5e-2,
    "apso": 1e-6,
    "wdo": 1e-4,
}


@pytest.mark.parametrize("name", ALL)
def test_five_d_sphere_reaches_measured_tolerance(name: str) -> None:
    f = get_function("sphere", 5)
    opt = make(name)
    for seed in range(5):
        res = opt.minimize(
            f, f.lower, f.upper, n_agents=20, n_iter=100, rng=np.random.default_rng(seed)
        )
        assert res.fun < SPHERE_TOL[name]
        assert np.all(np.abs(res.x) < 1.0)


@pytest.mark.parametrize("name", ALL)
def test_same_seed_bit_identical(name: str) -> None:
    f = get_function("rastrigin", 4)
    opt = make(name)
    runs = [
        opt.minimize(f, f.lower, f.upper, n_agents=7, n_iter=30, rng=np.random.default_rng(9))
        for _ in range(2)
    ]
    assert np.array_equal(runs[0].x, runs[1].x)
    assert runs[0].fun == runs[1].fun
    assert np.array_equal(runs[0].history, runs[1].history)
    other = opt.minimize(f, f.lower, f.upper, n_agents=7, n_iter=30, rng=np.random.default_rng(10))
    assert not np.array_equal(other.history, runs[0].history)


@pytest.mark.parametrize("name", ALL)
def test_result_fields_and_evaluation_contract(name: str) -> None:
    f = Counting(sphere)
    n, T = 6, 13
    res = make(name).minimize(
        f, [-3, -2, -1], [1, 2, 3], n_agents=n, n_iter=T, rng=np.random.default_rng(1)
    )
    assert isinstance(res, OptimizeResult)
    assert len(f.calls) == T + 1
    assert all(c.shape == (n, 3) for c in f.calls)
    assert res.n_evals == n * (T + 1) == sum(c.shape[0] for c in f.calls)
    assert res.nit == T and res.algorithm == name
    assert res.x.shape == (3,) and isinstance(res.fun, float)
    assert res.history.shape == (T,)
    assert np.all(np.diff(res.history) <= 0)
    assert res.history[-1] == res.fun
    assert res.fun == pytest.approx(float(sphere(res.x[None])[0]), rel=1e-12, abs=1e-300)
    best_seen = min(float(sphere(c).min()) for c in f.calls)
    assert res.fun == pytest.approx(best_seen, rel=1e-12, abs=1e-300)
    with pytest.raises(dataclasses.FrozenInstanceError):
        res.fun = 0.0  # type: ignore[misc]


@pytest.mark.parametrize("name", ALL)
@pytest.mark.parametrize(
    ("lo", "hi"),
    [([-1.0, 10.0, -300.0], [2.0, 11.0, 5.0]), ([-0.3], [2.9]), ([-7.0] * 4, [7.0] * 4)],
)
def test_every_algorithm_starts_from_the_same_pack(name: str, lo, hi) -> None:
    lo, hi = np.array(lo), np.array(hi)
    f = Counting(sphere)
    make(name).minimize(f, lo, hi, n_agents=9, n_iter=2, rng=np.random.default_rng(33))
    expected = np.random.default_rng(33).uniform(lo, hi, size=(9, lo.size))
    assert np.array_equal(f.calls[0], expected)
    if lo.size == 1:  # scalar bounds give the same pack
        g = Counting(sphere)
        make(name).minimize(g, -0.3, 2.9, n_agents=9, n_iter=2, rng=np.random.default_rng(33))
        assert np.array_equal(g.calls[0], expected)


@pytest.mark.parametrize("name", ALL)
def test_warm_start_is_honoured(name: str) -> None:
    f = get_function("rosenbrock", 4)
    x0 = np.full(4, 1.001)  # next to the optimum at (1, 1, 1, 1)
    f0 = float(f(x0[None])[0])
    rec = Counting(f)
    res = make(name).minimize(
        rec, f.lower, f.upper, n_agents=8, n_iter=5, rng=np.random.default_rng(0), x0=x0
    )
    assert np.array_equal(rec.calls[0][0], x0)
    assert res.fun <= f0
    # Several rows, one outside the box (clipped in).
    rows = np.array([[1.0, 1.0, 1.0, 1.0], [100.0, 0.0, 0.0, 0.0]])
    rec = Counting(f)
    res = make(name).minimize(
        rec, f.lower, f.upper, n_agents=8, n_iter=3, rng=np.random.default_rng(0), x0=rows
    )
    assert np.array_equal(rec.calls[0][:2], [[1.0, 1.0, 1.0, 1.0], [30.0, 0.0, 0.0, 0.0]])
    assert res.fun == 0.0


@pytest.mark.parametrize("name", ALL)
def test_one_dimensional_warm_start_of_several_headings(name: str) -> None:
    rec = Counting(lambda X: (X[:, 0] - 1.3) ** 2)
    res = make(name).minimize(
        rec, -5.0, 5.0, n_agents=5, n_iter=2, rng=np.random.default_rng(0), x0=[1.3, 0.2, 9.0]
    )
    assert np.array_equal(rec.calls[0][:3, 0], [1.3, 0.2, 5.0])
    assert res.fun == 0.0 and res.x[0] == 1.3


@st.composite
def boxes(draw):
    d = draw(st.integers(1, 4))
    lo = np.array(draw(st.lists(st.floats(-1e3, 1e3), min_size=d, max_size=d)))
    width = np.array(draw(st.lists(st.floats(1e-3, 1e3), min_size=d, max_size=d)))
    return lo, lo + width


@pytest.mark.parametrize("name", ALL)
@settings(max_examples=25, deadline=None)
@given(box=boxes(), n=st.integers(3, 8), T=st.integers(1, 12), seed=st.integers(0, 2**32 - 1))
def test_bounds_always_respected(name, box, n, T, seed) -> None:
    lo, hi = box
    target = hi + 10.0 * (hi - lo)  # optimum outside the box: everything pushes outwards
    rec = Counting(lambda X: ((X - target) ** 2).sum(axis=1))
    res = make(name).minimize(rec, lo, hi, n_agents=n, n_iter=T, rng=np.random.default_rng(seed))
    for X in rec.calls:
        assert np.all(X >= lo) and np.all(X <= hi)
    assert np.all(res.x >= lo) and np.all(res.x <= hi)


@pytest.mark.parametrize("name", ALL)
def test_nan_and_infinite_costs_are_worst(name: str) -> None:
    def holes(X: np.ndarray) -> np.ndarray:
        c = sphere(X)
        c[X[:, 0] > 0.5] = np.nan
        c[X[:, 1] > 0.5] = -np.inf
        c[X[:, 2] > 0.5] = np.inf
        return c

    res = make(name).minimize(
        holes, [-2] * 3, [2] * 3, n_agents=10, n_iter=30, rng=np.random.default_rng(4)
    )
    assert math.isfinite(res.fun) and np.all(np.isfinite(res.x))
    assert np.all(np.isfinite(res.history))
    assert np.all(res.x <= 0.5)
    assert res.fun == pytest.approx(float(sphere(res.x[None])[0]))


@pytest.mark.parametrize("name", ALL)
def test_all_nan_costs_give_infinite_fun_never_nan(name: str) -> None:
    res = make(name).minimize(
        lambda X: np.full(X.shape[0], np.nan),
        [0, 0],
        [1, 1],
        n_agents=5,
        n_iter=3,
        rng=np.random.default_rng(0),
    )
    assert res.fun == math.inf
    assert np.all(np.isfinite(res.x)) and np.all(res.history == math.inf)


@pytest.mark.parametrize("name", ALL)
def test_list_costs_accepted(name: str) -> None:
    res = make(name).minimize(
        lambda X: [float(v) for v in sphere(X)],
        [-1, -1],
        [1, 1],
        n_agents=5,
        n_iter=3,
        rng=np.random.default_rng(0),
    )
    assert math.isfinite(res.fun)


@pytest.mark.parametrize("name", ALL)
@pytest.mark.parametrize(
    "bad",
    [
        lambda X: sphere(X)[:, None],  # (n, 1)
        lambda X: float(sphere(X).sum()),  # scalar
        lambda X: sphere(X)[:-1],  # (n - 1,)
        lambda X: "cost",  # not numbers
    ],
)
def test_wrong_shape_from_f_raises(name: str, bad) -> None:
    with pytest.raises(ParameterError, match="shape"):
        make(name).minimize(
            bad, [-1, -1], [1, 1], n_agents=5, n_iter=3, rng=np.random.default_rng(0)
        )


def test_wrong_shape_later_in_the_run_raises() -> None:
    calls = []

    def flaky(X):
        calls.append(1)
        return sphere(X) if len(calls) < 3 else sphere(X)[:2]

    for name in ALL:
        calls.clear()
        with pytest.raises(ParameterError, match="shape"):
            make(name).minimize(
                flaky, [-1, -1], [1, 1], n_agents=5, n_iter=5, rng=np.random.default_rng(0)
            )


GOOD = {"n_agents": 5, "n_iter": 3}


@pytest.mark.parametrize("name", ALL)
@pytest.mark.parametrize(
    ("lower", "upper", "kwargs", "match"),
    [
        ([1, 0], [0, 1], {}, "lower < upper"),
        ([0, 0], [0, 1], {}, "lower < upper"),
        ([0, np.nan], [1, 1], {}, "finite"),
        ([0, -np.inf], [1, 1], {}, "finite"),
        (-1e308, 1e308, {}, "finite"),
        (0.0, math.inf, {}, "finite"),
        ([0, 0], [1, 1, 1], {}, "same shape"),
        ([[0, 0]], [[1, 1]], {}, "same shape"),
        ([], [], {}, "same shape"),
        ("a", "b", {}, "numbers"),
        ([0, 0], [1, 1], {"n_agents": 0}, "n_agents"),
        ([0, 0], [1, 1], {"n_agents": 1}, "n_agents"),
        ([0, 0], [1, 1], {"n_agents": 2.5}, "n_agents"),
        ([0, 0], [1, 1], {"n_agents": True}, "n_agents"),
        ([0, 0], [1, 1], {"n_agents": "10"}, "n_agents"),
        ([0, 0], [1, 1], {"n_iter": 0}, "n_iter"),
        ([0, 0], [1, 1], {"n_iter": -3}, "n_iter"),
        ([0, 0], [1, 1], {"n_iter": 1.5}, "n_iter"),
        ([0, 0], [1, 1], {"rng": 42}, "Generator"),
        ([0, 0], [1, 1], {"rng": np.random.RandomState(0)}, "Generator"),
        ([0, 0], [1, 1], {"rng": None}, "Generator"),
        ([0, 0], [1, 1], {"x0": [0.5, 0.5, 0.5]}, "x0"),
        ([0, 0], [1, 1], {"x0": np.zeros((6, 2))}, "x0"),
        ([0, 0], [1, 1], {"x0": [np.nan, 0.5]}, "x0"),
        ([0, 0], [1, 1], {"x0": np.array([0.5, np.inf])}, "x0"),
        ([0, 0], [1, 1], {"x0": "here"}, "x0"),
    ],
)
def test_bad_arguments_raise_parameter_error(name, lower, upper, kwargs, match) -> None:
    args = {**GOOD, "rng": np.random.default_rng(0), **kwargs}
    with pytest.raises(ParameterError, match=match):
        make(name).minimize(sphere, lower, upper, **args)


@pytest.mark.parametrize("name", ["gwo", "mgwo-a", "mgwo-w", "mgwo"])
def test_wolves_need_three_agents(name: str) -> None:
    with pytest.raises(ParameterError, match="alpha, beta and delta"):
        make(name).minimize(sphere, [0], [1], n_agents=2, n_iter=3, rng=np.random.default_rng(0))
    make(name).minimize(sphere, [0], [1], n_agents=3, n_iter=3, rng=np.random.default_rng(0))


@pytest.mark.parametrize("name", ["pso", "apso", "wdo"])
def test_swarms_work_with_two_agents(name: str) -> None:
    res = make(name).minimize(sphere, [-1], [1], n_agents=2, n_iter=5, rng=np.random.default_rng(0))
    assert math.isfinite(res.fun)


def test_f_must_be_callable() -> None:
    with pytest.raises(ParameterError, match="callable"):
        make("gwo").minimize(None, [0], [1], n_agents=5, n_iter=3, rng=np.random.default_rng(0))  # type: ignore[arg-type]


def test_make_unknown_name_suggests() -> None:
    with pytest.raises(ParameterError, match="did you mean 'mgwo'") as exc:
        make("mgwoo")
    for name in ALL:
        assert name in str(exc.value)
    with pytest.raises(ParameterError, match="Valid names"):
        make("simulated-annealing")
    with pytest.raises(ParameterError):
        make(3)  # type: ignore[arg-type]
    assert make(" MGWO ").name == "mgwo"


@pytest.mark.parametrize(
    ("name", "params", "match"),
    [
        ("gwo", {"k": 2}, "no parameter"),
        ("mgwo", {"alpha": 1}, "valid parameters: k"),
        ("mgwo", {"k": 0}, "k"),
        ("mgwo-a", {"k": -1.0}, "k"),
        ("mgwo-a", {"k": "two"}, "k"),
        ("mgwo-a", {"k": True}, "k"),
        ("pso", {"c1": -1}, "c1"),
        ("pso", {"w_start": 3}, "w_start"),
        ("pso", {"v_max": 0}, "v_max"),
        ("apso", {"delta_min": 0.2, "delta_max": 0.1}, "delta_max"),
        ("apso", {"sigma_max": 0.05, "sigma_min": 0.1}, "sigma_max"),
        ("apso", {"c_start": 3.0}, "c_start"),
        ("wdo", {"max_v": 0}, "max_v"),
        ("wdo", {"alpha": 1.5}, "alpha"),
        ("wdo", {"rt": float("nan")}, "rt"),
    ],
)
def test_bad_hyper_parameters(name, params, match) -> None:
    with pytest.raises(ParameterError, match=match):
        make(name, **params)


def test_good_hyper_parameters_are_used() -> None:
    assert make("mgwo", k=3).params() == {"k": 3.0}
    assert make("pso", c1=1.5).params()["c1"] == 1.5
    assert make("wdo", rt=2).params()["rt"] == 2.0
    assert "APSO(" in repr(make("apso"))


@pytest.mark.parametrize("name", ALL)
def test_chunked_random_draws_keep_the_contract(name: str, monkeypatch: pytest.MonkeyPatch) -> None:
    """Long runs draw their random numbers chunk by chunk; force that on a short run."""
    import wolfnav.optim.base as base

    f = get_function("ackley", 3)
    plain = make(name).minimize(
        f, f.lower, f.upper, n_agents=6, n_iter=20, rng=np.random.default_rng(2)
    )
    monkeypatch.setattr(base, "CHUNK_DOUBLES", 200)  # a few iterations per chunk
    runs = []
    for _ in range(2):
        rec = Counting(f)
        runs.append(
            make(name).minimize(
                rec, f.lower, f.upper, n_agents=6, n_iter=20, rng=np.random.default_rng(2)
            )
        )
        assert len(rec.calls) == 21
        assert np.array_equal(
            rec.calls[0], np.random.default_rng(2).uniform(f.lower, f.upper, (6, 3))
        )
        assert all(np.all((c >= f.lower) & (c <= f.upper)) for c in rec.calls)
    assert np.array_equal(runs[0].history, runs[1].history)
    assert runs[0].history.shape == plain.history.shape
    assert np.all(np.diff(runs[0].history) <= 0)


@pytest.mark.parametrize("name", ["gwo", "mgwo", "mgwo-a", "mgwo-w", "pso", "apso", "wdo"])
@pytest.mark.parametrize(("n", "T", "d"), [(10, 10, 1), (7, 3, 2), (3, 1, 1)])
def test_draws_are_what_minimize_draws(name, n, T, d):
    """``draws(n, d)`` counts the uniforms of a run (the swarm planner draws them itself and
    must leave the generator where minimize would)."""
    opt = make(name)
    head, per_iter = opt.draws(n, d)
    ran, drawn = np.random.default_rng(3), np.random.default_rng(3)
    opt.minimize(
        lambda x: (x * x).sum(axis=1), [-1.0] * d, [1.0] * d, n_agents=n, n_iter=T, rng=ran
    )
    drawn.random(head + per_iter * T)
    assert ran.bit_generator.state == drawn.bit_generator.state
