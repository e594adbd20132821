"""What every family shares: wall and box shapes, placing a start and a goal far apart in
one free region, the blockers that make a world unreachable by construction, and the
assembly of the ``Scenario``."""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from wolfnav.world.generate.raster import Raster
from wolfnav.world.geometry import BBox, Polygon, Rectangle, Shape

__all__ = [
    "DIGITS",
    "POINT_MARGIN",
    "Layout",
    "block",
    "box",
    "distance",
    "pick_far_pair",
    "rotated",
    "segment_wall",
]

DIGITS = 3  # coordinates are written to the millimetre
# A start and goal at least this much clearer than the robot radius (the oracle refuses a
# goal closer than its grown radius to an obstacle).
POINT_MARGIN = 0.3


@dataclass
class Layout:
    """A family's world before the start, goal and scenario: its bounds and shapes, and
    the start and goal if the family places them itself (else they are drawn far apart)."""

    bounds: BBox
    shapes: list[Shape]
    start: np.ndarray | None = None
    goal: np.ndarray | None = None
    note: str = ""


def box(lo: tuple[float, float], hi: tuple[float, float]) -> Rectangle:
    """An axis-aligned rectangle, its corners rounded to the millimetre."""
    return Rectangle(np.round(lo, DIGITS), np.round(hi, DIGITS))


def rotated(points: np.ndarray, angle: float, centre: np.ndarray) -> Polygon:
    """The polygon of local ``points`` (k, 2) turned by ``angle`` and moved to ``centre``."""
    c, s = math.cos(angle), math.sin(angle)
    turn = np.array([[c, -s], [s, c]])
    return Polygon(np.round(np.asarray(points) @ turn.T + centre, DIGITS))


def segment_wall(p: np.ndarray, q: np.ndarray, thickness: float) -> Polygon:
    """A wall of ``thickness`` from ``p`` to ``q``, extended by half its thickness at both
    ends so that walls meeting at a corner close it."""
    p, q = np.asarray(p, float), np.asarray(q, float)
    d = q - p
    length = float(np.hypot(*d))
    u = d / length
    n = np.array([-u[1], u[0]]) * thickness / 2.0
    a, b = p - u * thickness / 2.0, q + u * thickness / 2.0
    return Polygon(np.round([a - n, b - n, b + n, a + n], DIGITS))


def _free_points(raster: Raster, margin: float) -> tuple[np.ndarray, np.ndarray]:
    """Rows and columns of free cells with at least ``radius + margin`` clearance."""
    ok = raster.free & (raster.clearance >= raster.radius + margin)
    return np.nonzero(ok)


def pick_far_pair(
    raster: Raster, rng: np.random.Generator, min_distance: float, tries: int = 200
) -> tuple[np.ndarray, np.ndarray] | None:
    """A start and a goal in one free region, at least ``min_distance`` apart (None if the
    draws find none)."""
    rows, cols = _free_points(raster, POINT_MARGIN)
    if rows.size < 2:
        return None
    for _ in range(tries):
        i = int(rng.integers(rows.size))
        start = raster.centre(rows[i], cols[i])
        label = raster.labels[rows[i], cols[i]]
        same = raster.labels[rows, cols] == label
        pts = raster.centre(rows[same], cols[same])
        far = np.hypot(*(pts - start).T) >= min_distance
        if np.any(far):
            candidates = pts[far]
            goal = candidates[int(rng.integers(candidates.shape[0]))]
            return np.round(start, DIGITS), np.round(goal, DIGITS)
    return None


def _split_with_gap(
    lo: np.ndarray, hi: np.ndarray, axis: int, gap: float, rng: np.random.Generator
) -> list[Rectangle]:
    """The wall box ``lo``..``hi`` cut by one gap of width ``gap`` along ``axis``."""
    length = hi[axis] - lo[axis]
    if gap <= 0 or length <= gap + 0.2:
        return [box(tuple(lo), tuple(hi))]
    at = lo[axis] + 0.1 + rng.uniform(0.0, length - gap - 0.2)
    first_hi, second_lo = hi.copy(), lo.copy()
    first_hi[axis] = at
    second_lo[axis] = at + gap
    return [box(tuple(lo), tuple(first_hi)), box(tuple(second_lo), tuple(hi))]


def block(
    bounds: BBox,
    start: np.ndarray,
    goal: np.ndarray,
    radius: float,
    rng: np.random.Generator,
) -> tuple[list[Rectangle], str]:
    """Walls that cut every path from ``start`` to ``goal`` for a robot of ``radius``, and
    what they are: the goal walled in by a box (its far sides clipped by the world's
    walls), or the world cut in two by a wall from wall to wall between them. Half the
    time the wall keeps a gap narrower than the robot (0.3 to 0.9 of its diameter): it
    looks open to a sensor but no robot of this size passes."""
    diameter = 2.0 * radius
    thickness = 0.3
    gap = rng.uniform(0.3, 0.9) * diameter if rng.random() < 0.5 else 0.0
    gap_note = f" with a {gap:.2f} m gap ({gap / diameter:.2f} x the robot's diameter)"
    xmin, ymin, xmax, ymax = bounds
    if rng.random() < 0.5:
        # The goal in a box: inner half-size a, clear of the start.
        limit = float(np.max(np.abs(start - goal))) - radius - POINT_MARGIN - thickness
        a = min(rng.uniform(1.5, 4.0) * max(radius, 0.5), limit)
        a = max(a, radius + POINT_MARGIN)
        gx, gy = goal
        inner = (gx - a, gy - a, gx + a, gy + a)
        sides = [
            (
                np.array([inner[0] - thickness, inner[1] - thickness]),
                np.array([inner[2] + thickness, inner[1]]),
                0,
            ),
            (
                np.array([inner[0] - thickness, inner[3]]),
                np.array([inner[2] + thickness, inner[3] + thickness]),
                0,
            ),
            (np.array([inner[0] - thickness, inner[1]]), np.array([inner[0], inner[3]]), 1),
            (np.array([inner[2], inner[1]]), np.array([inner[2] + thickness, inner[3]]), 1),
        ]
        walls: list[Rectangle] = []
        open_side = int(rng.integers(4))
        for k, (lo, hi, axis) in enumerate(sides):
            lo = np.maximum(lo, [xmin, ymin])
            hi = np.minimum(hi, [xmax, ymax])
            if np.any(hi - lo <= 1e-3):
                continue  # beyond the world's wall, which closes that side
            walls.extend(_split_with_gap(lo, hi, axis, gap if k == open_side else 0.0, rng))
        note = "goal walled in"
    else:
        axis = 0 if abs(goal[0] - start[0]) >= abs(goal[1] - start[1]) else 1
        lo_end, hi_end = sorted((start[axis], goal[axis]))
        room = radius + POINT_MARGIN + thickness
        at = rng.uniform(lo_end + room, hi_end - room)
        if axis == 0:
            lo, hi = np.array([at, ymin]), np.array([at + thickness, ymax])
        else:
            lo, hi = np.array([xmin, at]), np.array([xmax, at + thickness])
        walls = _split_with_gap(lo, hi, 1 - axis, gap, rng)
        note = "world cut in two"
    if gap > 0:
        note += gap_note
    return walls, note


def distance(a: np.ndarray, b: np.ndarray) -> float:
    """Euclidean distance of two points."""
    return float(math.hypot(*(np.asarray(a) - np.asarray(b))))
