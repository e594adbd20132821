"""Signed distance to stacked shapes and the walls, as one compiled loop (see
:mod:`wolfnav._jit`).

:func:`signed_distance_loops` is :func:`wolfnav.world.scenario._stack_signed_distance` (and,
when asked, the walls of :meth:`wolfnav.world.scenario.World.wall_clearance`), with the same
IEEE operations in the same order: the discs' ``sqrt(dx² + dy²) − r``, each edge's clamped
projection and ``sqrt``, the even-odd parity per ring, NumPy's ``minimum`` rules.
:data:`SIGNED_DISTANCE` is it compiled, or ``None`` without Numba. The simulator's collision
check calls it for one point every control step.
"""

from __future__ import annotations

import math

import numpy as np

from wolfnav._jit import fmax, fmin, kernel


def signed_distance_loops(
    pts: np.ndarray,
    circles: np.ndarray,
    segments: np.ndarray,
    ring_starts: np.ndarray,
    center: np.ndarray,
    half: np.ndarray,
    walls: bool,
    out: np.ndarray,
) -> None:
    """Write to ``out[n]`` the signed distance from ``pts[n]`` to the discs ``circles``
    and the closed rings of ``segments`` (ring i owns ``segments[ring_starts[i]:`` the next
    start ``]``), and with ``walls`` the minimum with minus the box distance to the walls
    around ``center`` with half sizes ``half``."""
    rings = ring_starts.shape[0]
    for n in range(pts.shape[0]):
        px = pts[n, 0]
        py = pts[n, 1]
        best = math.inf
        if circles.shape[0]:
            near = math.inf
            for m in range(circles.shape[0]):
                rx = px - circles[m, 0]
                ry = py - circles[m, 1]
                near = fmin(near, math.sqrt(rx * rx + ry * ry) - circles[m, 2])
            best = fmin(best, near)
        if segments.shape[0]:
            near = math.inf
            inside = False
            for i in range(rings):
                stop = ring_starts[i + 1] if i + 1 < rings else segments.shape[0]
                parity = False
                for k in range(ring_starts[i], stop):
                    x1 = segments[k, 0]
                    y1 = segments[k, 1]
                    x2 = segments[k, 2]
                    y2 = segments[k, 3]
                    dx = x2 - x1
                    dy = y2 - y1
                    dd = dx * dx + dy * dy
                    safe = dd if dd > 0 else 1.0
                    rx = px - x1
                    ry = py - y1
                    t = fmin(fmax((rx * dx + ry * dy) / safe, 0.0), 1.0)
                    ex = rx - t * dx
                    ey = ry - t * dy
                    near = fmin(near, math.sqrt(ex * ex + ey * ey))
                    if (y1 > py) != (y2 > py):
                        x_cross = x1 + (py - y1) * (x2 - x1) / (dy if y2 != y1 else 1.0)
                        if px < x_cross:
                            parity = not parity
                inside = inside or parity
            best = fmin(best, -near if inside else near)
        if walls:
            qx = abs(px - center[0]) - half[0]
            qy = abs(py - center[1]) - half[1]
            ox = fmax(qx, 0.0)
            oy = fmax(qy, 0.0)
            box = math.sqrt(ox * ox + oy * oy) + fmin(fmax(qx, qy), 0.0)
            best = fmin(-box, best)
        out[n] = best


SIGNED_DISTANCE = kernel(signed_distance_loops)
