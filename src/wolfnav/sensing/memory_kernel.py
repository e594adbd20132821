"""Folding one scan into the occupancy memory, as compiled loops (see :mod:`wolfnav._jit`).

:func:`fold_scan_loops` is :meth:`wolfnav.sensing.memory.OccupancyMemory.update` after the
hit cells are known, operation for operation: the samples one cell apart along every beam,
the free evidence they add, the grazing test before a beam clears a remembered point, the
occupied evidence of the hits and their exact points, and the cells that became occupied or
free. :data:`FOLD_SCAN` is it compiled, or ``None`` without Numba. :func:`stamp_loops`
stamps those cells into (or out of) the inflated grid of blocking counts
(:meth:`~wolfnav.sensing.memory.OccupancyMemory._stamp_cells`), :data:`STAMP` compiled.

:func:`hit_cells_loops` is :meth:`~wolfnav.sensing.memory.OccupancyMemory.hit_cells` (the
cells of a scan's hits, nudged across lattice lines on an aligned memory), and
:func:`near_points_loops` the gathering of the obstacle points around the robot that
:meth:`~wolfnav.sensing.memory.OccupancyMemory.points_near` and the planners' filters do;
:data:`HIT_CELLS` and :data:`NEAR_POINTS` are them compiled, :data:`NEAR_POINTS_AROUND`
the gathering with its window found in the same call, and :data:`NEAR_POINTS_SCAN` that
with the scan hits to add picked in it too.
"""

from __future__ import annotations

import math

import numpy as np

from wolfnav._jit import fmax, fmin, kernel


