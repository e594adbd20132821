"""Folding one scan into the occupancy memory, as one compiled loop (see :mod:`wolfnav._jit`).

:func:`fold_scan_loops` is :meth:`wolfnav.sensing.memory.OccupancyMemory.update` after the
hit cells are known, operation for operation: the samples one cell apart along every beam,
the free evidence they add, the grazing test before a beam clears a remembered point, the
occupied evidence of the hits and their exact points, and the cells that became occupied or
free. :data:`FOLD_SCAN` is it compiled, or ``None`` without Numba. The inflation stamps of
those cells stay in NumPy (a few steps in ten have any).
"""

from __future__ import annotations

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
