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
   and first contacts are computed in closed form (:func:`arc_clearance`) for all pairs
   and sensed points in one NumPy computation.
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

import numpy as np

from wolfnav.errors import ParameterError
from wolfnav.planners.arc_kernel import ARC_CANDIDATES, ARC_ENTRY, ARC_NEAR, WINDOW
from wolfnav.planners.base import Action, Observation, Planner, PlannerSpec
from wolfnav.planners.params import (
    non_negative,
    optional_non_negative,
    optional_positive,
    positive,
)
from wolfnav.planners.sensed import SensedObstacles, default_margin

__all__ = ["DWAPlanner", "arc_clearance", "arc_end"]

_STRAIGHT = 1e-9


def _count(name: str, value: object, minimum: int) -> int:
    if isinstance(value, bool) or not isinstance(value, int | np.integer) or value < minimum:
        raise ParameterError(f"{name} must be an integer >= {minimum}, got {value!r}")
    return int(value)


def arc_end(
    pose: np.ndarray, v: np.ndarray, w: np.ndarray, dt: float, steps: int
) -> tuple[np.ndarray, np.ndarray]:
    """Position (n, 2) and heading (n,) after ``steps`` unicycle steps with each (v, w)."""
    delta = w * dt
    heading = pose[2] + steps * delta
    out = np.empty((v.shape[0], 2))
    straight = np.abs(delta) < _STRAIGHT
    th1 = pose[2] + delta[straight]
    dist = v[straight] * dt * steps
    out[straight, 0] = pose[0] + dist * np.cos(th1)
    out[straight, 1] = pose[1] + dist * np.sin(th1)
    curved = ~straight
    d = delta[curved]
    rho = v[curved] * dt / (2.0 * np.sin(0.5 * d))
    b0 = pose[2] + 0.5 * d - 0.5 * math.pi
    bn = b0 + steps * d
    out[curved, 0] = pose[0] + rho * (np.cos(bn) - np.cos(b0))
    out[curved, 1] = pose[1] + rho * (np.sin(bn) - np.sin(b0))
    return out, heading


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
    ``v dt`` lies within ``(v dt)^2 / (8 |rho|)`` of it). The work is (n, k), not
    (n, steps, k).
    """
    n = v.shape[0]
    min_dist = np.empty(n)
    entry = np.full(n, np.inf)
    x0, y0, th0 = float(pose[0]), float(pose[1]), float(pose[2])
    delta = w * dt
    need2 = need * need
    straight = np.abs(delta) < _STRAIGHT
    if straight.any():
        vs = v[straight]
        th1 = th0 + delta[straight]
        ux, uy = np.cos(th1)[:, None], np.sin(th1)[:, None]
        rx, ry = points[:, 0] - x0, points[:, 1] - y0
        r2 = rx * rx + ry * ry
        proj = rx * ux + ry * uy
        length = (vs * dt * steps)[:, None]
        s = np.clip(proj, np.minimum(0.0, length), np.maximum(0.0, length))
        min_dist[straight] = np.sqrt(np.maximum((r2 - 2.0 * s * proj + s * s).min(axis=1), 0.0))
        ahead = proj * np.sign(vs)[:, None]
        perp2 = np.maximum(r2 - proj * proj, 0.0)
        enter = ahead - np.sqrt(np.maximum(need2 - perp2, 0.0))
        hit = (perp2 < need2) & (enter <= np.abs(length)) & (ahead >= -np.sqrt(need2))
        entry[straight] = np.where(hit, np.maximum(enter, 0.0), np.inf).min(axis=1)
    curved = ~straight
    if curved.any():
        vc, d = v[curved], delta[curved]
        rho = vc * dt / (2.0 * np.sin(0.5 * d))
        b0 = th0 + 0.5 * d - 0.5 * math.pi
        cx, cy = x0 - rho * np.cos(b0), y0 - rho * np.sin(b0)
        b0 = b0 + np.where(rho < 0, math.pi, 0.0)
        arcs = _arcs_numpy if ARC_NEAR is None or not points.shape[0] else _arcs_compiled
        min_dist[curved], entry[curved] = arcs(
            points, cx, cy, np.abs(rho), b0, np.sign(d), np.abs(d) * steps, vc, d, dt, need
        )
    return min_dist, entry


def _arcs_numpy(
    points: np.ndarray,
    cx: np.ndarray,
    cy: np.ndarray,
    r: np.ndarray,
    b0: np.ndarray,
    sign: np.ndarray,
    sweep: np.ndarray,
    v: np.ndarray,
    d: np.ndarray,
    dt: float,
    need: float,
) -> tuple[np.ndarray, np.ndarray]:
    """Closest approach and first contact of the curved pairs (:func:`arc_clearance`): the
    points (k, 2), each arc's centre ``cx``, ``cy``, its radius ``r``, start angle ``b0``,
    turning ``sign`` and swept angle ``sweep``, each (n,)."""
    qx, qy = points[:, 0] - cx[:, None], points[:, 1] - cy[:, None]
    r, b0, sign, sweep = r[:, None], b0[:, None], sign[:, None], sweep[:, None]
    dist = np.hypot(qx, qy)
    gamma = np.remainder(sign * (np.arctan2(qy, qx) - b0), 2 * math.pi)
    b_end = b0 + sign * sweep
    ends = np.maximum(qx * np.cos(b0) + qy * np.sin(b0), qx * np.cos(b_end) + qy * np.sin(b_end))
    closest = np.where(gamma <= sweep, dist, ends)
    d2 = r * r + dist * dist - 2.0 * r * closest
    min_dist = np.sqrt(np.maximum(d2.min(axis=1), 0.0))
    reach = np.abs(dist - r) < need
    row, col = np.nonzero(reach)
    hits = np.full(dist.shape, np.inf)
    if row.size:
        need2 = need * need
        rr, dd = r[row, 0], dist[row, col]
        kappa = (rr * rr + dd * dd - need2) / np.maximum(2.0 * rr * dd, 1e-300)
        alpha = np.arccos(np.clip(kappa, -1.0, 1.0))
        g = gamma[row, col]
        start = np.where(g + alpha >= 2 * math.pi, 0.0, np.maximum(g - alpha, 0.0))
        ok = start <= sweep[row, 0]
        rate = np.abs(v)[row] / np.abs(d)[row] * dt
        hits[row[ok], col[ok]] = (rate * start)[ok]
    return min_dist, hits.min(axis=1)


def _arcs_compiled(
    points: np.ndarray,
    cx: np.ndarray,
    cy: np.ndarray,
    r: np.ndarray,
    b0: np.ndarray,
    sign: np.ndarray,
    sweep: np.ndarray,
    v: np.ndarray,
    d: np.ndarray,
    dt: float,
    need: float,
) -> tuple[np.ndarray, np.ndarray]:
    """:func:`_arcs_numpy` with its per-(pair, point) loops compiled
    (:mod:`wolfnav.planners.arc_kernel`), over the entries that can matter; the same values
    bit for bit."""
    ends = np.concatenate((b0, b0 + sign * sweep))
    cos_ends, sin_ends = np.cos(ends), np.sin(ends)
    n, size = v.shape[0], v.shape[0] * points.shape[0]
    pairs = np.empty(size, dtype=np.int64)
    qx, qy = np.empty(size), np.empty(size)
    k = ARC_CANDIDATES(points, cx, cy, r, cos_ends, sin_ends, need, pairs, qx, qy)
    pairs, qx, qy = pairs[:k], qx[:k], qy[:k]
    min_dist = np.empty(n)
    rows, kappa, gamma = np.empty(k, dtype=np.int64), np.empty(k), np.empty(k)
    angle = np.arctan2(qy, qx)
    m = ARC_NEAR(
        pairs,
        qx,
        qy,
        angle,
        r,
        b0,
        sign,
        sweep,
        cos_ends,
        sin_ends,
        need,
        min_dist,
        rows,
        kappa,
        gamma,
    )
    entry = np.full(n, np.inf)
    if m:
        rate = np.abs(v) / np.abs(d) * dt
        ARC_ENTRY(rows[:m], np.arccos(kappa[:m]), gamma[:m], sweep, rate, entry)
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
        margin = default_margin(spec) if self.safety_margin is None else self.safety_margin
        self.sensing = SensedObstacles(spec, margin, self.cell_size)
        self._w_max = min(spec.max_turn_rate, math.pi / spec.dt)
        self._v_acc = self.v_acc or spec.max_speed
        self._w_acc = self.w_acc or self._w_max
        self._steps = max(1, round(self.horizon / spec.dt))
        self._reach = spec.max_speed * self._steps * spec.dt + self.sensing.limit
        self._dense = self.sensing.lookahead + self.sensing.limit
        self.v = 0.0
        self.w = 0.0
        self.last_best = -1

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
        if WINDOW is not None:
            v = np.empty(self.v_samples * self.w_samples)
            w = np.empty(v.shape[0])
            WINDOW(v_lo, v_hi, self.v_samples, w_lo, w_hi, self.w_samples, v, w)
            return v, w
        v, w = np.meshgrid(
            np.linspace(v_lo, v_hi, self.v_samples), np.linspace(w_lo, w_hi, self.w_samples)
        )
        return v.ravel(), w.ravel()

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
        v, w = self.window()
        steps = self._steps
        if points.shape[0]:
            rel = points - p
            here = float(np.sqrt(np.einsum("ij,ij->i", rel, rel).min()))
            need = min(self.sensing.limit, here - 1e-9)
            min_dist, travelled = arc_clearance(pose, v, w, spec.dt, steps, points, need)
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
        end, end_heading = arc_end(pose, v, w, spec.dt, steps)
        error = np.abs(
            np.remainder(
                np.arctan2(goal[1] - end[:, 1], goal[0] - end[:, 0]) - end_heading + math.pi,
                2 * math.pi,
            )
            - math.pi
        )
        cost = (
            self.heading_weight * error
            + self.velocity_weight * (spec.max_speed - v) / spec.max_speed
            + self.clearance_weight * spec.radius / np.maximum(min_dist, 1e-9)
        )
        if not ok.any():
            self.last_best = -1
            self.v, self.w = 0.0, 0.0
            return Action(speed=0.0, turn_rate=0.0)
        best = int(np.argmin(np.where(ok, cost, np.inf)))
        self.last_best = best
        self.v, self.w = float(v[best]), float(w[best])
        return Action(speed=self.v, turn_rate=self.w)
