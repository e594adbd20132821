"""wolfnav: online path planning of mobile robots with the adaptive grey wolf optimizer.

The main entry points are re-exported here and imported on first use, so that
``import wolfnav`` stays cheap::

    import wolfnav as wn
    scenario = wn.load_scenario("paper-map3-local-minima")
    result = wn.simulate(scenario, planner="mgwo", seed=0)
"""

from __future__ import annotations

import importlib
from typing import Any

from wolfnav.errors import MapError, ParameterError, ScenarioError, WolfnavError

__version__ = "0.1.0"

_LAZY = {
    "load_scenario": "wolfnav.world",
    "list_scenarios": "wolfnav.world",
    "Scenario": "wolfnav.world",
    "simulate": "wolfnav.sim",
    "EpisodeResult": "wolfnav.sim",
}
# Subpackages reachable as attributes (``wn.planners.available()``), imported on first use.
_SUBPACKAGES = ("bench", "envs", "optim", "planners", "robot", "sensing", "sim", "viz", "world")

__all__ = [
    "EpisodeResult",
    "MapError",
    "ParameterError",
    "Scenario",
    "ScenarioError",
    "WolfnavError",
    "__version__",
    "list_scenarios",
    "load_scenario",
    "simulate",
]


def __getattr__(name: str) -> Any:
    if name in _SUBPACKAGES:
        return importlib.import_module(f"wolfnav.{name}")
    module = _LAZY.get(name)
    if module is None:
        raise AttributeError(f"module 'wolfnav' has no attribute {name!r}")
    return getattr(importlib.import_module(module), name)


def __dir__() -> list[str]:
    """The public names, the lazily imported entry points and subpackages included."""
    return sorted({*__all__, *_SUBPACKAGES, "errors"})
