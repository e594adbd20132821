"""The swarm planner driven by another library's optimizer, by name."""

from __future__ import annotations

import pytest

from wolfnav import planners
from wolfnav.errors import ParameterError
from wolfnav.optim.external import MealpyOptimizer


def test_a_library_name_is_the_swarm_planner_with_that_optimizer() -> None:
    pytest.importorskip("mealpy", reason="needs the metaheuristics extra")
    planner = planners.make("mealpy:OriginalWOA", n_iter=5)
    assert isinstance(planner, planners.SwarmPlanner)
    assert isinstance(planner.optimizer, MealpyOptimizer)
    assert planner.name == "mealpy:OriginalWOA" and planner.n_iter == 5
    assert planner.optimizer_params == {"algorithm": "OriginalWOA"}
    assert planners.check_name("mealpy:OriginalWOA") == "mealpy:OriginalWOA"


def test_library_names_are_checked_when_made() -> None:
    pytest.importorskip("mealpy", reason="needs the metaheuristics extra")
    with pytest.raises(ParameterError, match=r"close matches: .*mealpy:OriginalWOA,"):
        planners.make("mealpy:OriginalWAO")
    with pytest.raises(ParameterError, match="mealpy:CLASS"):
        planners.check_name("mgwoo")
    with pytest.raises(ParameterError, match="has no parameter"):
        planners.make("mealpy:OriginalWOA", n_agentz=3)
