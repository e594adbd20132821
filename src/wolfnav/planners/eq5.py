"""Eq (5), the swarm planner's cost of a candidate move, written once as a compiled loop.

For a candidate heading ``phi`` (and, with ``decide_speed``, a speed factor ``s`` in
[-1, 1]) the robot would move to ``p' = p + s * lookahead * (cos phi, sin phi)`` (eqs 1-2
over the look-ahead distance), and::

    cost = alpha_goal * G(p') + alpha_obstacle / dRO(p') + alpha_turn * |phi - heading|

``G`` is the distance from ``p'`` to the carrot plus the carrot's cost-to-go (the carrot is
the target itself for eq (3)'s straight-line metric), ``dRO`` the clearance of ``p'``: the
distance to the nearest sensed point (static, or moving at its predicted position) minus
the robot radius. A move whose swept disc comes within the clearance limit of a point is
infeasible and costs ``penalty + cost + 100 * violation`` (violation: the squared distance
it is short by), so the pack is still pulled towards feasibility.

:func:`eq5_terms` computes what does not depend on the candidate, once per control step,
as an :class:`Eq5Terms`; :func:`eq5_costs` is eq (5) for every row of a pack.
"""

from __future__ import annotations

import math
from typing import NamedTuple

import numpy as np

from wolfnav._jit import jit

INFEASIBLE = 1.0e3


class Eq5Terms(NamedTuple):
    """Eq (5)'s terms for one control step; positions are relative to the robot."""

    heading: float  # the robot's heading: the turn term's zero
    lookahead: float  # the length of a full-speed move
    carrot_x: float  # the point the goal term measures to
    carrot_y: float
    carrot_cost: float  # its cost-to-go (0 when it is the target)
    alpha_goal: float  # eq (5)'s weights alpha1, alpha2, alpha3
    alpha_obstacle: float
    alpha_turn: float
    radius: float  # the robot's
    penalty: float  # the infeasible moves' extra cost
    static_rel: np.ndarray  # remembered static points, (k, 2)
    static_limit2: float  # squared clearance a move must keep from them
    moving_rel: np.ndarray  # moving points at the prediction times, stacked, (3m, 2)
    moving_frac: np.ndarray  # the fraction of the move done at each prediction
    moving_limit2: float


@jit
def moving_near(
    pts: np.ndarray, vel: np.ndarray, pose: np.ndarray, reach: float, horizon: float
) -> tuple[np.ndarray, np.ndarray]:
    """The moving points (and velocities) that can come within ``reach`` of the robot
    within ``horizon`` seconds: ``|q - p| <= reach + |v| * horizon``."""
    near = np.empty_like(pts)
    near_vel = np.empty_like(vel)
    m = 0
    for i in range(pts.shape[0]):
        dx, dy = pts[i, 0] - pose[0], pts[i, 1] - pose[1]
        speed = math.sqrt(vel[i, 0] ** 2 + vel[i, 1] ** 2)
        if math.sqrt(dx * dx + dy * dy) <= reach + speed * horizon:
            near[m, 0], near[m, 1] = pts[i, 0], pts[i, 1]
            near_vel[m, 0], near_vel[m, 1] = vel[i, 0], vel[i, 1]
            m += 1
    return near[:m], near_vel[:m]


@jit
def clearance_limit2(limit: float, nearest2: float) -> float:
    """The squared clearance a move must keep from points whose nearest is ``nearest2``
    (squared) away: ``limit``, or just under the nearest when the robot is already closer
    (a wall seen late: it may not get any closer)."""
    s = min(limit, math.sqrt(nearest2) - 1e-9)
    return s * s


@jit
def eq5_terms(
    pose: np.ndarray,
    carrot: np.ndarray,
    carrot_cost: float,
    static_pts: np.ndarray,
    moving_pts: np.ndarray,
    moving_vel: np.ndarray,
    settings: np.ndarray,
) -> Eq5Terms:
    """Eq (5)'s terms for the robot at ``pose`` (x, y, heading): the carrot and its
    cost-to-go, the static points, and the moving points that can reach the move
    (:func:`moving_near`) predicted at a third, two thirds and all of the horizon.

    ``settings[0]`` is the planner's record (``swarm_step.SETTINGS``): it uses its
    ``lookahead``, ``alpha_goal``, ``alpha_obstacle``, ``alpha_turn``, ``radius``,
    ``margin``, ``reach`` and ``horizon``.
    """
    s = settings[0]
    px, py = pose[0], pose[1]
    limit = s["radius"] + s["margin"]
    k = static_pts.shape[0]
    static_rel = np.empty((k, 2))
    static2 = np.inf
    for i in range(k):
        x, y = static_pts[i, 0] - px, static_pts[i, 1] - py
        static_rel[i, 0], static_rel[i, 1] = x, y
        static2 = min(static2, x * x + y * y)
    near, vel = moving_near(moving_pts, moving_vel, pose, s["reach"], s["horizon"])
    m = near.shape[0]
    moving_rel = np.empty((3 * m, 2))
    moving_frac = np.empty(3 * m)
    now2 = np.inf
    for i in range(m):
        x, y = near[i, 0] - px, near[i, 1] - py
        now2 = min(now2, x * x + y * y)
        for a in range(3):
            tau = s["horizon"] * ((a + 1) / 3.0)
            fx, fy = x + vel[i, 0] * tau, y + vel[i, 1] * tau
            j = a * m + i
            moving_rel[j, 0], moving_rel[j, 1] = fx, fy
            moving_frac[j] = tau / s["horizon"]
    wx, wy = carrot[0] - px, carrot[1] - py
    # No feasible move costs more than the goal term at the look-ahead's far end, a
    # half-turn and the clearance floor: infeasible ones cost more than that.
    worst = s["alpha_goal"] * (math.hypot(wx, wy) + s["lookahead"] + carrot_cost)
    worst += s["alpha_turn"] * math.pi + s["alpha_obstacle"] * 1e3
    penalty = INFEASIBLE if worst < INFEASIBLE else 2.0 * worst
    static_limit2 = clearance_limit2(limit, static2) if k else 0.0
    moving_limit2 = clearance_limit2(limit, now2) if m else 0.0
    return Eq5Terms(
        heading=pose[2],
        lookahead=s["lookahead"],
        carrot_x=wx,
        carrot_y=wy,
        carrot_cost=carrot_cost,
        alpha_goal=s["alpha_goal"],
        alpha_obstacle=s["alpha_obstacle"],
        alpha_turn=s["alpha_turn"],
        radius=s["radius"],
        penalty=penalty,
        static_rel=static_rel,
        static_limit2=static_limit2,
        moving_rel=moving_rel,
        moving_frac=moving_frac,
        moving_limit2=moving_limit2,
    )


