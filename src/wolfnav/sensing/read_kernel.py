"""A lidar read among shapes as one compiled call (see :mod:`wolfnav._jit`).

:func:`read_shapes_loops` is :meth:`wolfnav.sensing.lidar.Lidar.read` of a world without a
grid or noise, its parts in order: the beam angles wrapped about the heading
(:func:`~wolfnav.robot.angle_kernel.wrap_loops`), their ``cos`` and ``sin``
(:func:`wolfnav._jit.trig_loops`, the C library's, used only where they are checked to be
NumPy's), the segments' and circles' largest inverse ranges
(:mod:`~wolfnav.sensing.ray_kernel`, their ``np.maximum``), the ranges and hits
(:func:`~wolfnav.sensing.scan_kernel.ranges_loops`) and the hit points
(:func:`~wolfnav.sensing.scan_kernel.hit_points_loops`). Where one of the obstacle kernels
leaves the answer to NumPy (it returns False), so does this one. :data:`READ_SHAPES` is it
compiled, or ``None`` without Numba or where the probes of this machine's BLAS and
``cos``/``sin`` fail.
"""

from __future__ import annotations

import numpy as np

from wolfnav._jit import (
    blas_is_fma_chain,
    fmax,
    gated,
    helper,
    kernel,
    trig_loops,
    trig_matches_numpy,
)
from wolfnav.robot.angle_kernel import wrap_loops
from wolfnav.sensing.ray_kernel import circles_inverse_loops, segments_inverse_loops
from wolfnav.sensing.scan_kernel import hit_points_loops, ranges_loops

_wrap = helper(wrap_loops)
_trig = helper(trig_loops)
_segments = helper(segments_inverse_loops, inline=False)
_circles = helper(circles_inverse_loops, inline=False)
_ranges = helper(ranges_loops)
_hit_points = helper(hit_points_loops)


def read_shapes_loops(
    relative: np.ndarray,
    heading: float,
    origin: np.ndarray,
    limits: tuple[float, float, float],
    segments: np.ndarray,
    smap: np.ndarray,
    cull: bool,
    circles: tuple[np.ndarray, np.ndarray, np.ndarray],
) -> tuple[bool, np.ndarray, np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """One read: whether it was answered here, the angles (b,), directions (3, b: ``cos``,
    ``sin``, ones), ranges, hits and hit points ((h, 2), in beam order).

    ``limits`` = (max range, the smallest inverse range that still means nothing, the
    contact tolerance); ``segments`` (k, 4) with the segment map ``smap`` and ``cull`` as
    ``segments_inverse_loops`` takes them; ``circles`` = (centres relative to the origin
    and radii (3, m), their ``kappa`` (m,), the circle map), m = 0 for none.
    """
    max_range, floor, tol = limits
    b = relative.shape[0]
    angles = np.empty(b)
    _wrap(relative, heading, True, angles)
    dirs = np.empty((3, b))
    pairs = np.empty((b, 2))
    _trig(angles, pairs)
    for i in range(b):
        dirs[0, i] = pairs[i, 0]
        dirs[1, i] = pairs[i, 1]
        dirs[2, i] = 1.0
    ranges = np.empty(b)
    hits = np.empty(b, dtype=np.bool_)
    points = np.empty((0, 2))
    crel, kappa, cmap = circles
    k, m = segments.shape[0], crel.shape[1]
    if k:
        x = np.empty((6, k))
        if not _segments(segments, origin, smap, dirs[:2], max_range, tol, cull, x, ranges):
            return False, angles, dirs, ranges, hits, points
    if m:
        got = np.empty(b)
        if not _circles(crel, kappa, cmap, dirs, got):
            return False, angles, dirs, ranges, hits, points
        for i in range(b):
            ranges[i] = fmax(ranges[i], got[i]) if k else got[i]
    if not (k or m):  # nothing in play: every beam misses
        for i in range(b):
            ranges[i] = max_range
            hits[i] = False
    else:
        _ranges(ranges, floor, max_range, hits)
    points = np.empty((b, 2))
    n = _hit_points(origin, ranges, hits, dirs, points)
    return True, angles, dirs, ranges, hits, points[:n].copy()


# READ_SHAPES is made at its first access (the probes run then).
__getattr__ = gated(
    globals(),
    {
        "READ_SHAPES": lambda: (
            kernel(read_shapes_loops) if blas_is_fma_chain() and trig_matches_numpy() else None
        ),
    },
)
