"""Line of sight on the memory's blocked grid: the first blocked cell on a segment.

An *aligned* memory (obstacles fill whole cells) tests every cell a segment passes through:
the segment is cut where it crosses the lattice lines and the cell under the midpoint of each
piece is tested, in order along the segment (:func:`first_crossed`). Any other memory samples
the segment every half cell (its blocked regions are inflated by the robot's radius, at least
two cells across; :func:`first_sampled`). The grid of blocking counts is padded by ``pad``
cells on every side and a cell is blocked when its count is > 0. A segment with a coordinate
not finite or beyond :data:`FAR` cells is reported clear (no robot is there).
"""

from __future__ import annotations

import math

import numpy as np

from wolfnav._jit import jit

__all__ = ["FAR", "first_blocked", "first_crossed", "first_sampled", "samples_needed"]

FAR = 1e12  # cells


@jit
def samples_needed(start: np.ndarray, ends: np.ndarray, origin: np.ndarray, cell: float) -> int:
    """The samples per segment of a batch ``start -> ends[i]``: one every half cell along the
    longest (at least two), or -1 when a coordinate is not finite or beyond :data:`FAR`
    cells."""
    longest = 0.0
    for j in range(2):
        if not abs((start[j] - origin[j]) / cell) < FAR:
            return -1
    for i in range(ends.shape[0]):
        for j in range(2):
            if not abs((ends[i, j] - origin[j]) / cell) < FAR:
                return -1
        dx = ends[i, 0] - start[0]
        dy = ends[i, 1] - start[1]
        longest = max(longest, math.sqrt(dx * dx + dy * dy))
    return max(2, math.ceil(longest / (0.5 * cell)) + 1)


@jit
def first_sampled(
    start: np.ndarray,
    ex: float,
    ey: float,
    n: int,
    origin: np.ndarray,
    cell: float,
    blocked: np.ndarray,
    pad: int,
) -> int:
    """The first blocked cell (row-major index) under ``n`` evenly spaced samples of the
    segment ``start`` -> ``(ex, ey)`` (its ends included), or -1."""
    height = blocked.shape[0] - 2 * pad
    width = blocked.shape[1] - 2 * pad
    dx = ex - start[0]
    dy = ey - start[1]
    step = 1.0 / (n - 1)
    for j in range(n):
        frac = 1.0 if j == n - 1 else j * step
        col = math.floor((start[0] + frac * dx - origin[0]) / cell)
        row = math.floor((start[1] + frac * dy - origin[1]) / cell)
        col = min(max(col, 0), width - 1)
        row = min(max(row, 0), height - 1)
        if blocked[row + pad, col + pad] > 0:
            return row * width + col
    return -1


@jit
def first_crossed(
    ax: float, ay: float, bx: float, by: float, t: np.ndarray, blocked: np.ndarray, pad: int
) -> int:
    """The first blocked cell (row-major index) that the segment ``(ax, ay) -> (bx, by)``
    (in cell units) passes through, or -1; ``t`` is scratch with room for every crossing
    (``2 + |floor(bx) - floor(ax)| + |floor(by) - floor(ay)|``)."""
    height = blocked.shape[0] - 2 * pad
    width = blocked.shape[1] - 2 * pad
    dx, dy = bx - ax, by - ay
    lox, loy = math.floor(min(ax, bx)), math.floor(min(ay, by))
    count_x = math.floor(max(ax, bx)) - lox
    count_y = math.floor(max(ay, by)) - loy
    # Crossing parameters: 0 and 1, then those of the vertical lines, then of the horizontal.
    t[0] = 0.0
    t[1] = 1.0
    n = 2
    for j in range(1, count_x + 1):
        t[n] = min(max((lox + j - ax) / dx, 0.0), 1.0)
        n += 1
    for j in range(1, count_y + 1):
        t[n] = min(max((loy + j - ay) / dy, 0.0), 1.0)
        n += 1
    for j in range(1, n):  # insertion sort: rows are short
        v = t[j]
        m = j - 1
        while m >= 0 and t[m] > v:
            t[m + 1] = t[m]
            m -= 1
        t[m + 1] = v
    for j in range(n - 1):
        mid = 0.5 * (t[j + 1] + t[j])
        col = min(max(math.floor(ax + mid * dx), 0), width - 1)
        row = min(max(math.floor(ay + mid * dy), 0), height - 1)
        if blocked[row + pad, col + pad] > 0:
            return row * width + col
    return -1


@jit
def first_blocked(
    start: np.ndarray,
    ends: np.ndarray,
    origin: np.ndarray,
    cell: float,
    blocked: np.ndarray,
    pad: int,
    aligned: bool,
    out: np.ndarray,
) -> None:
    """Write to ``out[i]`` the first blocked cell (row-major index) on the segment ``start``
    -> ``ends[i]`` (world frame), or -1 when it is clear: every cell crossed on an aligned
    memory, samples every half cell (:func:`samples_needed`) on any other."""
    n = samples_needed(start, ends, origin, cell)
    if n < 0:
        out[:] = -1
        return
    if not aligned:
        for i in range(ends.shape[0]):
            out[i] = first_sampled(start, ends[i, 0], ends[i, 1], n, origin, cell, blocked, pad)
        return
    ax = (start[0] - origin[0]) / cell
    ay = (start[1] - origin[1]) / cell
    t = np.empty(0)
    for i in range(ends.shape[0]):
        bx = (ends[i, 0] - origin[0]) / cell
        by = (ends[i, 1] - origin[1]) / cell
        room = 2 + abs(math.floor(bx) - math.floor(ax)) + abs(math.floor(by) - math.floor(ay))
        if t.shape[0] < room:
            t = np.empty(room)
        out[i] = first_crossed(ax, ay, bx, by, t, blocked, pad)
