"""The compiled GWO-on-eq-(5) loop (``swarm_kernel``) gives GWO's own answer bit for bit."""

from __future__ import annotations

import copy

import numpy as np
import pytest

import wolfnav as wn
from wolfnav.optim import gwo, pso, wdo
from wolfnav.planners import cost_kernel, swarm
from wolfnav.planners import swarm_kernel as sk

pytestmark = pytest.mark.skipif(
    sk.GWO_EQ5 is None or cost_kernel.EQ5_FUSED is None,
    reason="the fused loop runs only with Numba and this machine's NumPy checked",
)
# (planner, optimizer class, the planner module's name of the loop, the cost's hook, its two
# forms)
OPTIMIZERS = [
    ("gwo", gwo.GWO, "GWO_EQ5", "gwo_iterations", sk.gwo_eq5_loops, sk.GWO_EQ5),
    ("gwo", gwo.GWO, "GWO_EQ5_RUN", "gwo_run", sk.gwo_eq5_run_loops, sk.GWO_EQ5_RUN),
    ("pso", pso.PSO, "PSO_EQ5", "pso_iterations", sk.pso_eq5_loops, sk.PSO_EQ5),
    ("pso", pso.PSO, "PSO_EQ5_RUN", "pso_run", sk.pso_eq5_run_loops, sk.PSO_EQ5_RUN),
    ("apso", pso.APSO, "APSO_EQ5", "apso_iterations", sk.apso_eq5_loops, sk.APSO_EQ5),
    ("apso", pso.APSO, "APSO_EQ5_RUN", "apso_run", sk.apso_eq5_run_loops, sk.APSO_EQ5_RUN),
    ("wdo", wdo.WDO, "WDO_EQ5", "wdo_iterations", sk.wdo_eq5_loops, sk.WDO_EQ5),
    ("wdo", wdo.WDO, "WDO_EQ5_RUN", "wdo_run", sk.wdo_eq5_run_loops, sk.WDO_EQ5_RUN),
]
CASES = [
    pytest.param(planner, cls, name, hook, loop, id=f"{hook}-{form}")
    for planner, cls, name, hook, plain, compiled in OPTIMIZERS
    for form, loop in (("python-loops", plain), ("compiled", compiled))
]
SCENARIOS = [
    ("paper-map4-trap", {}),
    ("paper-dynamic-obstacles", {}),
    ("paper-map5-maze", {"decide_speed": True, "n_agents": 7}),
]


@pytest.mark.parametrize(("planner", "cls", "name", "hook", "loop"), CASES)
@pytest.mark.parametrize(("scenario", "params"), SCENARIOS)
def test_fused_iterations_equal_the_optimizer(
    monkeypatch, planner, cls, name, hook, loop, scenario, params
):
    minimize = cls._minimize
    runs = []

    def twice(self, f, lo, hi, n, T, rng, x0):
        if not hasattr(f, hook):  # a step the fused cost does not take
            return minimize(self, f, lo, hi, n, T, rng, x0)
        plain = copy.deepcopy(rng)
        fused = minimize(self, f, lo, hi, n, T, rng, x0)
        want = minimize(self, lambda x: f(x), lo, hi, n, T, plain, x0)
        assert fused.x.tobytes() == want.x.tobytes() and fused.fun == want.fun
        assert fused.history.tobytes() == want.history.tobytes()
        assert rng.bit_generator.state == plain.bit_generator.state
        runs.append(fused.fun)
        return fused

    if hasattr(swarm, f"{name}_RUN"):  # the optimiser's own set-up, then the iterations
        monkeypatch.setattr(swarm, f"{name}_RUN", None)
    # Through minimize and the cost's hooks (the planner's own call of the run kernel is
    # tested against them in test_swarm.py).
    monkeypatch.setattr(swarm.SwarmPlanner, "_compiled_run", lambda self: None)
    monkeypatch.setattr(swarm, name, loop)
    monkeypatch.setattr(cls, "_minimize", twice)
    steps = 40 if loop.__class__.__name__ == "function" else 250
    if planner == "gwo" and scenario == "paper-map5-maze":
        planner = "mgwo-w"  # the adaptive weights and the cosine schedule
    wn.simulate(scenario, planner, seed=3, max_steps=steps, oracle=False, **params)
    assert len(runs) >= 0.8 * steps and np.isfinite(runs).any()


def test_a_pack_the_fused_cost_does_not_take_falls_back(monkeypatch):
    """A pack of 200 (beyond the fused cost's 128) runs GWO's own loop."""
    calls = []
    original = swarm.GWO_EQ5_STEP

    def counting(u, head, W, step):
        calls.append(step[8])  # the pack size
        return original(u, head, W, step)

    monkeypatch.setattr(swarm, "GWO_EQ5_STEP", counting)
    big = wn.simulate("paper-map2-narrow", "mgwo", seed=1, max_steps=5, oracle=False, n_agents=200)
    small = wn.simulate("paper-map2-narrow", "mgwo", seed=1, max_steps=5, oracle=False)
    assert big.metrics.steps == small.metrics.steps == 5 and set(calls) == {10}


@pytest.mark.parametrize("d", [1, 2])
def test_evolutionary_factor_and_state_are_apsos(d):
    """APSO's factor (NumPy's pairwise row sums, every pack size up to 128) and fuzzy state
    as the compiled loop computes them."""
    rng = np.random.default_rng(d)
    for n in [*range(2, 40), 64, 100, 127, 128]:
        X = rng.normal(0.0, rng.choice([1e-3, 1.0, 1e3]), (n, d))
        g = int(rng.integers(n))
        want = pso.evolutionary_factor(X, g)
        assert sk._evolutionary_factor(X, g) == want
        for previous in (1, 2, 3, 4):
            assert sk._classify(want, previous) == pso.classify_state(want, previous)
    for f in np.linspace(0.0, 1.0, 1001):
        for previous in (1, 2, 3, 4):
            assert sk._classify(f, previous) == pso.classify_state(f, previous)