def fold_scan_loops(
    ranges: np.ndarray,
    hits: np.ndarray,
    keep: np.ndarray,
    cos: np.ndarray,
    sin: np.ndarray,
    prm: np.ndarray,
    steps: np.ndarray,
    hit_points: np.ndarray,
    hit_rows: np.ndarray,
    hit_cols: np.ndarray,
    void: np.ndarray,
    evidence: np.ndarray,
    seen_free: np.ndarray,
    appeared: np.ndarray,
    points: np.ndarray,
    gain_loss_cap: np.ndarray,
) -> tuple[np.ndarray, np.ndarray]:
    """Update ``evidence``, ``seen_free``, ``appeared`` and ``points`` (the memory's grids)
    with one scan; return the cells that became occupied (sorted) and those that became free.

    ``keep`` (b,) marks the beams whose hit is remembered; ``prm`` holds the scan origin
    ``(ox, oy)``, the memory origin, the cell size and the beam spacing; ``steps`` the
    sample distances in cells; ``hit_points`` (h, 2), ``hit_cells`` (h,) and ``void`` (h,)
    the hits, their row-major cells and which say nothing of a cell; ``gain_loss_cap`` the
    evidence a hit adds, a crossing beam removes, and its cap.
    """
    ox, oy, x0, y0, cell, spacing = prm[0], prm[1], prm[2], prm[3], prm[4], prm[5]
    gain, loss, cap = gain_loss_cap[0], gain_loss_cap[1], gain_loss_cap[2]
    height, width = evidence.shape
    ev = evidence.reshape(evidence.size)
    seen = seen_free.reshape(seen_free.size)
    came = appeared.reshape(appeared.size)
    pts = points.reshape(evidence.size, 2)
    inv = 1.0 / cell
    cx = (ox - x0) * inv
    cy = (oy - y0) * inv
    # The kept hits and whether their cells had been seen free before this scan.
    h = hit_points.shape[0]
    kept = np.empty(h, dtype=np.intp)
    n_kept = 0
    j = 0
    for b in range(ranges.shape[0]):
        if hits[b]:
            if keep[b] and not void[j]:
                kept[n_kept] = j
                n_kept += 1
            j += 1
    hit_cells = np.empty(n_kept, dtype=np.intp)
    seen_before = np.empty(n_kept, dtype=np.bool_)
    for m in range(n_kept):
        hit_cells[m] = hit_rows[kept[m]] * width + hit_cols[kept[m]]
        seen_before[m] = seen[hit_cells[m]]
    # Misses: every sample short of the hit; a beam clears a remembered point only when it
    # passes close to it.
    cand = np.empty(ranges.shape[0] * steps.shape[0], dtype=np.intp)
    n_cand = 0
    for b in range(ranges.shape[0]):
        limit = ranges[b] * inv - 1.0 if hits[b] else ranges[b] * inv
        limit_m = limit * cell
        for s in range(steps.shape[0]):
            k = steps[s]
            if not k < limit:
                break
            col = min(max(int(cx + k * cos[b]), 0), width - 1)
            row = min(max(int(cy + k * sin[b]), 0), height - 1)
            miss = row * width + col
            if ev[miss] > 0:
                qx = pts[miss, 0] - ox
                qy = pts[miss, 1] - oy
                ahead = qx * cos[b] + qy * sin[b]
                perp = abs(qx * sin[b] - qy * cos[b])
                tol = fmin(fmax(0.5 * spacing * ahead, 0.25 * cell), 0.5 * cell)
                if perp < tol and ahead < limit_m:
                    cand[n_cand] = miss
                    n_cand += 1
            else:
                seen[miss] = True
    # (Occupied cells are tested before any evidence changes: a cell is "occupied" for every
    # beam of the scan or for none.)
    cleared = np.unique(cand[:n_cand])
    freed = np.empty(cleared.shape[0], dtype=np.intp)
    n_freed = 0
    for c in cleared:
        ev[c] = max(np.int8(ev[c] - loss), 0)  # int8 arithmetic, as NumPy's
        if ev[c] == 0:
            came[c] = False
            freed[n_freed] = c
            n_freed += 1
    before = np.empty(n_kept, dtype=ev.dtype)
    for m in range(n_kept):
        before[m] = ev[hit_cells[m]]
    fresh = np.empty(n_kept, dtype=np.intp)
    n_fresh = 0
    for m in range(n_kept):
        c = hit_cells[m]
        ev[c] = min(np.int8(before[m] + gain), cap)
        pts[c, 0] = hit_points[kept[m], 0]
        pts[c, 1] = hit_points[kept[m], 1]
        if before[m] == 0:
            fresh[n_fresh] = c
            n_fresh += 1
    added = np.unique(fresh[:n_fresh])
    for m in range(n_kept):  # a cell's hits share its seen-before flag
        if before[m] == 0:
            came[hit_cells[m]] = seen_before[m]
    still = np.empty(n_freed, dtype=np.intp)
    n_still = 0
    for i in range(n_freed):
        if ev[freed[i]] == 0:
            still[n_still] = freed[i]
            n_still += 1
    return added, still[:n_still]


FOLD_SCAN = kernel(fold_scan_loops)


def hit_cells_loops(
    points: np.ndarray,
    cos: np.ndarray,
    sin: np.ndarray,
    prm: np.ndarray,
    aligned: bool,
    height: int,
    width: int,
    rows: np.ndarray,
    cols: np.ndarray,
    void: np.ndarray,
) -> None:
    """Write the row and column of the cell of each hit ``points[i]`` (on a beam of
    direction ``(cos[i], sin[i])``) and whether it says nothing of a cell, as
    :meth:`~wolfnav.sensing.memory.OccupancyMemory.hit_cells` computes them.

    ``prm`` holds the memory origin, its cell, the map cell, the lattice tolerance and the
    nudge (both in map cells).
    """
    x0, y0, cell, map_cell, tol, nudge = prm[0], prm[1], prm[2], prm[3], prm[4], prm[5]
    scale = map_cell / cell
    for i in range(points.shape[0]):
        if not aligned:
            c = int(np.floor((points[i, 0] - x0) / cell))
            r = int(np.floor((points[i, 1] - y0) / cell))
            cols[i] = min(max(c, 0), width - 1)
            rows[i] = min(max(r, 0), height - 1)
            void[i] = False
            continue
        lx = (points[i, 0] - x0) / map_cell
        ly = (points[i, 1] - y0) / map_cell
        on_x = abs(lx - np.rint(lx)) < tol
        on_y = abs(ly - np.rint(ly)) < tol
        lx += np.sign(cos[i]) * nudge if on_x else 0.0
        ly += np.sign(sin[i]) * nudge if on_y else 0.0
        c = int(np.floor(lx * scale))
        r = int(np.floor(ly * scale))
        cols[i] = min(max(c, 0), width - 1)
        rows[i] = min(max(r, 0), height - 1)
        void[i] = (on_x and on_y) or cols[i] != c or rows[i] != r


