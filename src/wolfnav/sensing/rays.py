"""Exact 2-D ray casting against circles and line segments, as compiled loops.

A beam is the ray ``o + t·d``, ``d = (cos a, sin a)``, ``t ≥ 0``; its range is the smallest
``t`` at which it meets a circle boundary or a segment, or ``max_range`` when that is farther
or there is none. The loops work with the *inverse* range ``1/t``, so "no hit" is any value
≤ 0 and the nearest hit is the largest value over the obstacles:

- segment ``p → q`` (relative to ``o``, ``s = q − p``, ``w = cross(p, s) ≠ 0``):
  ``1/t = cross(d, s) / w``. The hit lies on the segment iff ``|n| ≤ 1/t`` with
  ``n = cross(d, p + q) / w`` (segment parameter ``u ∈ [0, 1]``, which also forces ``t > 0``),
  so ``min(1/t, K(1/t − n), K(1/t + n))`` is ``1/t`` for a hit and ≤ 0 for a miss (``K`` a
  large constant, below).
- circle (centre ``c`` relative to ``o``, radius ``r``, ``κ = |c|² − r² > 0``):
  ``1/t = (g + √((r − h)(r + h))) / κ`` with ``g = d·c`` and ``h = cross(d, c)``: the
  cancellation-free form of the near root. Beams pointing away give a negative value.

Tolerances (far above rounding error, far below anything physical):

- a segment is lengthened by ``1e-10`` of its length at each end, so a beam through an
  endpoint or through a vertex shared by two edges is not lost to rounding. ``K`` is
  ``50 / 1e-10``: only a beam through the outermost 1 % of that extension gets a range
  between hit and miss;
- a beam passing within ``1e-10·r`` of a circle counts as tangent and hits it;
- an origin on or inside a circle (``κ ≤ 0``), or within ``tol = 1e-10·max_range`` of a
  segment, is a robot in collision, and every beam then returns 0;
- a segment whose line passes within ``tol`` of the origin can only be met by a beam running
  along it, which hits the segment's nearer endpoint (the first point of the overlap) when it
  passes within ``2·tol`` of it; other beams parallel to a segment miss it;
- segments whose bounding disc lies beyond ``max_range`` are skipped (exact: they cannot be
  hit).
"""

from __future__ import annotations

import math

import numpy as np
from numpy.typing import ArrayLike, NDArray

from wolfnav._jit import jit
from wolfnav.errors import ParameterError

__all__ = ["cast_rays", "cast_shapes"]

U_TOL = 1e-10
SHARP = 50.0 / U_TOL
TANGENT_TOL = 1e-10
CONTACT_TOL = 1e-10


@jit
def cast_shapes(
    origin: np.ndarray,
    dirs: np.ndarray,
    max_range: float,
    circles: np.ndarray,
    segments: np.ndarray,
    ranges: np.ndarray,
) -> None:
    """Write to ``ranges`` (b,) the range along each unit direction ``dirs[:, i]`` (2, b) from
    ``origin`` (2,) to the first of ``circles`` (m, 3: cx, cy, r) and ``segments`` (k, 4:
    x1, y1, x2, y2), at most ``max_range``; all 0 when the origin is in contact with one."""
    nb = dirs.shape[1]
    ox, oy = origin[0], origin[1]
    tol = CONTACT_TOL * max_range
    best = np.zeros(nb)
    # Segments: six linear forms in d per segment, divided by w, then every beam.
    shrink = 1.0 / (1.0 + 2.0 * U_TOL)
    for j in range(segments.shape[0]):
        px, py = segments[j, 0] - ox, segments[j, 1] - oy
        qx, qy = segments[j, 2] - ox, segments[j, 3] - oy
        sx, sy = qx - px, qy - py
        w = px * sy - py * sx
        length = math.hypot(sx, sy)
        if not abs(w) > tol * length:  # the line passes within tol of the sensor
            ss = sx * sx + sy * sy
            u = min(max(-(px * sx + py * sy) / ss if ss > 0.0 else 0.0, 0.0), 1.0)
            if (px + u * sx) ** 2 + (py + u * sy) ** 2 <= tol * tol:  # on the segment
                ranges[:] = 0.0
                return
            for i in range(nb):
                dx, dy = dirs[0, i], dirs[1, i]
                near = math.inf
                for ex, ey in ((px, py), (qx, qy)):
                    along = ex * dx + ey * dy
                    if abs(ey * dx - ex * dy) <= 2.0 * tol and along > 0.0:
                        near = min(near, along)
                best[i] = max(best[i], 1.0 / near)
            continue
        if math.hypot(px + qx, py + qy) > length + 2.0 * max_range:
            continue  # its bounding disc is out of range
        ix, iy = sy / w, -sx / w  # 1/t
        nx, ny = shrink * (py + qy) / w, -shrink * (px + qx) / w  # n
        for i in range(nb):
            dx, dy = dirs[0, i], dirs[1, i]
            inv = ix * dx + iy * dy
            n = nx * dx + ny * dy
            low = min(inv, SHARP * (inv - n), SHARP * (inv + n))
            best[i] = max(best[i], low)
    # Circles.
    widen = math.sqrt(1.0 + 2.0 * TANGENT_TOL)
    for j in range(circles.shape[0]):
        cx, cy, r = circles[j, 0] - ox, circles[j, 1] - oy, circles[j, 2]
        kappa = cx * cx + cy * cy - r * r
        if kappa <= 0.0:
            ranges[:] = 0.0
            return
        for i in range(nb):
            dx, dy = dirs[0, i], dirs[1, i]
            h = dx * cy - dy * cx
            if (widen * r - h) * (widen * r + h) >= 0.0:
                g = dx * cx + dy * cy
                inv = (g + math.sqrt(max((r - h) * (r + h), 0.0))) / kappa
                best[i] = max(best[i], inv)
    for i in range(nb):
        ranges[i] = min(1.0 / best[i], max_range) if best[i] > 0.0 else max_range


