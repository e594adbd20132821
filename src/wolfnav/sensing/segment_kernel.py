"""The first blocked cell on each segment, as one compiled loop (see :mod:`wolfnav._jit`).

:func:`first_blocked_loops` walks the cells that
:meth:`wolfnav.sensing.memory.OccupancyMemory._cells_crossed` lists for a batch of segments
(with the same arithmetic: the crossing parameters of the lattice lines, padded with ones up
to the batch's largest count, clipped, sorted, and the cell under the midpoint of each
piece), in the same order, and stops at the first blocked one: the test of an aligned
memory. :func:`first_blocked_sampled_loops` does the same over the half-cell samples of
:meth:`~wolfnav.sensing.memory.OccupancyMemory._segment_cells` on any other memory, and
:func:`segment_blocked_sampled_loops` for one segment. :data:`FIRST_BLOCKED`,
:data:`FIRST_BLOCKED_SAMPLED` and :data:`SEGMENT_BLOCKED_SAMPLED` are them compiled, or
``None`` without Numba.
"""

from __future__ import annotations

import math

import numpy as np

from wolfnav._jit import fmax, fmin, helper, kernel

FAR = 1e12  # cells; beyond this a segment is left to the NumPy code


def first_blocked_loops(
    start: np.ndarray,
    ends: np.ndarray,
    origin: np.ndarray,
    cell: float,
    blocked: np.ndarray,
    pad: int,
    out: np.ndarray,
) -> bool:
    """Write to ``out[i]`` the row-major index of the first cell of ``blocked`` (padded by
    ``pad`` on every side, a cell blocked when > 0) that the segment ``start`` ->
    ``ends[i]`` passes through, or -1 when there is none.

    Returns ``False``, writing nothing, when a coordinate is not finite or more than
    ``FAR`` cells away: the NumPy code then answers (its integer casts of such counts are
    not a loop's).
    """
    height = blocked.shape[0] - 2 * pad
    width = blocked.shape[1] - 2 * pad
    ax = (start[0] - origin[0]) / cell
    ay = (start[1] - origin[1]) / cell
    if not (abs(ax) < FAR and abs(ay) < FAR):
        return False
    k = ends.shape[0]
    # The batch's largest crossing counts set every segment's number of pieces.
    most_x = 0
    most_y = 0
    for i in range(k):
        bx = (ends[i, 0] - origin[0]) / cell
        by = (ends[i, 1] - origin[1]) / cell
        if not (abs(bx) < FAR and abs(by) < FAR):
            return False
        most_x = max(most_x, math.floor(fmax(ax, bx)) - math.floor(fmin(ax, bx)))
        most_y = max(most_y, math.floor(fmax(ay, by)) - math.floor(fmin(ay, by)))
    t = np.empty(2 + most_x + most_y)
    for i in range(k):
        bx = (ends[i, 0] - origin[0]) / cell
        by = (ends[i, 1] - origin[1]) / cell
        dx = bx - ax
        dy = by - ay
        lox = math.floor(fmin(ax, bx))
        loy = math.floor(fmin(ay, by))
        count_x = math.floor(fmax(ax, bx)) - lox
        count_y = math.floor(fmax(ay, by)) - loy
        step_x = 1.0 if dx == 0.0 else dx
        step_y = 1.0 if dy == 0.0 else dy
        t[0] = 0.0
        t[1] = 1.0
        for j in range(1, most_x + 1):
            t[1 + j] = (lox + j - ax) / step_x if j <= count_x else 1.0
        for j in range(1, most_y + 1):
            t[1 + most_x + j] = (loy + j - ay) / step_y if j <= count_y else 1.0
        for j in range(t.shape[0]):
            t[j] = fmin(fmax(t[j], 0.0), 1.0)
        for j in range(1, t.shape[0]):  # insertion sort: rows are short
            v = t[j]
            m = j - 1
            while m >= 0 and t[m] > v:
                t[m + 1] = t[m]
                m -= 1
            t[m + 1] = v
        out[i] = -1
        for j in range(t.shape[0] - 1):
            mid = 0.5 * (t[j + 1] + t[j])
            col = min(max(math.floor(ax + mid * dx), 0), width - 1)
            row = min(max(math.floor(ay + mid * dy), 0), height - 1)
            if blocked[row + pad, col + pad] > 0:
                out[i] = row * width + col
                break
    return True


