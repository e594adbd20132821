"""``Planner.params``: every registered planner reports all its parameters, defaults
included, as plain JSON; with a spec, the values that ``reset`` derives are the ones it uses."""

from __future__ import annotations

import inspect
import json

import numpy as np
import pytest

from wolfnav.errors import ParameterError
from wolfnav.planners import Action, Planner, available, make
from wolfnav.sim import planner_spec, simulate
from wolfnav.world import load_scenario

# The registry's factories fix the optimizer of the swarm planners: not a make() parameter.
FIXED = ("optimizer",)


def constructor_defaults(planner: Planner) -> dict[str, object]:
    sig = inspect.signature(type(planner).__init__)
    return {
        name: p.default
        for name, p in sig.parameters.items()
        if name != "self" and p.kind in (p.KEYWORD_ONLY, p.POSITIONAL_OR_KEYWORD)
    }


def json_round_trip(value):
    return json.loads(json.dumps(value, allow_nan=False))


@pytest.mark.parametrize("name", available())
def test_params_are_every_constructor_parameter_as_plain_json(name):
    planner = make(name)
    params = planner.params()
    defaults = constructor_defaults(planner)
    assert set(params) == set(defaults)
    assert json_round_trip(params) == params
    if name == "mgwo-euclid":  # the registry's one fixed parameter
        defaults["goal_metric"] = "euclidean"
    for key, default in defaults.items():
        if default is not None and key not in FIXED:
            assert params[key] == default, key  # defaults included, as given
    # The values rebuild the same planner, through make() and through the class.
    again = make(name, **{k: v for k, v in params.items() if k not in FIXED})
    assert again.params() == params
    assert type(planner)(**params).params() == params


@pytest.mark.parametrize("name", available())
def test_with_a_spec_every_derived_default_is_resolved(name, spec):
    planner = make(name)
    given, resolved = planner.params(), planner.params(spec)
    assert set(resolved) == set(given) and json_round_trip(resolved) == resolved
    assert all(value is not None for value in resolved.values()), resolved
    assert {k: v for k, v in resolved.items() if given[k] is not None} == {
        k: v for k, v in given.items() if v is not None
    }


@pytest.mark.parametrize("name", available())
def test_the_resolved_values_are_the_ones_an_episode_uses(name):
    """Passing every resolved value explicitly drives the same trajectory bit for bit."""
    scenario = load_scenario("paper-map3-local-minima")
    default = simulate(scenario, name, seed=2, max_steps=60, oracle=False)
    resolved = default.planner_params
    assert resolved == make(name).params(planner_spec(scenario))
    explicit = {k: v for k, v in resolved.items() if k not in FIXED}
    again = simulate(scenario, name, seed=2, max_steps=60, oracle=False, **explicit)
    assert np.array_equal(default.trajectory, again.trajectory)
    assert again.planner_params == resolved


def test_an_override_shows_up_validated_beside_the_defaults(spec):
    params = make("mgwo", n_agents=np.int64(20), alpha_goal=2, optimizer_params={"k": 3}).params()
    assert params["n_agents"] == 20 and type(params["n_agents"]) is int
    assert params["alpha_goal"] == 2.0 and type(params["alpha_goal"]) is float
    assert params["optimizer_params"] == {"k": 3.0} and params["n_iter"] == 10
    assert make("pso").params()["optimizer_params"]["w_start"] == 0.9  # the optimizer's own
    assert make("mgwo-euclid").params()["goal_metric"] == "euclidean"
    resolved = make("dstar-lite", lookahead=4.0).params(spec)
    assert resolved["lookahead"] == 4.0 and resolved["safety_margin"] == pytest.approx(0.1)


def test_a_subclass_that_keeps_a_parameter_elsewhere_is_told_how_to_fix_it():
    class Hidden(Planner):
        def __init__(self, gain: float = 1.0) -> None:
            self._gain = gain

        def reset(self, spec, rng):
            pass

        def act(self, obs):
            return Action(0.0, 0.0)

    with pytest.raises(ParameterError, match=r"'gain' under another name; store it as self\.gain"):
        Hidden().params()


def test_a_planner_object_that_is_not_a_planner_records_none():
    class Duck:
        name = "duck"

        def reset(self, spec, rng):
            pass

        def act(self, obs):
            return Action(0.5, 0.0)

        def sensed_points(self):
            return np.empty((0, 2))

    result = simulate("paper-map1-free", Duck(), max_steps=5, oracle=False)
    assert result.planner_params is None and result.to_dict()["planner_params"] is None