def all_finite(x: NDArray) -> bool:
    """True when no entry is NaN or ±inf."""
    return bool(np.isfinite(x).all())


def obstacles(a: ArrayLike, cols: int, name: str) -> NDArray[np.float64]:
    """``a`` as a C-contiguous float64 (n, cols) array of finite numbers (or ParameterError)."""
    arr = np.ascontiguousarray(a, dtype=np.float64)
    if arr.size == 0:
        return np.empty((0, cols))
    if arr.ndim != 2 or arr.shape[1] != cols:
        raise ParameterError(f"{name} must have shape (n, {cols}), got {arr.shape}")
    if not all_finite(arr):
        raise ParameterError(f"{name} must be finite")
    if cols == 3 and np.min(arr[:, 2]) < 0.0:
        raise ParameterError("circle radii must be non-negative")
    return arr


def max_range_of(value: float) -> float:
    """``value`` as a positive finite range (or ParameterError)."""
    try:
        r = float(value)
    except (TypeError, ValueError):
        raise ParameterError(f"max_range must be a number, got {value!r}") from None
    if not (math.isfinite(r) and r > 0.0):
        raise ParameterError(f"max_range must be positive and finite, got {value!r}")
    return r


def ray_inputs(
    origin: ArrayLike, angles: ArrayLike, max_range: float
) -> tuple[NDArray[np.float64], NDArray[np.float64], float]:
    """The origin (2,), unit beam directions (2, b) and range of a public ray cast, checked."""
    o = np.ascontiguousarray(origin, dtype=np.float64)
    if o.shape != (2,) or not all_finite(o):
        raise ParameterError(f"origin must be a finite (x, y) pair, got {origin!r}")
    a = np.asarray(angles, dtype=np.float64)
    if a.ndim != 1 or not all_finite(a):
        raise ParameterError("angles must be a finite 1-D array")
    return o, np.stack((np.cos(a), np.sin(a))), max_range_of(max_range)


def cast_rays(
    origin: ArrayLike,
    angles: ArrayLike,
    max_range: float,
    circles: ArrayLike,
    segments: ArrayLike,
) -> NDArray[np.float64]:
    """Range (b,) along each world-frame beam angle to the first circle or segment hit.

    ``circles`` is (m, 3) ``[cx, cy, r]``, ``segments`` is (k, 4) ``[x1, y1, x2, y2]``;
    either may be empty. A beam that meets nothing within ``max_range`` returns exactly
    ``max_range``. An origin inside or on a circle, or on a segment, is a robot in
    collision: every beam returns 0. Tolerances are those of the module docstring.
    """
    o, dirs, r = ray_inputs(origin, angles, max_range)
    ranges = np.empty(dirs.shape[1])
    cast_shapes(
        o, dirs, r, obstacles(circles, 3, "circles"), obstacles(segments, 4, "segments"), ranges
    )
    return ranges
