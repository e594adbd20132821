"""Constants and vectorised geometry shared by the grid any-angle oracle's modules."""

from __future__ import annotations

import math

import numpy as np
from numpy.typing import NDArray

from wolfnav.world.maps.grid import OccupancyGrid
from wolfnav.world.maps.octile import SQRT2

PINCH = 1e-6
# Cell units: how close to a grid line counts as on it, and the touching slack of the tests.
TOL = 1e-9
ANGLE_TOL = 1e-10
TANGENT_TOL = 1e-12
# Largest octile length over straight length, at 22.5 degrees.
KAPPA = math.sqrt(4.0 - 2.0 * SQRT2)
# Cells of the goal's own cell covered by the heuristic's slack.
GOAL_SLACK = 3.0
# Half-size (cells) of the first visibility window, and its growth factor per round.
FIRST_WINDOW = 4
GROWTH = 2
# Nodes whose visibility is computed together, taken from the first SCAN * BATCH entries of
# the open list, then from the corners within BATCH_SPAN cells of the expanded node.
BATCH = 256
SCAN = 4
BATCH_SPAN = 12
MAX_GROW = 0.5 - 1e-9
TWO_PI = 2.0 * math.pi
# Segment normals of the grown square's 16-gon corner: 8 directions (2j + 1)·pi/16.
CHORD_ANGLES = (2.0 * np.arange(8) + 1.0) * math.pi / 16.0


def pinch_squares(grid: OccupancyGrid) -> np.ndarray:
    """Tiny boxes at the corners where two occupied cells touch only diagonally."""
    occ = grid.occupied
    a, b = occ[:-1, :-1], occ[1:, 1:]
    c, d = occ[1:, :-1], occ[:-1, 1:]
    pinch = (a & b & ~c & ~d) | (c & d & ~a & ~b)
    rows, cols = np.nonzero(pinch)
    ox, oy = grid.origin
    res = grid.resolution
    x = ox + (cols + 1) * res
    y = oy + (rows + 1) * res
    e = PINCH * res
    return np.stack((x - e, y - e, x + e, y + e), axis=1)


def tangent(d: NDArray, arms: NDArray) -> NDArray[np.bool_]:
    """Whether the line along ``d`` (n, 2) through a vertex keeps its unit ``arms`` on one side."""
    dx, dy = d[:, 0], d[:, 1]
    c1 = dx * arms[:, 1] - dy * arms[:, 0]
    c2 = dx * arms[:, 3] - dy * arms[:, 2]
    return c1 * c2 >= -TANGENT_TOL * (dx * dx + dy * dy)


def grazing(d: NDArray, sign: NDArray) -> NDArray[np.bool_]:
    """Tangency at convex lattice corners: ``sign · dx · dy <= 0`` (``sign`` +1 when the
    occupied cell is south-west or north-east of the corner, -1 otherwise)."""
    dx, dy = d[:, 0], d[:, 1]
    return sign * dx * dy <= TANGENT_TOL * (dx * dx + dy * dy)


def ranges(counts: NDArray) -> tuple[NDArray, NDArray]:
    """For counts (n,): the owner index and the 0-based position of each of ``sum(counts)``."""
    counts = np.maximum(counts, 0)
    owner = np.repeat(np.arange(counts.size), counts)
    starts = np.cumsum(counts) - counts
    return owner, np.arange(owner.size) - starts[owner]


def snap(p: NDArray) -> NDArray:
    """Coordinates within the tolerance of an integer, made that integer."""
    r = np.round(p)
    return np.where(np.abs(p - r) <= TOL, r, p)


def angle_gap(a: NDArray, b: NDArray) -> NDArray:
    """Absolute angular distance between angles, in [0, pi]."""
    g = np.abs(a - b) % TWO_PI
    return np.minimum(g, TWO_PI - g)


class Directions:
    """Critical directions around each origin: sorted angles, open intervals and open rays.

    Entry j of an origin is the angle ``angle[j]``; interval j runs from it to the next entry
    (cyclically). ``kind`` 1 marks a visible grazing corner (``target`` its lattice point),
    whose exact ray is open when ``ray_open``; ``prefix`` marks the rays known to leave the
    previous window free.
    """

    def __init__(
        self,
        m: int,
        owner: NDArray,
        angle: NDArray,
        kind: NDArray,
        ray_open: NDArray,
        target: NDArray,
        prefix: NDArray,
    ) -> None:
        order = np.lexsort((angle, owner))
        self.owner = owner[order]
        self.angle = angle[order]
        self.kind = kind[order]
        self.ray_open = ray_open[order]
        self.target = target[order]
        self.prefix = prefix[order]
        self.keys = self.owner * 8.0 + (self.angle + math.pi)
        self.offsets = np.searchsorted(self.owner, np.arange(m + 1))
        self.interval_open = np.zeros(self.owner.size, dtype=bool)

    def neighbours(self, owner: NDArray, angle: NDArray) -> tuple[NDArray, NDArray]:
        """Indices of the entries left and right of ``angle`` around ``owner``."""
        p = np.searchsorted(self.keys, owner * 8.0 + (angle + math.pi), side="right") - 1
        lo, hi = self.offsets[owner], self.offsets[owner + 1]
        left = np.where(p < lo, hi - 1, p)
        right = np.where(left + 1 >= hi, lo, left + 1)
        return left, right

    def following(self) -> NDArray:
        """Index of the next entry of the same origin (cyclically), for every entry."""
        idx = np.arange(self.owner.size) + 1
        last = self.offsets[self.owner + 1] - 1
        return np.where(np.arange(self.owner.size) == last, self.offsets[self.owner], idx)

    def finish(self) -> None:
        """Effective ray status: open itself or beside an open interval."""
        prev = np.empty_like(self.interval_open)
        nxt = self.following()
        prev[nxt] = self.interval_open
        self.ray_effective = self.ray_open | self.interval_open | prev

    def accept(self, owner: NDArray, angle: NDArray) -> NDArray[np.bool_]:
        """Whether a direction may still see beyond the window: open interval or open ray."""
        left, right = self.neighbours(owner, angle)
        near_left = angle_gap(angle, self.angle[left]) <= ANGLE_TOL
        near_right = angle_gap(angle, self.angle[right]) <= ANGLE_TOL
        return (
            self.interval_open[left]
            | (near_left & self.ray_effective[left])
            | (near_right & self.ray_effective[right])
        )

    def inside_open(self, owner: NDArray, angle: NDArray) -> NDArray[np.bool_]:
        """Whether a direction lies strictly inside an open interval (its ray left the window
        free); a direction on a critical one may differ from the rays beside it."""
        left, right = self.neighbours(owner, angle)
        clear = (angle_gap(angle, self.angle[left]) > ANGLE_TOL) & (
            angle_gap(angle, self.angle[right]) > ANGLE_TOL
        )
        return self.interval_open[left] & clear

    def subset(self, keep_owner: NDArray) -> Directions:
        """The entries of the origins flagged in ``keep_owner`` (m,)."""
        pick = keep_owner[self.owner]
        out = Directions.__new__(Directions)
        out.owner = self.owner[pick]
        out.angle = self.angle[pick]
        out.kind = self.kind[pick]
        out.ray_open = self.ray_open[pick]
        out.target = self.target[pick]
        out.prefix = self.prefix[pick]
        out.keys = self.keys[pick]
        out.offsets = np.searchsorted(out.owner, np.arange(keep_owner.size + 1))
        out.interval_open = self.interval_open[pick]
        out.ray_effective = self.ray_effective[pick]
        return out