FIRST_BLOCKED = kernel(first_blocked_loops)


def samples_needed(start: np.ndarray, ends: np.ndarray, origin: np.ndarray, cell: float) -> int:
    """The samples per segment of a batch: one every half cell along the longest (at least
    two), or -1 when a coordinate is beyond :data:`FAR` cells (the NumPy code's case)."""
    longest = 0.0
    for i in range(ends.shape[0]):
        for j in range(2):
            if not abs((ends[i, j] - origin[j]) / cell) < FAR:
                return -1
            if not abs((start[j] - origin[j]) / cell) < FAR:
                return -1
        dx = ends[i, 0] - start[0]
        dy = ends[i, 1] - start[1]
        longest = fmax(longest, math.sqrt(dx * dx + dy * dy))
    return max(2, math.ceil(longest / (0.5 * cell)) + 1)


samples_needed = helper(samples_needed)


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
    """The first blocked cell under ``n`` evenly spaced samples of the segment ``start`` ->
    ``(ex, ey)`` (``numpy.linspace(0, 1, n)``), or -1."""
    height = blocked.shape[0] - 2 * pad
    width = blocked.shape[1] - 2 * pad
    dx = ex - start[0]
    dy = ey - start[1]
    step = 1.0 / (n - 1)
    for j in range(n):
        frac = 1.0 if j == n - 1 else j * step + 0.0
        col = math.floor((start[0] + frac * dx - origin[0]) / cell)
        row = math.floor((start[1] + frac * dy - origin[1]) / cell)
        col = min(max(col, 0), width - 1)
        row = min(max(row, 0), height - 1)
        if blocked[row + pad, col + pad] > 0:
            return row * width + col
    return -1


first_sampled = helper(first_sampled)


def first_blocked_sampled_loops(
    start: np.ndarray,
    ends: np.ndarray,
    origin: np.ndarray,
    cell: float,
    blocked: np.ndarray,
    pad: int,
    out: np.ndarray,
) -> bool:
    """:func:`first_blocked_loops` for a memory that is not aligned: the cells are those
    under ``n`` evenly spaced samples of each segment (``numpy.linspace(0, 1, n)``, ``n``
    set by the batch's longest segment: one sample every half cell).

    Returns ``False``, writing nothing, for the coordinates the NumPy code must answer.
    """
    n = samples_needed(start, ends, origin, cell)
    if n < 0:
        return False
    for i in range(ends.shape[0]):
        out[i] = first_sampled(start, ends[i, 0], ends[i, 1], n, origin, cell, blocked, pad)
    return True


FIRST_BLOCKED_SAMPLED = kernel(first_blocked_sampled_loops)


def segment_blocked_sampled_loops(
    start: np.ndarray,
    end: np.ndarray,
    origin: np.ndarray,
    cell: float,
    blocked: np.ndarray,
    pad: int,
) -> int:
    """:func:`first_blocked_sampled_loops` of the one segment ``start`` -> ``end``: its
    first blocked cell, -1 if none, or -2 for the coordinates the NumPy code must answer."""
    ends = np.empty((1, 2))
    ends[0, 0] = end[0]
    ends[0, 1] = end[1]
    n = samples_needed(start, ends, origin, cell)
    if n < 0:
        return -2
    return first_sampled(start, end[0], end[1], n, origin, cell, blocked, pad)


SEGMENT_BLOCKED_SAMPLED = kernel(segment_blocked_sampled_loops)
