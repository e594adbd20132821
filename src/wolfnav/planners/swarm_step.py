"""The swarm planner's path calculation as one compiled call, and its command.

After sensing, a control step of :class:`~wolfnav.planners.swarm.SwarmPlanner` sets up eq
(5) (:func:`~wolfnav.planners.eq5.eq5_terms`), runs the optimizer on it, and turns the best
heading into a command. :func:`plan_gwo`, :func:`plan_pso`, :func:`plan_apso` and
:func:`plan_wdo` do all three in one call: each is its optimizer's ``_minimize`` loop with
eq (5) (:func:`~wolfnav.planners.eq5.eq5_costs`) as the cost, calling the same compiled
update steps (:mod:`wolfnav.optim`). The run's uniforms are drawn by the planner, as
``minimize`` draws them, so the run is the one ``minimize`` would make. (The loop is here,
not in :mod:`wolfnav.optim` with the cost passed in: Numba does not cache functions that
take a compiled function as an argument.)

The planner's constants live in one record of dtype :data:`SETTINGS` (named fields, and
cheap to pass to compiled code).
"""

from __future__ import annotations

import math

import numpy as np

from wolfnav._jit import jit
from wolfnav.optim.apso import EXPLORATION, apso_update
from wolfnav.optim.base import initial_pack
from wolfnav.optim.gwo import first_leaders, gwo_move, merge_leaders
from wolfnav.optim.pso import first_bests, global_best, personal_best, swarm_move, swarm_start
from wolfnav.optim.wdo import wdo_start, wind_move
from wolfnav.planners.eq5 import eq5_costs, eq5_terms
from wolfnav.planners.sensed import moves_clear_of

SETTINGS = np.dtype(
    [
        ("lookahead", "f8"),  # length of a full-speed candidate move (m)
        ("alpha_goal", "f8"),  # eq (5)'s weights
        ("alpha_obstacle", "f8"),
        ("alpha_turn", "f8"),
        ("radius", "f8"),  # the robot's (m)
        ("margin", "f8"),  # the safety margin beyond the radius (m)
        ("reach", "f8"),  # how far points matter: lookahead + radius + margin (m)
        ("horizon", "f8"),  # how far ahead moving points are predicted (s)
        ("max_turn_rate", "f8"),
        ("dt", "f8"),
        ("max_speed", "f8"),
        ("n_dims", "i8"),  # 1: heading; 2: heading and speed factor
    ]
)


@jit
def remainder(x: float, y: float) -> float:
    """``math.remainder(x, y)`` for a finite ``x`` and ``y > 0``: ``x - n*y`` with ``n`` the
    nearest integer to ``x / y``, ties to even (exact: ``fmod``, then one exact step)."""
    r = np.fmod(x, y)
    half = 0.5 * y
    if abs(r) > half or (abs(r) == half and abs(np.fmod(x, 2.0 * y)) >= y):
        r -= math.copysign(y, r)
    return r


@jit
def command(
    pose: np.ndarray, phi: float, factor: float, static_pts: np.ndarray, settings: np.ndarray
) -> tuple[float, float]:
    """Speed and turn rate towards heading ``phi``: turn within the turn-rate limit, drive
    at ``factor`` of full speed scaled by the alignment left, stop if the step is unsafe."""
    s = settings[0]
    heading = pose[2]
    turn_rate = max(
        -s["max_turn_rate"], min(s["max_turn_rate"], remainder(phi - heading, 2 * np.pi) / s["dt"])
    )
    new_heading = heading + turn_rate * s["dt"]
    speed = s["max_speed"] * factor * max(0.0, math.cos(remainder(phi - new_heading, 2 * np.pi)))
    if speed != 0.0:
        end = np.empty(2)
        end[0] = pose[0] + speed * s["dt"] * math.cos(new_heading)
        end[1] = pose[1] + speed * s["dt"] * math.sin(new_heading)
        limit = s["radius"] + 0.5 * s["margin"]
        if not moves_clear_of(pose[:2], end.reshape(1, 2), static_pts, limit)[0]:
            speed = 0.0
    return speed, turn_rate


