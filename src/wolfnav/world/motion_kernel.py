"""The moving obstacles' positions at a time, as compiled loops (see :mod:`wolfnav._jit`).

:func:`linear_loops` and :func:`waypoint_loops` are the arithmetic of
``_LinearKernel.__call__`` and ``_WaypointKernel.__call__`` of :mod:`wolfnav.world.motion`
(offsets and velocities of every motion of one type at time ``t``), operation for operation,
with NumPy's ``mod`` (:func:`_mod`: Python's ``%``, which rounds as NumPy's does);
:func:`moved_loops` is ``_ShapeSet.moved`` (the shapes' circles and segments translated by
their owners' offsets). The simulator asks for them at every step of a scenario with moving
obstacles (its collision check and the lidar). :data:`LINEAR`, :data:`WAYPOINTS` and
:data:`MOVED` are them compiled, or ``None`` without Numba.
"""

from __future__ import annotations

import numpy as np

from wolfnav._jit import fmax, fmin, helper, kernel


def _mod(a: float, b: float) -> float:
    """``numpy.mod(a, b)`` of two floats (``b`` not zero): the remainder with ``b``'s sign,
    which is Python's ``%`` (``fmod``, then ``b`` added when the signs differ), compiled or
    not."""
    return a % b


_mod = helper(_mod)


def linear_loops(
    v: np.ndarray,
    bounce: np.ndarray,
    lo: np.ndarray,
    span: np.ndarray,
    has_room: np.ndarray,
    t: float,
    off: np.ndarray,
    vel: np.ndarray,
) -> None:
    """Offsets ``off`` and velocities ``vel`` (m, 2) at time ``t`` of constant velocities
    ``v``; a ``bounce`` row reflects off its box (``lo``, ``span``, ``has_room`` per axis)."""
    for i in range(v.shape[0]):
        for j in range(2):
            free = v[i, j] * t
            if not bounce[i]:
                off[i, j] = free
                vel[i, j] = v[i, j]
                continue
            u = _mod(free - lo[i, j], 2.0 * span[i, j])
            forward = u <= span[i, j]
            if has_room[i, j]:
                off[i, j] = lo[i, j] + (u if forward else 2.0 * span[i, j] - u)
                vel[i, j] = v[i, j] if forward else -v[i, j]
            else:
                off[i, j] = 0.0
                vel[i, j] = 0.0


LINEAR = kernel(linear_loops)


def waypoint_loops(
    start: np.ndarray,
    unit: np.ndarray,
    arc: np.ndarray,
    origin: np.ndarray,
    total: np.ndarray,
    speed: np.ndarray,
    loop: np.ndarray,
    t: float,
    off: np.ndarray,
    vel: np.ndarray,
) -> None:
    """Offsets ``off`` and velocities ``vel`` (m, 2) at time ``t`` along polylines: segment
    ``k`` of row ``i`` starts at ``start[i, k]`` with direction ``unit[i, k]`` at arc length
    ``arc[i, k]`` (``inf`` past the row's last); ``loop`` rows go round, the others stop."""
    for i in range(start.shape[0]):
        travelled = speed[i] * t
        if loop[i]:
            along = _mod(travelled, total[i])
        else:
            along = fmin(fmax(travelled, 0.0), total[i])
        count = 0
        for k in range(arc.shape[1]):
            if arc[i, k] <= along:
                count += 1
        k = max(count - 1, 0)
        moving = loop[i] or (travelled >= 0.0 and travelled < total[i])
        for j in range(2):
            position = start[i, k, j] + (along - arc[i, k]) * unit[i, k, j]
            off[i, j] = position - origin[i, j]
            vel[i, j] = speed[i] * unit[i, k, j] if moving else 0.0


WAYPOINTS = kernel(waypoint_loops)


def moved_loops(
    circles: np.ndarray,
    circle_owner: np.ndarray,
    segments: np.ndarray,
    segment_owner: np.ndarray,
    offsets: np.ndarray,
    moved_circles: np.ndarray,
    moved_segments: np.ndarray,
) -> None:
    """The circles (c, 3) and segments (s, 4) with each shape translated by its owner's
    offset."""
    for i in range(circles.shape[0]):
        o = circle_owner[i]
        moved_circles[i, 0] = circles[i, 0] + offsets[o, 0]
        moved_circles[i, 1] = circles[i, 1] + offsets[o, 1]
        moved_circles[i, 2] = circles[i, 2]
    for i in range(segments.shape[0]):
        o = segment_owner[i]
        for j in range(4):
            moved_segments[i, j] = segments[i, j] + offsets[o, j % 2]


MOVED = kernel(moved_loops)