HIT_CELLS = kernel(hit_cells_loops)


def near_points_loops(
    evidence: np.ndarray,
    points: np.ndarray,
    window: np.ndarray,
    corners: bool,
    prm: np.ndarray,
    extra: np.ndarray,
    take: np.ndarray,
    out: np.ndarray,
) -> int:
    """Write to ``out`` the obstacle points within ``reach`` of the robot and return how many.

    They are, in this order: the remembered points of the window ``rows r0:r1, cols c0:c1``
    of the memory (row-major, cells with ``evidence > 0``), with ``corners`` the lattice
    corners of those cells (row-major over the corner lattice), then the points ``extra[i]``
    with ``take[i]`` that lie within ``dense``; a point is within a distance when its
    squared distance ``dx*dx + dy*dy`` is at most the distance squared. ``window`` holds
    ``r0, r1, c0, c1``; ``prm`` the robot's position, ``reach``², ``dense``², the memory
    origin and cell. ``out`` has room for every candidate.
    """
    r0, r1, c0, c1 = window[0], window[1], window[2], window[3]
    px, py, reach2, dense2, x0, y0, cell = prm[0], prm[1], prm[2], prm[3], prm[4], prm[5], prm[6]
    n = 0
    for r in range(r0, r1):
        for c in range(c0, c1):
            if evidence[r, c] > 0:
                x, y = points[r, c, 0], points[r, c, 1]
                dx, dy = x - px, y - py
                if dx * dx + dy * dy <= reach2:
                    out[n, 0], out[n, 1] = x, y
                    n += 1
    if corners:
        for i in range(r1 - r0 + 1):
            for j in range(c1 - c0 + 1):
                # Corner (i, j) is a corner of the window's cells (i-1|i, j-1|j).
                hit = False
                for r in (r0 + i - 1, r0 + i):
                    for c in (c0 + j - 1, c0 + j):
                        if r0 <= r < r1 and c0 <= c < c1 and evidence[r, c] > 0:
                            hit = True
                if hit:
                    x = float(j + c0) * cell + x0
                    y = float(i + r0) * cell + y0
                    dx, dy = x - px, y - py
                    if dx * dx + dy * dy <= reach2:
                        out[n, 0], out[n, 1] = x, y
                        n += 1
    for i in range(extra.shape[0]):
        if take[i]:
            dx, dy = extra[i, 0] - px, extra[i, 1] - py
            d2 = dx * dx + dy * dy
            if d2 <= dense2 and d2 <= reach2:
                out[n, 0], out[n, 1] = extra[i, 0], extra[i, 1]
                n += 1
    return n


NEAR_POINTS = kernel(near_points_loops)
_near_points = NEAR_POINTS if NEAR_POINTS is not None else near_points_loops


