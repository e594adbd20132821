"""The former home of ``World``, the specs and the loader, kept for the imports of other
packages; the code lives in :mod:`~wolfnav.world.world`, :mod:`~wolfnav.world.specs`,
:mod:`~wolfnav.world.parse` and :mod:`~wolfnav.world.load`."""

from __future__ import annotations

from wolfnav.world.load import BUILTIN_DIR, list_scenarios, load_scenario
from wolfnav.world.parse import scenario_from_dict
from wolfnav.world.specs import (
    MAX_BEAMS,
    MAX_SENSOR_RANGE,
    MAX_STEPS,
    MIN_RADIUS,
    GoalSpec,
    RobotSpec,
    Scenario,
    ScenRef,
    SensorSpec,
    SimSpec,
    goal_leaves_bounds,
)
from wolfnav.world.world import Obstacle, World

__all__ = [
    "BUILTIN_DIR",
    "MAX_BEAMS",
    "MAX_SENSOR_RANGE",
    "MAX_STEPS",
    "MIN_RADIUS",
    "GoalSpec",
    "Obstacle",
    "RobotSpec",
    "ScenRef",
    "Scenario",
    "SensorSpec",
    "SimSpec",
    "World",
    "goal_leaves_bounds",
    "list_scenarios",
    "load_scenario",
    "scenario_from_dict",
]
