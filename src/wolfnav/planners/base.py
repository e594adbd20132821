"""The planner contract: what a planner is told, what it sees each step, what it returns.

A planner is reset once per episode with a :class:`PlannerSpec` (what the robot knows about
itself and its arena: footprint, limits, sensor, the arena's bounds) and is then asked for
an :class:`Action` every control step from an :class:`Observation` (its own pose, the
target position, the latest lidar scan, the time). It never sees the world's obstacle list:
only the oracle and the metrics do. The shape follows Gymnasium's small ``reset``/``step``
contract.
"""

from __future__ import annotations

import inspect
from abc import ABC, abstractmethod
from dataclasses import dataclass
from typing import Any, NamedTuple

import numpy as np

from wolfnav.errors import ParameterError
from wolfnav.planners.params import plain
from wolfnav.sensing.lidar import Scan

_KEYWORD = (inspect.Parameter.POSITIONAL_OR_KEYWORD, inspect.Parameter.KEYWORD_ONLY)


@dataclass(frozen=True)
class PlannerSpec:
    """What the robot knows before it starts: its body, its limits, its sensor, the arena."""

    bounds: tuple[float, float, float, float]
    radius: float
    max_speed: float
    max_turn_rate: float
    dt: float
    sensor_range: float
    sensor_fov: float
    sensor_beams: int
    goal_tolerance: float
    grid_resolution: float | None = None
    """Cell side (m) of the occupancy grid the world is drawn on, whose lattice starts at the
    lower-left corner of ``bounds``; ``None`` for worlds of shapes only. It is what a robot
    knows of a map's frame (as a ROS costmap takes the map's resolution), not its cells:
    planners align their memory grid to it."""
    sensor_noise_std: float = 0.0
    """Standard deviation (m) of the lidar's range noise, as a datasheet gives it: a planner
    that proves a target unreachable leaves that much doubt about every hit."""
    target_moves: bool = False
    """Whether the target may move (pursuit) rather than being a fixed destination."""
    cells_only: bool = False
    """Whether the static obstacles are the grid map's cells alone (no shapes): an occupied
    map cell is then an obstacle in full."""


class Observation(NamedTuple):
    """What the robot perceives at one control step. (A named tuple, as :class:`Action` is:
    one is made every control step, and a tuple costs a third of a frozen dataclass.)"""

    pose: np.ndarray
    goal: np.ndarray
    scan: Scan
    time: float


class Action(NamedTuple):
    """A velocity command: forward speed (m/s, negative backs off) and turn rate (rad/s).

    ``unreachable`` is the planner's claim that its memory proves the target cannot be
    reached (:mod:`wolfnav.planners.reachability`); the episode then ends with that status.
    """

    speed: float
    turn_rate: float
    unreachable: bool = False


class Planner(ABC):
    """Base class of every online planner.

    A constructor keeps each of its parameters, validated, as the attribute of the same name
    (scikit-learn's convention, and :meth:`wolfnav.optim.base.Optimizer.params`'s): that is
    what :meth:`params` reports.
    """

    name: str = "planner"

    def params(self, spec: PlannerSpec | None = None) -> dict[str, Any]:
        """Every constructor parameter with its value, defaults included, as validated (``1``
        given for a float is ``1.0``), as plain JSON data; ``type(p)(**p.params())`` builds
        the same planner. A default that ``reset`` derives from the robot, the sensor or the
        map is None here; with ``spec`` it is the value an episode with that spec uses
        (:meth:`_resolve`), which is what records carry.
        """
        out: dict[str, Any] = {}
        signature = inspect.signature(type(self).__init__)
        for key, parameter in signature.parameters.items():
            if key == "self" or parameter.kind not in _KEYWORD:
                continue
            if not hasattr(self, key):
                raise ParameterError(
                    f"{type(self).__name__}.params(): the constructor keeps its parameter "
                    f"{key!r} under another name; store it as self.{key} or override params()"
                )
            out[key] = plain(getattr(self, key))
        if spec is not None:
            out.update(plain(self._resolve(spec)))
        return out

    def _resolve(self, spec: PlannerSpec) -> dict[str, Any]:
        """The values in use under ``spec`` of the parameters whose defaults depend on it;
        ``reset`` takes them from here, so a record cannot say other than what ran."""
        return {}

    @abstractmethod
    def reset(self, spec: PlannerSpec, rng: np.random.Generator) -> None:
        """Start a new episode; forget everything sensed before."""

    @abstractmethod
    def act(self, obs: Observation) -> Action:
        """Choose the next velocity command from the current observation."""

    def sensed_points(self) -> np.ndarray:
        """The obstacle points the planner remembers, (k, 2), for plots. Empty by default."""
        return np.empty((0, 2))
