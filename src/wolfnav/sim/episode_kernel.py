"""The episode's stuck rule, and a control step's motion and checks, as compiled loops (see
:mod:`wolfnav._jit`).

The rule asks whether every position of the last ``stuck_window`` seconds lies less than
``stuck_progress`` from the first of them: ``np.linalg.norm(recent - recent[0], axis=1)``
over a few hundred rows, every control step. :func:`stayed_loops` computes the same
distances (``sqrt(dx*dx + dy*dy)``, NumPy's sum of two squares) and stops at the first one
that is not below the bound, which gives the same answer. :data:`STAYED` is it compiled, or
``None`` without Numba. :data:`MOVE_AND_CHECK` (:func:`move_and_check_loops`) is the robot's
motion, its static clearance and the stuck rule of one step in a world of shapes, in one call.
"""

from __future__ import annotations

import math

import numpy as np

from wolfnav._jit import kernel, py_max, py_min
from wolfnav.robot.angle_kernel import wrap_one
from wolfnav.world.distance_kernel import SIGNED_DISTANCE, signed_distance_loops

_signed_distance = SIGNED_DISTANCE if SIGNED_DISTANCE is not None else signed_distance_loops


def stayed_loops(trajectory: np.ndarray, start: int, stop: int, progress: float) -> bool:
    """Whether rows ``start .. stop - 1`` of ``trajectory`` (n, >= 2) all lie less than
    ``progress`` from row ``start`` (a NaN distance is not less)."""
    x0 = trajectory[start, 0]
    y0 = trajectory[start, 1]
    for i in range(start, stop):
        dx = trajectory[i, 0] - x0
        dy = trajectory[i, 1] - y0
        if not math.sqrt(dx * dx + dy * dy) < progress:
            return False
    return True


STAYED = kernel(stayed_loops)
_stayed = STAYED if STAYED is not None else stayed_loops


def stayed(trajectory: np.ndarray, start: int, stop: int, progress: float) -> bool:
    """The stuck rule over rows ``start .. stop - 1`` (compiled, or NumPy's norm)."""
    if STAYED is not None:
        return bool(STAYED(trajectory, start, stop, progress))
    recent = trajectory[start:stop, :2]
    return bool(np.linalg.norm(recent - recent[0], axis=1).max() < progress)


def move_and_check_loops(
    pose: np.ndarray,
    speed: float,
    turn_rate: float,
    motion: tuple[float, float, float, float],
    trajectory: np.ndarray,
    steps: int,
    shapes: tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray, np.ndarray],
    stuck: tuple[int, float],
) -> tuple[np.ndarray, float, bool]:
    """One control step's motion and checks in a world of static shapes: the new pose
    (:meth:`~wolfnav.robot.kinematics.Unicycle.advance` with ``motion`` = (max speed, max
    turn rate, dt, radius), Python's ``min``/``max`` and the C library's ``fmod``, ``cos``
    and ``sin``), written to ``trajectory[steps]``; its static gap (the signed distance of
    :func:`~wolfnav.world.distance_kernel.signed_distance_loops` to ``shapes`` = (circles,
    segments, ring starts, the bounds' centre and half sizes) minus the radius); and the
    stuck rule over the last ``stuck`` = (window, progress) rows, False before a window."""
    max_speed, max_turn, dt, radius = motion
    v = py_min(py_max(speed, -max_speed), max_speed)
    w = py_min(py_max(turn_rate, -max_turn), max_turn)
    heading = wrap_one(pose[2] + w * dt)
    dist = v * dt
    new = np.empty(3)
    new[0] = pose[0] + dist * math.cos(heading)
    new[1] = pose[1] + dist * math.sin(heading)
    new[2] = heading
    for j in range(3):
        trajectory[steps, j] = new[j]
    circles, segments, ring_starts, center, half = shapes
    gap = np.empty(1)
    _signed_distance(new[:2].reshape(1, 2), circles, segments, ring_starts, center, half, True, gap)
    window, progress = stuck
    stayed = steps >= window and _stayed(trajectory, steps - window, steps + 1, progress)
    return new, gap[0] - radius, stayed


MOVE_AND_CHECK = kernel(move_and_check_loops)
