"""The occupancy memory's loops: the cells of a scan's hits, the fold of a scan into the
evidence grid, the stamps of the inflated grid, and the obstacle points near the robot.

They work on the grids of :class:`wolfnav.sensing.memory.OccupancyMemory` (changed in place):
``evidence`` (int8 counts), ``seen_free`` and ``appeared`` (bool), ``points`` (the exact
hit point of each occupied cell) and ``blocked`` (int32 counts of the occupied cells within
the inflation radius, padded by ``pad`` cells on every side).
"""

from __future__ import annotations

import math

import numpy as np

from wolfnav._jit import jit

__all__ = ["fold_scan", "hit_cells", "near_points", "near_scan_points", "stamp"]

HIT_GAIN = 3
MISS_LOSS = 1
EVIDENCE_CAP = 6


@jit
def sorted_unique(a: np.ndarray) -> np.ndarray:
    """The distinct values of the integer array ``a``, ascending (a bottom-up merge sort:
    ``numpy.unique`` would cost seconds of compile time)."""
    n = a.shape[0]
    src = a.copy()
    dst = np.empty_like(src)
    width = 1
    while width < n:
        for lo in range(0, n, 2 * width):
            mid, hi = min(lo + width, n), min(lo + 2 * width, n)
            i, j = lo, mid
            for k in range(lo, hi):
                if i < mid and (j >= hi or src[i] <= src[j]):
                    dst[k] = src[i]
                    i += 1
                else:
                    dst[k] = src[j]
                    j += 1
        src, dst = dst, src
        width *= 2
    m = 0
    for k in range(n):
        if m == 0 or src[k] != src[m - 1]:
            src[m] = src[k]
            m += 1
    return src[:m]


@jit
def hit_cells(
    points: np.ndarray,
    hits: np.ndarray,
    dirs: np.ndarray,
    prm: tuple[float, float, float, float, float, float],
    aligned: bool,
    shape: tuple[int, int],
    rows: np.ndarray,
    cols: np.ndarray,
    void: np.ndarray,
) -> None:
    """Write the row and column of the cell of each hit ``points[i]`` (of the beams
    ``hits``, directions ``dirs`` (2, b)), and whether it says nothing of a cell.

    ``prm`` holds the memory origin, its cell, the map cell, the lattice tolerance and the
    nudge (both in map cells). On an aligned memory a hit on a face of a map cell (one
    coordinate whole in map cells) is nudged into the cell behind the face; one on a vertex
    (both whole) or on the outer boundary says nothing. Otherwise a hit is in the cell
    holding it (clipped to the grid of ``shape`` = (height, width)).
    """
    x0, y0, cell, map_cell, tol, nudge = prm
    height, width = shape
    scale = map_cell / cell
    i = 0
    for b in range(hits.shape[0]):
        if not hits[b]:
            continue
        if aligned:
            lx = (points[i, 0] - x0) / map_cell
            ly = (points[i, 1] - y0) / map_cell
            on_x = abs(lx - np.rint(lx)) < tol
            on_y = abs(ly - np.rint(ly)) < tol
            lx += np.sign(dirs[0, b]) * nudge if on_x else 0.0
            ly += np.sign(dirs[1, b]) * nudge if on_y else 0.0
            c = math.floor(lx * scale)
            r = math.floor(ly * scale)
        else:
            on_x = on_y = False
            c = math.floor((points[i, 0] - x0) / cell)
            r = math.floor((points[i, 1] - y0) / cell)
        cols[i] = min(max(c, 0), width - 1)
        rows[i] = min(max(r, 0), height - 1)
        void[i] = aligned and ((on_x and on_y) or cols[i] != c or rows[i] != r)
        i += 1