def near_points_around_loops(
    evidence: np.ndarray,
    points: np.ndarray,
    corners: bool,
    prm: np.ndarray,
    extra: np.ndarray,
    take: np.ndarray,
) -> np.ndarray:
    """:func:`near_points_loops` over the window of cells within ``reach`` of the robot
    (plus a cell, clipped to the grid: :meth:`~wolfnav.sensing.memory.OccupancyMemory._window`
    in the same operations), as a new ``(k, 2)`` array. ``prm`` holds the robot's position,
    ``reach``, ``reach``², ``dense``², the memory origin and cell."""
    px, py, reach, reach2, dense2 = prm[0], prm[1], prm[2], prm[3], prm[4]
    x0, y0, cell = prm[5], prm[6], prm[7]
    height, width = evidence.shape
    cells = math.ceil(reach / cell) + 1
    row = min(max(math.floor((py - y0) / cell), 0), height - 1)
    col = min(max(math.floor((px - x0) / cell), 0), width - 1)
    r0, r1 = max(0, row - cells), min(height, row + cells + 1)
    c0, c1 = max(0, col - cells), min(width, col + cells + 1)
    room = (r1 - r0) * (c1 - c0) + extra.shape[0]
    if corners:
        room += (r1 - r0 + 1) * (c1 - c0 + 1)
    out = np.empty((room, 2))
    window = np.array((r0, r1, c0, c1), dtype=np.intp)
    near = np.array((px, py, reach2, dense2, x0, y0, cell))
    k = _near_points(evidence, points, window, corners, near, extra, take, out)
    return out[:k]


NEAR_POINTS_AROUND = kernel(near_points_around_loops)
_near_points_around = (
    NEAR_POINTS_AROUND if NEAR_POINTS_AROUND is not None else near_points_around_loops
)


def near_points_scan_loops(
    evidence: np.ndarray,
    points: np.ndarray,
    corners: bool,
    prm: np.ndarray,
    extra: np.ndarray,
    static: np.ndarray,
    ranges: np.ndarray,
    hits: np.ndarray,
    within: float,
) -> np.ndarray:
    """:func:`near_points_around_loops` with ``extra`` a scan's hit points (in beam order)
    and ``take`` those of its beams that are ``static`` and reach at most ``within``
    (``ranges[b] <= within``): the mask built here rather than by three NumPy calls."""
    take = np.empty(extra.shape[0], dtype=np.bool_)
    j = 0
    for b in range(hits.shape[0]):
        if hits[b]:
            take[j] = static[b] and ranges[b] <= within
            j += 1
    return _near_points_around(evidence, points, corners, prm, extra, take)


NEAR_POINTS_SCAN = kernel(near_points_scan_loops)


def stamp_loops(
    flat: np.ndarray,
    width: int,
    height: int,
    pad: int,
    stamp: np.ndarray,
    blocked: np.ndarray,
    sign: int,
    fresh: np.ndarray,
) -> int:
    """Add ``sign`` (+1 or -1) to the blocking count of every cell within the inflation
    ``stamp`` (offsets in the padded grid) of each cell ``flat`` (row-major); with +1, write
    the grid cells (row-major, sorted, no repeats) whose count was 0 before to ``fresh``
    (room for ``len(flat) * len(stamp)``) and return how many."""
    grid = blocked.reshape(blocked.size)
    padded_width = width + 2 * pad
    found = np.empty(flat.shape[0] * stamp.shape[0], dtype=np.intp)
    n = 0
    for sweep in range(2):  # the counts before any change are tested, then changed
        for i in range(flat.shape[0]):
            row = flat[i] // width
            centre = (row + pad) * padded_width + (flat[i] - row * width + pad)
            for s in range(stamp.shape[0]):
                idx = centre + stamp[s]
                if sweep == 1:
                    grid[idx] += sign
                elif sign > 0 and grid[idx] == 0:
                    found[n] = idx
                    n += 1
    m = 0
    for idx in np.unique(found[:n]):
        prow = idx // padded_width - pad
        pcol = idx - (idx // padded_width) * padded_width - pad
        if 0 <= prow < height and 0 <= pcol < width:
            fresh[m] = prow * width + pcol
            m += 1
    return m


STAMP = kernel(stamp_loops)