@jit
def finish(
    sensed: tuple, x: np.ndarray, fun: float, penalty: float, settings: np.ndarray
) -> tuple[np.ndarray, float, float, float, float]:
    """The end of a path calculation: the best point ``x``, its cost, eq (5)'s penalty of
    an infeasible move, and the :func:`command` towards ``x`` (its speed factor ``x[1]``
    when there is one), checked against the static points and the moving ones where they
    are now (the tracker takes some hits of static walls for moving ones: a step checked
    against the static points alone drove into them). Plain numbers and arrays only: Numba
    builds a NamedTuple it returns to Python by calling Python code, where a Ctrl-C can land
    and leave the result half built (CPython then raises SystemError, or the process
    crashes)."""
    factor = x[1] if x.shape[0] == 2 else 1.0
    near = np.concatenate((sensed[3], sensed[4]))  # every point sensed now, moving ones too
    speed, turn_rate = command(sensed[0], x[0], factor, near, settings)
    return x, fun, penalty, speed, turn_rate


@jit
def search_box(
    heading: float, best: np.ndarray, settings: np.ndarray
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """The optimizer's box, heading ± pi (and the speed factor in [-1, 1]), and its warm
    start: the last best point ``best`` (``(0,)`` for none), its heading wrapped to within
    pi of ``heading``, clipped into the box (``(0, d)`` rows for none)."""
    d = settings[0]["n_dims"]
    lo = np.empty(d)
    hi = np.empty(d)
    lo[0], hi[0] = heading - np.pi, heading + np.pi
    if d == 2:
        lo[1], hi[1] = -1.0, 1.0
    x0 = np.empty((1 if best.shape[0] else 0, d))
    if best.shape[0]:
        for j in range(d):
            v = heading + remainder(best[0] - heading, 2 * np.pi) if j == 0 else best[j]
            x0[0, j] = min(max(v, lo[j]), hi[j])
    return lo, hi, x0


@jit
def plan_gwo(
    sensed: tuple,
    best: np.ndarray,
    u: np.ndarray,
    head: int,
    sched: np.ndarray,
    settings: np.ndarray,
) -> tuple[np.ndarray, float, float, float, float]:
    """One path calculation with GWO: eq (5) set up from ``sensed`` (:func:`eq5_terms`'s
    arguments before the settings: pose, carrot, its cost, static points, moving points and
    velocities), ``GWO._minimize``'s loop on it (``sched`` its schedule, ``u`` the run's
    uniforms, the first ``head`` of them the start's), the command. Returns
    :func:`finish`'s tuple."""
    terms = eq5_terms(*sensed, settings)
    lo, hi, x0 = search_box(sensed[0][2], best, settings)
    X = initial_pack(u[:head], lo, hi, x0)
    n, d = X.shape
    T = sched.shape[0]
    c = np.empty(n)
    eq5_costs(X, terms, c)
    leaders, leader_costs = first_leaders(X, c)
    r = u[head:].reshape(2, T, 3, n, d)
    for t in range(T):
        gwo_move(X, leaders, r[0, t], r[1, t], sched[t], lo, hi)
        eq5_costs(X, terms, c)
        merge_leaders(leaders, leader_costs, X, c)
    return finish(sensed, leaders[0].copy(), leader_costs[0], terms.penalty, settings)


@jit
def plan_pso(
    sensed: tuple,
    best: np.ndarray,
    u: np.ndarray,
    head: int,
    rates: tuple,
    settings: np.ndarray,
) -> tuple[np.ndarray, float, float, float, float]:
    """:func:`plan_gwo` with PSO's loop (``rates`` as ``PSO.rates()``)."""
    w_start, w_end, c1, c2, v_max = rates
    terms = eq5_terms(*sensed, settings)
    lo, hi, x0 = search_box(sensed[0][2], best, settings)
    X, V, vmax = swarm_start(u[:head], lo, hi, x0, v_max)
    n, d = X.shape
    T = (u.shape[0] - head) // (2 * n * d)
    pc = np.empty(n)
    eq5_costs(X, terms, pc)
    P, _, G, gf = first_bests(X, pc)
    r = u[head:].reshape(T, 2, n, d)
    c = np.empty(n)
    for t in range(T):
        w = w_start + (w_end - w_start) * (t / max(T - 1, 1))
        swarm_move(X, V, P, G, r[t, 0], r[t, 1], c1, c2, w, vmax, lo, hi)
        eq5_costs(X, terms, c)
        g = personal_best(c, pc, P, X)
        if pc[g] < gf:
            gf = pc[g]
            for j in range(d):
                G[j] = P[g, j]
    return finish(sensed, G, gf, terms.penalty, settings)


@jit
def plan_apso(
    sensed: tuple,
    best: np.ndarray,
    u: np.ndarray,
    head: int,
    rates: tuple,
    settings: np.ndarray,
) -> tuple[np.ndarray, float, float, float, float]:
    """:func:`plan_gwo` with APSO's loop (``rates`` as ``APSO.rates()``)."""
    c_start, delta_min, delta_max, sigma_max, sigma_min, v_max = rates
    terms = eq5_terms(*sensed, settings)
    lo, hi, x0 = search_box(sensed[0][2], best, settings)
    X, V, vmax = swarm_start(u[:head], lo, hi, x0, v_max)
    n, d = X.shape
    nd = n * d
    T = (u.shape[0] - head) // (2 * nd + 5)
    r = u[head:].reshape(T, 2 * nd + 5)
    pc = np.empty(n)
    eq5_costs(X, terms, pc)
    c = pc.copy()
    P, g, G, gf = first_bests(X, pc)
    carried = (EXPLORATION, c_start, c_start)
    deltas = (delta_min, delta_max - delta_min)
    for t in range(T):
        r1 = np.ascontiguousarray(r[t, :nd]).reshape(n, d)
        r2 = np.ascontiguousarray(r[t, nd : 2 * nd]).reshape(n, d)
        sigma = sigma_max - (sigma_max - sigma_min) * (t / T)
        extra = np.ascontiguousarray(r[t, 2 * nd :])
        step = (X, V, P, G, c, g, carried, r1, r2, extra, sigma, deltas)
        carried = apso_update(*step, vmax, lo, hi)
        eq5_costs(X, terms, c)
        g, gf = global_best(c, pc, P, X, G, gf)
    return finish(sensed, G, gf, terms.penalty, settings)


@jit
def plan_wdo(
    sensed: tuple,
    best: np.ndarray,
    u: np.ndarray,
    head: int,
    rates: tuple,
    settings: np.ndarray,
) -> tuple[np.ndarray, float, float, float, float]:
    """:func:`plan_gwo` with WDO's loop (``rates`` as ``WDO.rates()``)."""
    terms = eq5_terms(*sensed, settings)
    lo, hi, x0 = search_box(sensed[0][2], best, settings)
    X, U, V = wdo_start(u[:head], lo, hi, x0, rates[4])
    n, d = X.shape
    T = (u.shape[0] - head) // (n * d)
    r = u[head:].reshape(T, n, d)
    p = np.empty(n)
    eq5_costs(X, terms, p)
    b = np.argmin(p)
    UB = U[b].copy()
    xb = X[b].copy()
    fb = p[b]
    for t in range(T):
        wind_move(U, V, X, p, UB, r[t], rates, lo, hi)
        eq5_costs(X, terms, p)
        b = np.argmin(p)
        if p[b] < fb:
            fb = p[b]
            for j in range(d):
                UB[j] = U[b, j]
                xb[j] = X[b, j]
    return finish(sensed, xb, fb, terms.penalty, settings)