@jit
def stamp(
    flat: np.ndarray, width: int, pad: int, offsets: np.ndarray, blocked: np.ndarray, sign: int
) -> np.ndarray:
    """Add ``sign`` (+1 or -1) to the blocking count of every cell within the inflation
    ``offsets`` (in the padded grid) of each cell ``flat`` (row-major); return the grid cells
    (row-major, sorted, no repeats) whose count went from 0 to positive."""
    height = blocked.shape[0] - 2 * pad
    grid = blocked.reshape(blocked.size)
    padded_width = width + 2 * pad
    fresh = np.empty(flat.shape[0] * offsets.shape[0], dtype=np.intp)
    n = 0
    for i in range(flat.shape[0]):
        row = flat[i] // width
        centre = (row + pad) * padded_width + (flat[i] - row * width + pad)
        for s in range(offsets.shape[0]):
            idx = centre + offsets[s]
            if sign > 0 and grid[idx] == 0:
                prow = idx // padded_width - pad
                pcol = idx - (idx // padded_width) * padded_width - pad
                if 0 <= prow < height and 0 <= pcol < width:
                    fresh[n] = prow * width + pcol
                    n += 1
            grid[idx] += sign
    return sorted_unique(fresh[:n])


# A beam that runs within this angle of the surface through a remembered point (the line to
# a neighbouring cell's point) grazes that surface: it passes beside the point, not through
# where its obstacle would be, and says nothing of it.
GRAZING = math.sin(math.radians(20.0))


@jit
def _along_surface(
    ev: np.ndarray, pts: np.ndarray, cell: int, width: int, dx: float, dy: float
) -> bool:
    """Whether the beam of direction ``(dx, dy)`` runs along the surface through the point
    of ``cell``: the line from it to the point of an occupied neighbouring cell is within
    :data:`GRAZING` of the beam (the flat grids of :func:`fold_scan`)."""
    height = ev.shape[0] // width
    row = cell // width
    col = cell - row * width
    px, py = pts[cell, 0], pts[cell, 1]
    for dr in (-1, 0, 1):
        for dc in (-1, 0, 1):
            r, c = row + dr, col + dc
            if (dr == 0 and dc == 0) or not (0 <= r < height and 0 <= c < width):
                continue
            n = r * width + c
            if ev[n] <= 0:
                continue
            ex, ey = pts[n, 0] - px, pts[n, 1] - py
            length = math.sqrt(ex * ex + ey * ey)
            if length > 0 and abs(ex * dy - ey * dx) < GRAZING * length:
                return True
    return False


@jit
def fold_scan(
    origin: np.ndarray,
    ranges: np.ndarray,
    hits: np.ndarray,
    keep: np.ndarray,
    dirs: np.ndarray,
    hit_points: np.ndarray,
    spacing: float,
    steps: np.ndarray,
    prm: tuple[float, float, float, float, float, float],
    aligned: bool,
    grids: tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray],
    blocked: np.ndarray,
    pad: int,
    offsets: np.ndarray,
) -> tuple[np.ndarray, int, int]:
    """Fold one scan into the memory's ``grids`` = (evidence, seen_free, appeared, points)
    and its ``blocked`` counts; return the cells newly blocked, how many cells became free
    and how many times the blocked grid was stamped (0 to 2).

    Every beam adds evidence: the cells sampled one cell apart (``steps``, in cells) short
    of its hit become seen free, and a remembered point that the beam passes close to (within
    half the beam ``spacing``, a quarter to half a cell: a beam grazing a wall crosses cells
    that hold the wall's surface beside its line) loses ``MISS_LOSS``, unless the beam runs
    along the surface through it (:func:`_along_surface`: then it passed beside the point);
    the hit cells of the beams to ``keep`` gain ``HIT_GAIN`` (up to ``EVIDENCE_CAP``) and
    keep the exact point.
    Occupied cells are tested before any evidence changes (a cell is occupied for every beam
    of the scan or for none). ``prm`` and ``aligned`` are :func:`hit_cells`'.
    """
    evidence, seen_free, appeared, points = grids
    height, width = evidence.shape
    ev = evidence.reshape(evidence.size)
    seen = seen_free.reshape(seen_free.size)
    came = appeared.reshape(appeared.size)
    pts = points.reshape(evidence.size, 2)
    ox, oy = origin[0], origin[1]
    cell = prm[2]
    h = hit_points.shape[0]
    rows = np.empty(h, dtype=np.intp)
    cols = np.empty(h, dtype=np.intp)
    void = np.empty(h, dtype=np.bool_)
    hit_cells(hit_points, hits, dirs, prm, aligned, (height, width), rows, cols, void)
    # The kept hits, their cells, and whether those had been seen free before this scan.
    kept = np.empty(h, dtype=np.intp)
    cells = np.empty(h, dtype=np.intp)
    seen_before = np.empty(h, dtype=np.bool_)
    n_kept = 0
    j = 0
    for b in range(ranges.shape[0]):
        if hits[b]:
            if keep[b] and not void[j]:
                kept[n_kept] = j
                cells[n_kept] = rows[j] * width + cols[j]
                seen_before[n_kept] = seen[cells[n_kept]]
                n_kept += 1
            j += 1
    inv = 1.0 / cell
    cx = (ox - prm[0]) * inv
    cy = (oy - prm[1]) * inv
    cand = np.empty(ranges.shape[0] * steps.shape[0], dtype=np.intp)
    n_cand = 0
    for b in range(ranges.shape[0]):
        dx, dy = dirs[0, b], dirs[1, b]
        limit = ranges[b] * inv - 1.0 if hits[b] else ranges[b] * inv
        limit_m = limit * cell
        for s in range(steps.shape[0]):
            k = steps[s]
            if not k < limit:
                break
            col = min(max(int(cx + k * dx), 0), width - 1)
            row = min(max(int(cy + k * dy), 0), height - 1)
            miss = row * width + col
            if ev[miss] > 0:
                qx = pts[miss, 0] - ox
                qy = pts[miss, 1] - oy
                ahead = qx * dx + qy * dy
                perp = abs(qx * dy - qy * dx)
                tol = min(max(0.5 * spacing * ahead, 0.25 * cell), 0.5 * cell)
                if (
                    perp < tol
                    and ahead < limit_m
                    and not _along_surface(ev, pts, miss, width, dx, dy)
                ):
                    cand[n_cand] = miss
                    n_cand += 1
            else:
                seen[miss] = True
    freed = np.empty(n_cand, dtype=np.intp)
    n_freed = 0
    for c in sorted_unique(cand[:n_cand]):
        ev[c] = max(ev[c] - MISS_LOSS, 0)
        if ev[c] == 0:
            came[c] = False
            freed[n_freed] = c
            n_freed += 1
    before = np.empty(n_kept, dtype=np.int8)
    for m in range(n_kept):
        before[m] = ev[cells[m]]
    fresh = np.empty(n_kept, dtype=np.intp)
    n_fresh = 0
    for m in range(n_kept):
        c = cells[m]
        ev[c] = min(before[m] + HIT_GAIN, EVIDENCE_CAP)
        pts[c, 0] = hit_points[kept[m], 0]
        pts[c, 1] = hit_points[kept[m], 1]
        if before[m] == 0:
            fresh[n_fresh] = c
            n_fresh += 1
            came[c] = seen_before[m]
    n_still = 0
    for i in range(n_freed):  # a freed cell hit again in this scan stays occupied
        if ev[freed[i]] == 0:
            freed[n_still] = freed[i]
            n_still += 1
    stamps = 0
    added = sorted_unique(fresh[:n_fresh])
    newly = added[:0]
    for sign in (1, -1):  # the cells that became occupied, then those that became free
        changed = added if sign > 0 else freed[:n_still]
        if changed.shape[0]:
            stamps += 1
            got = stamp(changed, width, pad, offsets, blocked, sign)
            if sign > 0:
                newly = got
    return newly, n_still, stamps


