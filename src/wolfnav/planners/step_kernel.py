"""The swarm planner's path calculation as one compiled call (see :mod:`wolfnav._jit`).

After the memory and the cost-to-go are updated, a control step of
:class:`~wolfnav.planners.swarm.SwarmPlanner` keeps the moving points that can reach the
robot's move, sets up eq (5) for the pack, warm-starts and runs the optimiser, and turns the
best heading into a command. :func:`gwo_step_loops`, :func:`pso_step_loops`,
:func:`wdo_step_loops` and :func:`apso_step_loops` are those parts operation for operation,
around the optimisers' compiled runs (:mod:`wolfnav.planners.swarm_kernel`), so they give
the planner's Python its answer bit for bit: the filter's distances as ``np.linalg.norm``
computes them, eq (5)'s terms as :func:`~wolfnav.planners.cost_kernel.eq5_points_loops`,
the warm start wrapped by an exact ``math.remainder`` and clipped with Python's ``min`` and
``max``, the command as :func:`~wolfnav.planners.command_kernel.command_loops`. The run's
uniforms are drawn by the planner before the call, as ``rng.random`` draws them for
``minimize``. One call replaces some forty NumPy calls and Python lines per control step.

Each takes ``(u, head, params, step)``: the run's uniforms, how many of them start it, the
optimiser's parameters as its run hook takes them (GWO's weights ``W``; PSO's, WDO's or
APSO's rates), and ``step`` = (pose, static points, moving points, their velocities, the
last best point ((d,), or (0,) for none), ``prm``, the prediction times ``taus``, the
command's parameters, the pack size ``n``, the dimension ``d``), with ``prm`` = (carrot
relative to the robot ``wx``, ``wy``, carrot cost, infeasibility penalty, the reach of the
moving-point filter, the horizon, the clearance limit, the look-ahead, ``alpha1..3``, the
radius). Each returns the best point, its cost, and the speed and turn rate it commands.
:data:`GWO_EQ5_STEP` and the others are them compiled, or ``None`` without Numba.
"""

from __future__ import annotations

import math

import numpy as np

from wolfnav._jit import helper, kernel, py_max, py_min
from wolfnav.planners.command_kernel import command_loops, remainder
from wolfnav.planners.cost_kernel import eq5_points_loops
from wolfnav.planners.swarm_kernel import (
    APSO_EQ5_RUN,
    GWO_EQ5_RUN,
    PSO_EQ5_RUN,
    WDO_EQ5_RUN,
    apso_eq5_run_loops,
    gwo_eq5_run_loops,
    pso_eq5_run_loops,
    wdo_eq5_run_loops,
)

_points = helper(eq5_points_loops, inline=False)
_command = helper(command_loops, inline=False)
_gwo_run = GWO_EQ5_RUN if GWO_EQ5_RUN is not None else gwo_eq5_run_loops
_pso_run = PSO_EQ5_RUN if PSO_EQ5_RUN is not None else pso_eq5_run_loops
_wdo_run = WDO_EQ5_RUN if WDO_EQ5_RUN is not None else wdo_eq5_run_loops
_apso_run = APSO_EQ5_RUN if APSO_EQ5_RUN is not None else apso_eq5_run_loops
_TWO_PI = 2.0 * math.pi


def _moving_near(
    moving_pts: np.ndarray,
    moving_vel: np.ndarray,
    px: float,
    py: float,
    reach: float,
    horizon: float,
) -> tuple[np.ndarray, np.ndarray]:
    """The moving points (and velocities) that can come within ``reach`` of ``(px, py)``
    within the horizon: ``|q - p| <= reach + |v|·horizon``, each norm ``sqrt(x*x + y*y)`` as
    ``np.linalg.norm(…, axis=1)`` sums two squares."""
    m = moving_pts.shape[0]
    keep = np.empty(m, dtype=np.bool_)
    count = 0
    for i in range(m):
        dx = moving_pts[i, 0] - px
        dy = moving_pts[i, 1] - py
        vx, vy = moving_vel[i, 0], moving_vel[i, 1]
        keep[i] = math.sqrt(dx * dx + dy * dy) <= reach + math.sqrt(vx * vx + vy * vy) * horizon
        count += keep[i]
    pts = np.empty((count, 2))
    vel = np.empty((count, 2))
    k = 0
    for i in range(m):
        if keep[i]:
            pts[k, 0], pts[k, 1] = moving_pts[i, 0], moving_pts[i, 1]
            vel[k, 0], vel[k, 1] = moving_vel[i, 0], moving_vel[i, 1]
            k += 1
    return pts, vel


_moving_near = helper(_moving_near)


