"""Online planners (the swarm planner of the paper and baselines) and the oracle."""

from __future__ import annotations

from wolfnav.planners.apf import APFPlanner
from wolfnav.planners.base import Action, Observation, Planner, PlannerSpec
from wolfnav.planners.dstar_lite import DStarLite, DStarLitePlanner
from wolfnav.planners.dwa import DWAPlanner
from wolfnav.planners.registry import DESCRIPTIONS, EXTERNAL, available, check_name, make
from wolfnav.planners.swarm import SwarmPlanner
from wolfnav.planners.tangent_bug import TangentBugPlanner

__all__ = [
    "DESCRIPTIONS",
    "EXTERNAL",
    "APFPlanner",
    "Action",
    "DStarLite",
    "DStarLitePlanner",
    "DWAPlanner",
    "Observation",
    "Planner",
    "PlannerSpec",
    "SwarmPlanner",
    "TangentBugPlanner",
    "available",
    "check_name",
    "make",
]