@jit
def near_points(
    evidence: np.ndarray,
    points: np.ndarray,
    corners: bool,
    prm: tuple[float, float, float, float, float, float, float, float],
    extra: np.ndarray,
    take: np.ndarray,
) -> np.ndarray:
    """The obstacle points (k, 2) within ``reach`` of the robot: the remembered points of the
    cells within ``reach`` (plus a cell, row-major), with ``corners`` the lattice corners of
    those cells (row-major over the corner lattice), then the points ``extra[i]`` with
    ``take[i]`` that lie within ``dense``. A point is within a distance when its squared
    distance ``dx*dx + dy*dy`` is at most the distance squared. ``prm`` holds the robot's
    position, ``reach``, ``reach``², ``dense``², the memory origin and cell."""
    px, py, reach, reach2, dense2, x0, y0, cell = prm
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
    n = 0
    for r in range(r0, r1):
        for c in range(c0, c1):
            if evidence[r, c] > 0:
                x, y = points[r, c, 0], points[r, c, 1]
                if (x - px) * (x - px) + (y - py) * (y - py) <= reach2:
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
                    if (x - px) * (x - px) + (y - py) * (y - py) <= reach2:
                        out[n, 0], out[n, 1] = x, y
                        n += 1
    for i in range(extra.shape[0]):
        if take[i]:
            dx, dy = extra[i, 0] - px, extra[i, 1] - py
            d2 = dx * dx + dy * dy
            if d2 <= dense2 and d2 <= reach2:
                out[n, 0], out[n, 1] = extra[i, 0], extra[i, 1]
                n += 1
    return out[:n]


@jit
def near_scan_points(
    evidence: np.ndarray,
    points: np.ndarray,
    corners: bool,
    prm: tuple[float, float, float, float, float, float, float, float],
    scan_points: np.ndarray,
    hits: np.ndarray,
    ranges: np.ndarray,
    static: np.ndarray,
    within: float,
) -> np.ndarray:
    """:func:`near_points` with the extra points a scan's hit points (of the beams ``hits``)
    whose beams are ``static`` and reach at most ``within``."""
    take = np.empty(scan_points.shape[0], dtype=np.bool_)
    j = 0
    for b in range(hits.shape[0]):
        if hits[b]:
            take[j] = static[b] and ranges[b] <= within
            j += 1
    return near_points(evidence, points, corners, prm, scan_points, take)
