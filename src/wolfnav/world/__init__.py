"""wolfnav.world: obstacle geometry, obstacle and target motion, scenarios and their files.

The modules, lowest first: ``geometry`` (shapes and the compiled signed distance),
``motion``, ``world`` (``World``), ``specs`` (robot, sensor, goal, timing, ``Scenario``),
``parse`` (the YAML form) and ``load`` (built-in names, files, maps). Real maps (occupancy
grids, their readers and map scenarios) are in :mod:`wolfnav.world.maps`.
"""

from __future__ import annotations

from wolfnav.world.geometry import SHAPE_TYPES, Circle, Polygon, Primitives, Rectangle, Shape
from wolfnav.world.load import list_scenarios, load_scenario
from wolfnav.world.maps.scenarios import load_map_scenario, scenario_from_grid
from wolfnav.world.motion import (
    MOTION_TYPES,
    LinearMotion,
    Motion,
    MotionGroup,
    StaticMotion,
    WaypointMotion,
)
from wolfnav.world.parse import scenario_from_dict
from wolfnav.world.specs import GoalSpec, RobotSpec, Scenario, ScenRef, SensorSpec, SimSpec
from wolfnav.world.world import Obstacle, World

__all__ = [
    "MOTION_TYPES",
    "SHAPE_TYPES",
    "Circle",
    "GoalSpec",
    "LinearMotion",
    "Motion",
    "MotionGroup",
    "Obstacle",
    "Polygon",
    "Primitives",
    "Rectangle",
    "RobotSpec",
    "ScenRef",
    "Scenario",
    "SensorSpec",
    "Shape",
    "SimSpec",
    "StaticMotion",
    "WaypointMotion",
    "World",
    "list_scenarios",
    "load_map_scenario",
    "load_scenario",
    "scenario_from_dict",
    "scenario_from_grid",
]
