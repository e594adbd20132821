"""Dynamic window approach (Fox, Burgard & Thrun 1997) on the sensed points.

Fox, Burgard & Thrun, "The dynamic window approach to collision avoidance" (IEEE RAM
4(1), 1997) search the robot's velocity space directly, every control step:

1. **Dynamic window** (§4.1, ``V_d``): the velocities ``(v, w)`` reachable within one
   control period from the current ones under the acceleration limits ``v_acc``,
   ``w_acc``, intersected with the speed limits (``V_s``). The robot's last command is its
   current velocity (the simulated unicycle follows commands exactly).
2. **Samples and rollouts.** A ``v_samples x w_samples`` grid over the window; each pair
   is held for the prediction ``horizon`` under the simulator's kinematics (heading first,
   then position). Those positions lie on a circle (a line for ``w = 0``), so distances
   and first contacts are computed in closed form (:func:`arc_clearance`, compiled loops
   over the pairs and the sensed points).
3. **Admissible velocities** (§4.1, ``V_a``): with ``dist(v, w)`` the distance travelled on
   the rollout before the disc comes within ``radius + margin`` of a sensed point, a pair
   is kept only if ``|v| <= sqrt(2 dist v_acc)`` and ``|w| <= sqrt(2 dist w_acc)`` (the
   robot can stop before the obstacle), and its first step passes the safety layer.
4. **Objective** (§4.2, ``G = alpha heading + beta dist + gamma vel``), written as the cost
   that PythonRobotics' ``dynamic_window_approach.py`` (Sakai et al.) minimises, with its
   weights::

       cost = 0.15 |heading error at the rollout's end|       (to_goal_cost_gain)
            + 1.0  (v_max - v) / v_max                        (speed_cost_gain)
            + 1.0  radius / min distance to a sensed point     (obstacle_cost_gain)

   PythonRobotics' robot has a 1 m radius and a 1 m/s top speed, so dividing by them
   keeps its numbers and makes the terms dimensionless. Its ``predict_time`` of 3 s and
   reverse limit of half the top speed are the defaults here too.

**Acceleration defaults.** ``v_acc = max_speed / 1 s`` and ``w_acc = max_turn_rate / 1 s``
(1 m/s^2 and about 3.1 rad/s^2 on the built-in robots): the robot reaches its limits within
one second.

DWA is a local method: facing a wall between it and the goal it has no reason to go
round, and it can end stuck. That is the honest result.
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np

from wolfnav._jit import jit
from wolfnav.errors import ParameterError
from wolfnav.planners.base import Action, Observation, Planner, PlannerSpec
from wolfnav.planners.params import (
    non_negative,
    optional_non_negative,
    optional_positive,
    positive,
)
from wolfnav.planners.sensed import SensedObstacles, sensing_params

__all__ = ["DWAPlanner", "arc_clearance", "arc_end", "window_cost", "window_grid"]

_STRAIGHT = 1e-9
_TWO_PI = 2.0 * math.pi
# Relative rounding slack of the bound that skips far points (several units in the last place).
_SLACK = 64 * 2.0**-52
_HALF_PI = 0.5 * math.pi
_WIDEN = 1.0 + 1e-9  # widens the bound acos(k) <= pi/2 sqrt(1 - k) past rounding


def _count(name: str, value: object, minimum: int) -> int:
    if isinstance(value, bool) or not isinstance(value, int | np.integer) or value < minimum:
        raise ParameterError(f"{name} must be an integer >= {minimum}, got {value!r}")
    return int(value)


@jit
def window_grid(
    v_lo: float, v_hi: float, nv: int, w_lo: float, w_hi: float, nw: int
) -> tuple[np.ndarray, np.ndarray]:
    """The window's ``nv x nw`` sample pairs, each (nv * nw,): ``v`` runs over ``nv`` evenly
    spaced speeds in ``[v_lo, v_hi]`` fastest, ``w`` over ``nw`` turn rates in ``[w_lo, w_hi]``
    (both ends included; ``numpy.linspace``'s arithmetic, laid out as ``meshgrid`` + ``ravel``)."""
    v = np.empty(nv * nw)
    w = np.empty(nv * nw)
    v_step = (v_hi - v_lo) / (nv - 1)
    w_step = (w_hi - w_lo) / (nw - 1)
    for b in range(nw):
        wb = w_hi if b == nw - 1 else b * w_step + w_lo
        for a in range(nv):
            v[b * nv + a] = v_hi if a == nv - 1 else a * v_step + v_lo
            w[b * nv + a] = wb
    return v, w


@jit
def arc_end(
    pose: np.ndarray, v: np.ndarray, w: np.ndarray, dt: float, steps: int
) -> tuple[np.ndarray, np.ndarray]:
    """Position (n, 2) and heading (n,) after ``steps`` unicycle steps with each (v, w):
    the end of the circle (or line) of :func:`arc_clearance`."""
    n = v.shape[0]
    out = np.empty((n, 2))
    heading = np.empty(n)
    for i in range(n):
        delta = w[i] * dt
        heading[i] = pose[2] + steps * delta
        if abs(delta) < _STRAIGHT:
            th1 = pose[2] + delta
            dist = v[i] * dt * steps
            out[i, 0] = pose[0] + dist * math.cos(th1)
            out[i, 1] = pose[1] + dist * math.sin(th1)
        else:
            rho = v[i] * dt / (2.0 * math.sin(0.5 * delta))
            b0 = pose[2] + 0.5 * delta - 0.5 * math.pi
            bn = b0 + steps * delta
            out[i, 0] = pose[0] + rho * (math.cos(bn) - math.cos(b0))
            out[i, 1] = pose[1] + rho * (math.sin(bn) - math.sin(b0))
    return out, heading


@jit
def window_cost(
    pose: np.ndarray,
    goal: np.ndarray,
    v: np.ndarray,
    w: np.ndarray,
    dt: float,
    steps: int,
    min_dist: np.ndarray,
    weights: np.ndarray,
    max_speed: float,
    radius: float,
) -> np.ndarray:
    """The objective (module docstring, Fox et al. §4.2 as PythonRobotics writes it) of each
    pair, (n,): ``weights`` = (heading, velocity, clearance) times |heading error to the goal
    at the rollout's end|, ``(max_speed - v) / max_speed`` and ``radius / min_dist``."""
    end, end_heading = arc_end(pose, v, w, dt, steps)
    cost = np.empty(v.shape[0])
    clearance = weights[2] * radius
    for i in range(v.shape[0]):
        bearing = math.atan2(goal[1] - end[i, 1], goal[0] - end[i, 0])
        error = abs((bearing - end_heading[i] + math.pi) % _TWO_PI - math.pi)
        cost[i] = (
            weights[0] * error
            + weights[1] * (max_speed - v[i]) / max_speed
            + clearance / max(min_dist[i], 1e-9)
        )
    return cost


@jit
def arc_clearance(
    pose: np.ndarray,
    v: np.ndarray,
    w: np.ndarray,
    dt: float,
    steps: int,
    points: np.ndarray,
    need: float,
) -> tuple[np.ndarray, np.ndarray]:
    """For each (v, w) held ``steps`` steps: the closest approach to ``points`` and the
    distance travelled before the robot's centre first comes within ``need`` of one
    (``inf`` when it never does), both (n,).

    Closed form instead of sampled rollouts: with the heading turned first, the positions
    of a constant (v, w) lie on a circle, ``P_j = C + rho (cos b_j, sin b_j)`` with
    ``rho = v dt / (2 sin(w dt / 2))`` and ``b_j = theta + (j + 1/2) w dt - pi/2``, and on a
    straight line when ``w = 0``; the distances are measured to that arc (a chord of
    ``v dt`` lies within ``(v dt)^2 / (8 |rho|)`` of it). On an arc, a point is looked at
    closely (its angle along the arc) only when it comes within ``need`` of the circle or
    may be the closest: when ``(|q| - r)^2``, a lower bound of its squared distance, is at
    most the smallest squared distance to an end of the arc and the closest approach found
    so far (up to rounding; the point nearest an end is looked at first).
    """
    n, k = v.shape[0], points.shape[0]
    min_dist = np.empty(n)
    entry = np.full(n, np.inf)
    x0, y0, th0 = pose[0], pose[1], pose[2]
    need2 = need * need
    for i in range(n):
        delta = w[i] * dt
        best = np.inf
        if abs(delta) < _STRAIGHT:
            ux, uy = math.cos(th0 + delta), math.sin(th0 + delta)
            length = v[i] * dt * steps
            lo, hi = min(0.0, length), max(0.0, length)
            ahead_sign = 1.0 if v[i] > 0 else (-1.0 if v[i] < 0 else 0.0)
            for j in range(k):
                rx, ry = points[j, 0] - x0, points[j, 1] - y0
                r2 = rx * rx + ry * ry
                proj = rx * ux + ry * uy
                s = min(max(proj, lo), hi)
                best = min(best, r2 - 2.0 * s * proj + s * s)
                ahead = proj * ahead_sign
                perp2 = max(r2 - proj * proj, 0.0)
                half = math.sqrt(max(need2 - perp2, 0.0))  # half the chord inside the disc
                enter = ahead - half
                if perp2 < need2 and enter <= abs(length) and ahead + half >= 0.0:
                    entry[i] = min(entry[i], max(enter, 0.0))
            min_dist[i] = math.sqrt(max(best, 0.0))
            continue
        rho = v[i] * dt / (2.0 * math.sin(0.5 * delta))
        b0 = th0 + 0.5 * delta - 0.5 * math.pi
        cx, cy = x0 - rho * math.cos(b0), y0 - rho * math.sin(b0)
        if rho < 0:
            b0 += math.pi
        r = abs(rho)
        sign = 1.0 if delta > 0 else -1.0
        sweep = abs(delta) * steps
        c0, s0 = math.cos(b0), math.sin(b0)
        c1, s1 = math.cos(b0 + sign * sweep), math.sin(b0 + sign * sweep)
        rate = abs(v[i]) / abs(delta) * dt
        bound = np.inf
        first = 0
        for j in range(k):
            x, y = points[j, 0] - cx, points[j, 1] - cy
            end = max(x * c0 + y * s0, x * c1 + y * s1)
            to_end = r * r + x * x + y * y - 2.0 * r * end
            if to_end < bound:
                bound, first = to_end, j
        for jj in range(-1, k):  # the point nearest an end first: it sets a tight ``best``
            j = first if jj < 0 else jj
            x, y = points[j, 0] - cx, points[j, 1] - cy
            dist = math.sqrt(x * x + y * y)
            near = abs(dist - r) < need
            if not near and (dist - r) ** 2 - _SLACK * (r * r + dist * dist) > min(bound, best):
                continue
            gamma = (sign * (math.atan2(y, x) - b0)) % _TWO_PI
            closest = dist if gamma <= sweep else max(x * c0 + y * s0, x * c1 + y * s1)
            best = min(best, r * r + dist * dist - 2.0 * r * closest)
            if near:
                kappa = min(
                    max((r * r + dist * dist - need2) / max(2.0 * r * dist, 1e-300), -1.0), 1.0
                )
                # acos(kappa) <= pi/2 sqrt(1 - kappa) for kappa >= 0: without acos, skip a
                # point whose contact starts past the arc or after the earliest one found
                wide = _HALF_PI * math.sqrt(1.0 - kappa) * _WIDEN
                if kappa >= 0.0 and gamma + wide < _TWO_PI:
                    lower = max(gamma - wide, 0.0)
                    if lower > sweep or rate * lower > entry[i]:
                        continue
                alpha = math.acos(kappa)
                start = 0.0 if gamma + alpha >= _TWO_PI else max(gamma - alpha, 0.0)
                if start <= sweep:
                    entry[i] = min(entry[i], rate * start)
        min_dist[i] = math.sqrt(max(best, 0.0))
    return min_dist, entry


class DWAPlanner(Planner):
    """Fox et al.'s dynamic window approach with PythonRobotics' cost weights (module docstring).

    Parameters
    ----------
    heading_weight, clearance_weight, velocity_weight:
        Weights of the three cost terms; PythonRobotics' 0.15, 1.0, 1.0.
    horizon:
        Prediction time (s) of each rollout; 3.0 (PythonRobotics' ``predict_time``).
    v_acc, w_acc:
        Acceleration limits (m/s^2, rad/s^2); default the robot's limits per second.
    v_samples, w_samples:
        Grid of velocity samples over the dynamic window; 11 x 21.
    reverse_fraction:
        Most negative speed as a fraction of the top speed; 0.5 (PythonRobotics'
        ``min_speed = -0.5`` for a 1 m/s robot).
    safety_margin, cell_size:
        As for the other baselines (0.1 x radius + 0.05 x unit, the unit 1 m or a map's
        resolution; the swarm planner's cell).
    """

    def __init__(
        self,
        *,
        heading_weight: float = 0.15,
        clearance_weight: float = 1.0,
        velocity_weight: float = 1.0,
        horizon: float = 3.0,
        v_acc: float | None = None,
        w_acc: float | None = None,
        v_samples: int = 11,
        w_samples: int = 21,
        reverse_fraction: float = 0.5,
        safety_margin: float | None = None,
        cell_size: float | None = None,
    ) -> None:
        self.heading_weight = non_negative("heading_weight", heading_weight)
        self.clearance_weight = non_negative("clearance_weight", clearance_weight)
        self.velocity_weight = non_negative("velocity_weight", velocity_weight)
        self.horizon = positive("horizon", horizon)
        self.v_acc = optional_positive("v_acc", v_acc)
        self.w_acc = optional_positive("w_acc", w_acc)
        self.v_samples = _count("v_samples", v_samples, 2)
        self.w_samples = _count("w_samples", w_samples, 2)
        rev = non_negative("reverse_fraction", reverse_fraction)
        if rev > 1:
            raise ParameterError(f"reverse_fraction must be in [0, 1], got {reverse_fraction!r}")
        self.reverse_fraction = rev
        self.safety_margin = optional_non_negative("safety_margin", safety_margin)
        self.cell_size = optional_positive("cell_size", cell_size)
        self.name = "dwa"

    def reset(self, spec: PlannerSpec, rng: np.random.Generator) -> None:
        """Start an episode at rest with an empty memory."""
        self.spec = spec
        self.rng = rng
        used = self._resolve(spec)
        self.sensing = SensedObstacles(spec, used["safety_margin"], used["cell_size"])
        self._w_max = min(spec.max_turn_rate, math.pi / spec.dt)
        self._v_acc = used["v_acc"]
        self._w_acc = used["w_acc"]
        self._steps = max(1, round(self.horizon / spec.dt))
        self._reach = spec.max_speed * self._steps * spec.dt + self.sensing.limit
        self._dense = self.sensing.lookahead + self.sensing.limit
        self._weights = np.array(
            [self.heading_weight, self.velocity_weight, self.clearance_weight], dtype=float
        )
        self.v = 0.0
        self.w = 0.0
        self.last_best = -1

    def _resolve(self, spec: PlannerSpec) -> dict[str, Any]:
        """The accelerations, margin and memory cell under ``spec``."""
        return {
            **sensing_params(spec, self.safety_margin, self.cell_size),
            "v_acc": self.v_acc or spec.max_speed,
            "w_acc": self.w_acc or min(spec.max_turn_rate, math.pi / spec.dt),
        }

    def sensed_points(self) -> np.ndarray:
        """Every obstacle point in the memory, (k, 2)."""
        return self.sensing.memory.occupied_points()

    def window(self) -> tuple[np.ndarray, np.ndarray]:
        """The sampled (v, w) pairs of the dynamic window, each (n,)."""
        spec = self.spec
        dv, dw = self._v_acc * spec.dt, self._w_acc * spec.dt
        v_lo = max(-self.reverse_fraction * spec.max_speed, self.v - dv)
        v_hi = min(spec.max_speed, self.v + dv)
        w_lo = max(-self._w_max, self.w - dw)
        w_hi = min(self._w_max, self.w + dw)
        return window_grid(v_lo, v_hi, self.v_samples, w_lo, w_hi, self.w_samples)

    def rollouts(
        self, pose: np.ndarray, v: np.ndarray, w: np.ndarray
    ) -> tuple[np.ndarray, np.ndarray]:
        """Positions (n, steps, 2) and headings (n, steps) of every pair held over the
        horizon, stepped (for plots; the planner itself uses the closed form)."""
        dt = self.spec.dt
        k = np.arange(1, self._steps + 1)
        heading = pose[2] + w[:, None] * (k * dt)[None, :]
        step = (v * dt)[:, None]
        xy = np.empty((v.shape[0], self._steps, 2))
        xy[:, :, 0] = pose[0] + np.cumsum(step * np.cos(heading), axis=1)
        xy[:, :, 1] = pose[1] + np.cumsum(step * np.sin(heading), axis=1)
        return xy, heading

    def act(self, obs: Observation) -> Action:
        """Score the window's admissible velocities and command the best one."""
        spec = self.spec
        pose = np.asarray(obs.pose, dtype=float)
        p = pose[:2]
        goal = np.asarray(obs.goal, dtype=float)
        points = self.sensing.update(obs, self._reach, self._dense)
        if self.sensing.unreachable(obs):
            return Action(0.0, 0.0, unreachable=True)
        v, w = self.window()
        steps = self._steps
        if points.shape[0]:
            rel = points - p
            here = float(np.sqrt(np.einsum("ij,ij->i", rel, rel).min()))
            need = min(self.sensing.limit, here - 1e-9)
            min_dist, travelled = arc_clearance(
                pose, v, w, spec.dt, steps, np.ascontiguousarray(points, dtype=float), need
            )
            ok = (np.abs(v) <= np.sqrt(2.0 * travelled * self._v_acc)) & (
                np.abs(w) <= np.sqrt(2.0 * travelled * self._w_acc)
            )
            heading1 = pose[2] + w * spec.dt
            first = p + (v * spec.dt)[:, None] * np.stack([np.cos(heading1), np.sin(heading1)], 1)
            moving = v != 0.0
            ok[moving] &= self.sensing.moves_clear(
                p, first[moving], points, spec.radius + 0.5 * self.sensing.margin
            )
        else:
            ok = np.ones(v.shape[0], dtype=bool)
            min_dist = np.full(v.shape[0], np.inf)
        cost = window_cost(
            pose, goal, v, w, spec.dt, steps, min_dist, self._weights, spec.max_speed, spec.radius
        )
        if not ok.any():
            self.last_best = -1
            self.v, self.w = 0.0, 0.0
            return Action(speed=0.0, turn_rate=0.0)
        best = int(np.argmin(np.where(ok, cost, np.inf)))
        self.last_best = best
        self.v, self.w = float(v[best]), float(w[best])
        return Action(speed=self.v, turn_rate=self.w)