@jit
def eq5_costs(X: np.ndarray, t: Eq5Terms, out: np.ndarray) -> None:
    """Eq (5) for each row of ``X`` (heading, optional speed factor) into ``out``, NaN as
    +inf.

    Distances are handled squared: a point ``r`` (relative to the robot) is at squared
    distance ``|r|^2 - q (2 r.u - q)`` from the point ``q`` along the unit direction ``u``.
    """
    scaled = X.shape[1] > 1
    for i in range(X.shape[0]):
        phi = X[i, 0]
        reach = t.lookahead * X[i, 1] if scaled else t.lookahead
        ux, uy = math.cos(phi), math.sin(phi)
        goal = math.hypot(ux * reach - t.carrot_x, uy * reach - t.carrot_y) + t.carrot_cost
        cost = t.alpha_goal * goal + t.alpha_turn * abs(phi - t.heading)
        # Static points: distance from the swept segment (violation) and from its far end p'.
        sign = 1.0 if reach >= 0.0 else -1.0
        span = abs(reach)
        seg2 = np.inf
        clear2 = np.inf
        for j in range(t.static_rel.shape[0]):
            x, y = t.static_rel[j, 0], t.static_rel[j, 1]
            r2 = x * x + y * y
            proj = (ux * x + uy * y) * sign
            q = min(max(proj, 0.0), span)
            seg2 = min(seg2, r2 - (2.0 * proj - q) * q)
            clear2 = min(clear2, r2 - (2.0 * proj - span) * span)
        violation = max(t.static_limit2 - seg2, 0.0)
        # Moving points: distance from the robot when it is that far along its move.
        moving2 = np.inf
        for j in range(t.moving_rel.shape[0]):
            x, y = t.moving_rel[j, 0], t.moving_rel[j, 1]
            q = t.moving_frac[j] * reach
            moving2 = min(moving2, (x * x + y * y) - q * (2.0 * (ux * x + uy * y) - q))
        if t.moving_rel.shape[0]:
            violation += max(t.moving_limit2 - moving2, 0.0)
            clear2 = min(clear2, moving2)
        if t.static_rel.shape[0] or t.moving_rel.shape[0]:
            floor = 1e-3 + t.radius
            cost += t.alpha_obstacle / (max(math.sqrt(clear2), floor) - t.radius)
            if violation > 0.0:
                cost = t.penalty + cost + 100.0 * violation
        out[i] = cost if cost > -np.inf else np.inf


@jit
def eq5_fields(
    pose: np.ndarray,
    carrot: np.ndarray,
    carrot_cost: float,
    static_pts: np.ndarray,
    moving_pts: np.ndarray,
    moving_vel: np.ndarray,
    settings: np.ndarray,
) -> tuple:
    """:func:`eq5_terms` for Python callers, as a plain tuple in :class:`Eq5Terms`' field
    order (``Eq5Terms(*fields)`` names them): Numba builds a NamedTuple it returns to Python
    by calling Python code, where a Ctrl-C can land and leave the result half built."""
    t = eq5_terms(pose, carrot, carrot_cost, static_pts, moving_pts, moving_vel, settings)
    return (
        t.heading,
        t.lookahead,
        t.carrot_x,
        t.carrot_y,
        t.carrot_cost,
        t.alpha_goal,
        t.alpha_obstacle,
        t.alpha_turn,
        t.radius,
        t.penalty,
        t.static_rel,
        t.static_limit2,
        t.moving_rel,
        t.moving_frac,
        t.moving_limit2,
    )


@jit
def eq5_costs_of(X: np.ndarray, fields: tuple, out: np.ndarray) -> None:
    """:func:`eq5_costs` for Python callers, the terms as a plain tuple (``tuple(terms)``):
    Numba types a plain tuple argument several times faster than a named one."""
    eq5_costs(X, Eq5Terms(*fields), out)