def _setup(step: tuple) -> tuple:
    """Eq (5)'s arrays for the pack (the fused cost's arguments), the box, the warm start's
    rows and the costs' buffer, as the planner's ``_eq5_terms``, ``_eq5_prm`` and
    ``check_x0`` compute them."""
    pose, static_pts, moving_pts, moving_vel, best, prm, taus, _, n, d = step
    px, py, heading = pose[0], pose[1], pose[2]
    wx, wy, carrot_cost, penalty, reach, horizon = prm[0], prm[1], prm[2], prm[3], prm[4], prm[5]
    limit, lookahead, a1, a2, a3, radius = prm[6], prm[7], prm[8], prm[9], prm[10], prm[11]
    near_pts, near_vel = _moving_near(moving_pts, moving_vel, px, py, reach, horizon)
    rel_t, r2, r2_min, m_t, m2, frac, now_min = _points(
        static_pts, near_pts, near_vel, px, py, taus, horizon
    )
    static_limit2 = 0.0
    if r2.shape[0]:
        s = py_min(limit, math.sqrt(r2_min) - 1e-9)
        static_limit2 = s * s
    moving_limit2 = 0.0
    if m2.shape[0]:
        s = py_min(limit, math.sqrt(now_min) - 1e-9)
        moving_limit2 = s * s
    floor = 1e-3 + radius
    eq5_prm = np.empty(13)
    eq5_prm[0], eq5_prm[1], eq5_prm[2], eq5_prm[3] = lookahead, wx, wy, carrot_cost
    eq5_prm[4], eq5_prm[5], eq5_prm[6], eq5_prm[7] = heading, a1, a2, a3
    eq5_prm[8], eq5_prm[9], eq5_prm[10] = radius, floor, penalty
    eq5_prm[11], eq5_prm[12] = static_limit2, moving_limit2
    lo = np.empty(d)
    hi = np.empty(d)
    lo[0], hi[0] = heading - math.pi, heading + math.pi
    if d == 2:
        lo[1], hi[1] = -1.0, 1.0
    rows = np.empty((1 if best.shape[0] else 0, d))
    if best.shape[0]:
        for j in range(d):
            v = heading + remainder(best[0] - heading, _TWO_PI) if j == 0 else best[j]
            rows[0, j] = py_min(py_max(v, lo[j]), hi[j])
    buffers = (np.empty((n, 2)), np.empty((n, rel_t.shape[1])), np.empty((n, m_t.shape[1])))
    args = (rel_t, r2, m_t, m2, frac, eq5_prm, *buffers)
    return args, lo, hi, rows, np.empty(n)


_setup = helper(_setup, inline=False)


def _finish(x: np.ndarray, fun: float, step: tuple) -> tuple[np.ndarray, float, float, float]:
    """The best point, its cost, and the speed and turn rate the planner's ``_command``
    gives for it."""
    factor = x[1] if step[9] == 2 else 1.0
    speed, turn_rate = _command(step[0], x[0], factor, step[1], step[7])
    return x, fun, speed, turn_rate


_finish = helper(_finish)


def gwo_step_loops(u: np.ndarray, head: int, W: np.ndarray, step: tuple) -> tuple:
    """GWO's run (``gwo_eq5_run_loops``) on this step's eq (5), then the command."""
    args, lo, hi, rows, out = _setup(step)
    x, fun, _ = _gwo_run(u[:head], u[head:], lo, hi, rows, W, args, out)
    return _finish(x, fun, step)


def pso_step_loops(u: np.ndarray, head: int, rates: tuple, step: tuple) -> tuple:
    """PSO's run (``pso_eq5_run_loops``) on this step's eq (5), then the command."""
    args, lo, hi, rows, out = _setup(step)
    x, fun, _ = _pso_run(u[:head], u[head:], lo, hi, rows, rates, args, out)
    return _finish(x, fun, step)


def wdo_step_loops(u: np.ndarray, head: int, rates: tuple, step: tuple) -> tuple:
    """WDO's run (``wdo_eq5_run_loops``) on this step's eq (5), then the command."""
    args, lo, hi, rows, out = _setup(step)
    x, fun, _ = _wdo_run(u[:head], u[head:], lo, hi, rows, rates, args, out)
    return _finish(x, fun, step)


def apso_step_loops(u: np.ndarray, head: int, rates: tuple, step: tuple) -> tuple:
    """APSO's run (``apso_eq5_run_loops``, its uniforms split as ``pso.apso_slabs`` splits
    them) on this step's eq (5), then the command."""
    args, lo, hi, rows, _ = _setup(step)
    n, d = step[8], step[9]
    nd = n * d
    whole = u[head:]
    T = whole.shape[0] // (2 * nd + 5)
    R = whole.reshape(T, 2 * nd + 5)
    r1 = np.ascontiguousarray(R[:, :nd]).reshape(T, n, d)
    r2 = np.ascontiguousarray(R[:, nd : 2 * nd]).reshape(T, n, d)
    x, fun, _ = _apso_run(u[:head], R, r1, r2, lo, hi, rows, rates, args)
    return _finish(x, fun, step)


GWO_EQ5_STEP = kernel(gwo_step_loops)
PSO_EQ5_STEP = kernel(pso_step_loops)
WDO_EQ5_STEP = kernel(wdo_step_loops)
APSO_EQ5_STEP = kernel(apso_step_loops)
