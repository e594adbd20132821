"""Artificial potential field (Khatib 1986) over the sensed points.

**The field.** Khatib, "Real-time obstacle avoidance for manipulators and mobile robots"
(IJRR 5(1), 1986), drives the robot down the gradient of an attractive potential towards
the goal plus a repulsive potential around every obstacle (his FIRAS function, eq. 19):

- attractive, conic far from the goal and quadratic near it (the usual combination, e.g.
  Choset et al., *Principles of Robot Motion*, 2005, eqs. 4.2-4.3)::

      F_att = -zeta * (x - x_g)                    if |x - x_g| <= d_star
      F_att = -zeta * d_star * (x - x_g) / |x - x_g|   otherwise

- repulsive, summed over the points ``p`` the current scan hit within the influence
  distance ``rho0`` (the sensor gives points, not obstacle primitives, so each hit is one
  FIRAS primitive), ``rho`` the clearance of the robot's disc from ``p``::

      F_rep = sum_p eta * (1/rho - 1/rho0) / rho**2 * (x - p) / |x - p|

The robot turns towards the direction of ``F_att + F_rep`` within its turn-rate limit and
drives at full speed scaled by how well it is aligned (``cos`` of the remaining heading
error, zero when it faces away). Nothing else: a potential field has local minima (map 3's
cup holds it) and this planner is expected to end there, stuck, without a collision.

**Defaults.** Khatib leaves the gains free; only their ratio matters because the robot
follows the force's direction. ``zeta = 1``, ``rho0 = 4 x radius``, ``d_star = rho0``, and
``eta`` such that one sensed point at a clearance of one radius balances the far
attraction (``eta * (1/r - 1/rho0) / r**2 = zeta * d_star``). They scale with the robot
and are the same on every map.

The safety layer shared by all four baselines is :class:`~wolfnav.planners.sensed.SensedObstacles`.
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np

from wolfnav.planners.base import Action, Observation, Planner, PlannerSpec
from wolfnav.planners.params import optional_non_negative, optional_positive, positive
from wolfnav.planners.sensed import SensedObstacles, sensing_params

__all__ = ["APFPlanner"]


class APFPlanner(Planner):
    """Khatib's artificial potential field on the current scan's hits (module docstring).

    Parameters
    ----------
    attractive_gain:
        ``zeta``; default 1.
    repulsive_gain:
        ``eta``; default: one point at a clearance of one radius balances the attraction.
    influence:
        ``rho0`` (m), the distance of influence of a point; default 4 x radius.
    goal_distance:
        ``d_star`` (m) where the attraction turns from quadratic to conic; default ``rho0``.
    safety_margin:
        Clearance (m) beyond the radius for the safety layer;
        default 0.1 x radius + 0.05 x unit (1 m; on a map, its resolution).
    cell_size:
        Memory cell (m); default as the swarm planner.
    """

    def __init__(
        self,
        *,
        attractive_gain: float = 1.0,
        repulsive_gain: float | None = None,
        influence: float | None = None,
        goal_distance: float | None = None,
        safety_margin: float | None = None,
        cell_size: float | None = None,
    ) -> None:
        self.attractive_gain = positive("attractive_gain", attractive_gain)
        self.repulsive_gain = optional_non_negative("repulsive_gain", repulsive_gain)
        self.influence = optional_positive("influence", influence)
        self.goal_distance = optional_positive("goal_distance", goal_distance)
        self.safety_margin = optional_non_negative("safety_margin", safety_margin)
        self.cell_size = optional_positive("cell_size", cell_size)
        self.name = "apf"

    def reset(self, spec: PlannerSpec, rng: np.random.Generator) -> None:
        """Start an episode: empty memory; resolve the defaults for this robot."""
        self.spec = spec
        self.rng = rng
        used = self._resolve(spec)
        self.sensing = SensedObstacles(spec, used["safety_margin"], used["cell_size"])
        self._rho0 = used["influence"]
        self._d_star = used["goal_distance"]
        self._eta = used["repulsive_gain"]
        self.last_force = np.zeros(2)

    def _resolve(self, spec: PlannerSpec) -> dict[str, Any]:
        """The influence distance, goal distance, repulsive gain, margin and cell under ``spec``."""
        r = spec.radius
        rho0 = self.influence or 4.0 * r
        d_star = self.goal_distance or rho0
        if self.repulsive_gain is None:
            balance = 1.0 / r - 1.0 / rho0
            eta = self.attractive_gain * d_star * r * r / balance if balance > 0 else 0.0
        else:
            eta = self.repulsive_gain
        return {
            **sensing_params(spec, self.safety_margin, self.cell_size),
            "influence": rho0,
            "goal_distance": d_star,
            "repulsive_gain": eta,
        }

    def sensed_points(self) -> np.ndarray:
        """Every obstacle point in the memory, (k, 2)."""
        return self.sensing.memory.occupied_points()

    def force(self, position: np.ndarray, goal: np.ndarray, points: np.ndarray) -> np.ndarray:
        """The total force ``F_att + F_rep`` at ``position`` from ``points`` (k, 2)."""
        diff = position - goal
        dist = math.hypot(diff[0], diff[1])
        zeta = self.attractive_gain
        if dist <= self._d_star:
            total = -zeta * diff
        else:
            total = -zeta * self._d_star * diff / dist
        if points.shape[0] and self._eta > 0:
            rel = position - points
            centre = np.sqrt(np.einsum("ij,ij->i", rel, rel))
            rho = np.maximum(centre - self.spec.radius, 1e-3)
            inside = rho < self._rho0
            if inside.any():
                rho_in = rho[inside]
                mag = self._eta * (1.0 / rho_in - 1.0 / self._rho0) / rho_in**2
                unit = rel[inside] / np.maximum(centre[inside], 1e-12)[:, None]
                total = total + (mag[:, None] * unit).sum(axis=0)
        return total

    def act(self, obs: Observation) -> Action:
        """Follow the direction of the total force; the safety layer vetoes unsafe steps."""
        pose = np.asarray(obs.pose, dtype=float)
        reach = max(self._rho0 + self.spec.radius, self.sensing.lookahead + self.sensing.limit)
        self.sensing.update(obs, reach)
        if self.sensing.unreachable(obs):
            return Action(0.0, 0.0, unreachable=True)
        hits = self.sensing.scan_points
        f = self.force(pose[:2], np.asarray(obs.goal, dtype=float), hits)
        self.last_force = f
        if not np.any(f):
            return Action(0.0, 0.0)
        return self.sensing.command(pose, math.atan2(f[1], f[0]))
