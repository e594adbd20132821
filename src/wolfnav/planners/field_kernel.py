"""The cost-to-go's search as compiled loops (:mod:`wolfnav.planners.geodesic`).

:func:`search` is the whole-grid Dijkstra of the cost-to-go, resumable: it stops once a
cell asked about is settled and goes on when called again (:func:`start_search` makes its
state), and a recording search can be taken back to the memory as it is later
(:func:`rewind`); :func:`whole_search` runs it to the end. The path and the carrot on it
are :mod:`wolfnav.planners.carrot_kernel`'s.
"""

from __future__ import annotations

import math

import numpy as np

from wolfnav._jit import jit

# The eight moves' lengths in cells, in the order of the search's moves.
WEIGHTS = np.array([1.0] * 4 + [math.sqrt(2.0)] * 4)
# How a run of the search ended.
DONE, ROOM, SETTLED = 0, 1, 2


@jit
def _room(
    keys: np.ndarray, cells: np.ndarray, head: int, tail: int, need: int, compact: bool
) -> tuple[np.ndarray, np.ndarray, int, int]:
    """The FIFO queue ``keys[head:tail]``, ``cells[head:tail]`` with room for ``need`` more
    entries at its tail: as it is when it has it, moved to the front when that makes it and
    ``compact`` allows it, else grown (so a queue grows only when its live entries and
    ``need`` do not fit, or when it may not move: a recording search's log points into it)."""
    live = tail - head
    if tail + need <= keys.shape[0]:
        return keys, cells, head, tail
    if compact and live + need <= keys.shape[0]:
        for i in range(live):  # to the front: every entry is read before it is overwritten
            keys[i] = keys[head + i]
            cells[i] = cells[head + i]
        return keys, cells, 0, live
    keep = live if compact else tail
    start = head if compact else 0
    size = 2 * keys.shape[0]
    while size < keep + need:
        size *= 2
    grown_keys = np.empty(size)
    grown_cells = np.empty(size, dtype=np.int64)
    for i in range(keep):
        grown_keys[i] = keys[start + i]
        grown_cells[i] = cells[start + i]
    return grown_keys, grown_cells, head - start, tail - start


@jit
def _settle(
    grid: tuple[np.ndarray, int, int, int, int, np.ndarray],
    dist: np.ndarray,
    pred: np.ndarray,
    keys0: np.ndarray,
    cells0: np.ndarray,
    keys1: np.ndarray,
    cells1: np.ndarray,
    tie: np.ndarray,
    undo_cell: np.ndarray,
    undo_pred: np.ndarray,
    groups: np.ndarray,
    expanded: np.ndarray,
    group_of: np.ndarray,
    at: np.ndarray,
    target: int,
) -> int:
    """Run :func:`search`'s Dijkstra from the queue state ``at`` (head and tail of
    each queue, written back on return) until the queues are empty (:data:`DONE`), the cell
    ``target`` (if >= 0) is settled (:data:`SETTLED`: its distance is at most the next key,
    so no later pop changes it or its predecessors), or the next group of tied entries may
    not fit the arrays (:data:`ROOM`; ``at[4]`` is its size, and each of its vertices pushes
    at most four entries into each queue). The arrays are arguments, never rebound here,
    which keeps the compiled loop free of reference counting.

    A *recording* search (``group_of`` has a slot per cell) also logs what
    :func:`rewind` needs to take it back to the start of any group of tied entries:
    each group's queue heads and tails and log lengths (six entries of ``groups``), the vertices
    in the order they were expanded (``expanded``) and the group each was expanded in
    (``group_of``), and the cell and the predecessor every write replaced (``undo_*``; the
    distance it replaced is the predecessor's plus the move, and that predecessor's is
    final). ``at[5:8]`` count the undo entries, groups and expanded vertices.

    A cell is free when its count in ``blocked`` (padded by ``pad``) is at most 0, or it is
    the source. The eight moves are taken in the order of ``_NEIGHBOURS`` (right, left, up,
    down, then the diagonals up-right, up-left, down-right, down-left; "up" is the next
    row). The helpers are written out here, not called: a compiled call that is passed
    arrays counts references to them, which made the loop ten times slower.
    """
    blocked, pad, height, width, source, weights = grid
    flat = blocked.reshape(blocked.size)
    padded_width = width + 2 * pad
    w0 = weights[0]
    w1 = weights[4]
    inv = 1.0 / width
    head0, tail0, head1, tail1 = at[0], at[1], at[2], at[3]
    record = group_of.shape[0] > 0
    n_undo, n_groups, n_expanded = at[5], at[6], at[7]
    while head0 < tail0 or head1 < tail1:
        key = np.inf
        if head0 < tail0:
            key = keys0[head0]
        if head1 < tail1 and keys1[head1] < key:
            key = keys1[head1]
        if target >= 0 and dist[target] <= key:
            at[0], at[1], at[2], at[3] = head0, tail0, head1, tail1
            at[5], at[6], at[7] = n_undo, n_groups, n_expanded
            return SETTLED
        end0 = head0
        while end0 < tail0 and keys0[end0] == key:
            end0 += 1
        end1 = head1
        while end1 < tail1 and keys1[end1] == key:
            end1 += 1
        m = end0 - head0 + end1 - head1
        room = m <= tie.shape[0] and tail0 + 4 * m <= keys0.shape[0]
        room = room and tail1 + 4 * m <= keys1.shape[0]
        if record:
            room = room and n_undo + 8 * m <= undo_cell.shape[0]
            room = (
                room and 6 * n_groups + 6 <= groups.shape[0] and n_expanded + m <= expanded.shape[0]
            )
        if not room:
            at[0], at[1], at[2], at[3], at[4] = head0, tail0, head1, tail1, m
            at[5], at[6], at[7] = n_undo, n_groups, n_expanded
            return ROOM
        if record:
            row = 6 * n_groups
            groups[row], groups[row + 1], groups[row + 2] = head0, tail0, head1
            groups[row + 3], groups[row + 4], groups[row + 5] = tail1, n_undo, n_expanded
            n_groups += 1
        for j in range(m):  # the group, larger index first (insertion sort: ties are few)
            v = cells0[head0 + j] if j < end0 - head0 else cells1[head1 + j - (end0 - head0)]
            i = j
            while i > 0 and tie[i - 1] < v:
                tie[i] = tie[i - 1]
                i -= 1
            tie[i] = v
        head0, head1 = end0, end1
        for j in range(m):
            v = tie[j]
            if dist[v] < key:  # a stale entry: v was reached by a shorter path since
                continue
            if record:
                group_of[v] = n_groups - 1
                expanded[n_expanded] = v
                n_expanded += 1
            r = int(v * inv)  # v // width without a division; exact after the correction
            if r * width > v:
                r -= 1
            elif (r + 1) * width <= v:
                r += 1
            c = v - r * width
            # Which of the eight cells around v are free (in the grid, and a count <= 0 or
            # the source), then which moves are open: a diagonal needs both cells beside it.
            base = (r + pad) * padded_width + c + pad
            up, down, right, left = r + 1 < height, r > 0, c + 1 < width, c > 0
            free_r = right and (flat[base + 1] <= 0 or v + 1 == source)
            free_l = left and (flat[base - 1] <= 0 or v - 1 == source)
            free_u = up and (flat[base + padded_width] <= 0 or v + width == source)
            free_d = down and (flat[base - padded_width] <= 0 or v - width == source)
            ur, ul = base + padded_width + 1, base + padded_width - 1
            dr, dl = base - padded_width + 1, base - padded_width - 1
            open_ = (
                free_r,
                free_l,
                free_u,
                free_d,
                free_u and free_r and (flat[ur] <= 0 or v + width + 1 == source),
                free_u and free_l and (flat[ul] <= 0 or v + width - 1 == source),
                free_d and free_r and (flat[dr] <= 0 or v - width + 1 == source),
                free_d and free_l and (flat[dl] <= 0 or v - width - 1 == source),
            )
            offsets = (1, -1, width, -width, width + 1, width - 1, 1 - width, -1 - width)
            straight = key + w0
            diagonal = key + w1
            for k in range(8):  # the order of _NEIGHBOURS
                if not open_[k]:
                    continue
                b = v + offsets[k]
                step = straight if k < 4 else diagonal
                if dist[b] > step:
                    if record:
                        undo_cell[n_undo] = b
                        undo_pred[n_undo] = pred[b]
                        n_undo += 1
                    dist[b] = step
                    pred[b] = v
                    if k < 4:
                        keys0[tail0] = step
                        cells0[tail0] = b
                        tail0 += 1
                    else:
                        keys1[tail1] = step
                        cells1[tail1] = b
                        tail1 += 1
    at[0], at[1], at[2], at[3] = head0, tail0, head1, tail1
    at[5], at[6], at[7] = n_undo, n_groups, n_expanded
    return DONE


@jit
def _grown(a: np.ndarray, used: int, need: int) -> np.ndarray:
    """``a`` when it has room for ``need`` entries after its first ``used``, else a copy of
    those in an array at least twice as long."""
    if used + need <= a.shape[0]:
        return a
    size = 2 * a.shape[0]
    while size < used + need:
        size *= 2
    out = np.empty(size, dtype=a.dtype)
    for i in range(used):
        out[i] = a[i]
    return out


@jit
def search(
    grid: tuple[np.ndarray, int, int, int, int, np.ndarray],
    dist: np.ndarray,
    pred: np.ndarray,
    queues: tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray, np.ndarray],
    log: tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray, np.ndarray],
    at: np.ndarray,
    target: int,
) -> tuple[tuple[np.ndarray, ...], tuple[np.ndarray, ...], bool]:
    """Resume the cost-to-go's Dijkstra over ``grid`` = (blocked, pad, height, width,
    source, weights) (state ``dist``, ``pred``,
    ``queues`` = (keys0, cells0, keys1, cells1, tie), ``log`` = (undo_cell, undo_pred,
    groups, expanded, group_of), empty unless it records, and ``at``) until
    ``target`` is settled (``target < 0``: until the end); the queues and the log (grown if
    they had to) and whether the search is over. Pausing and resuming pops the same cells in
    the same order as one run, so the field is the same.

    The moves cost ``weights[0]`` (moves 0-3) or ``weights[4]`` (4-7). A vertex pushes
    ``dist + weight`` and vertices are popped in order of distance, so each weight's queue
    is a FIFO already sorted by key: no heap and no edge list, the work of a breadth-first
    search. The entries that tie on the smallest key are taken from both queues at once (no
    later push can tie them: it adds a positive weight) and popped larger index first, and
    a move is relaxed with ``dist + weight`` and a strict ``>``, so ties are broken the same
    way on every machine."""
    keys0, cells0, keys1, cells1, tie = queues
    undo_cell, undo_pred, groups, expanded, group_of = log
    record = group_of.shape[0] > 0
    while True:
        state = _settle(
            grid,
            dist,
            pred,
            keys0,
            cells0,
            keys1,
            cells1,
            tie,
            undo_cell,
            undo_pred,
            groups,
            expanded,
            group_of,
            at,
            target,
        )
        if state != ROOM:
            queues = (keys0, cells0, keys1, cells1, tie)
            log = (undo_cell, undo_pred, groups, expanded, group_of)
            return queues, log, state == DONE
        m = at[4]
        if m > tie.shape[0]:
            tie = np.empty(2 * m, dtype=np.int64)
        keys0, cells0, at[0], at[1] = _room(keys0, cells0, at[0], at[1], 4 * m, not record)
        keys1, cells1, at[2], at[3] = _room(keys1, cells1, at[2], at[3], 4 * m, not record)
        if record:
            undo_cell = _grown(undo_cell, at[5], 8 * m)
            undo_pred = _grown(undo_pred, at[5], 8 * m)
            groups = _grown(groups, 6 * at[6], 6)
            expanded = _grown(expanded, at[7], m)


def start_search(
    height: int, width: int, source: int, record: bool = False
) -> tuple[np.ndarray, np.ndarray, tuple[np.ndarray, ...], tuple[np.ndarray, ...], np.ndarray]:
    """The state of a search from ``source`` before its first pop: ``dist``, ``pred``, the
    queues, the log (of a ``record``-ing search, else empty arrays) and the queues' heads
    and tails and the log's lengths (:func:`search`)."""
    n = height * width
    dist = np.full(n, np.inf)
    pred = np.full(n, -9999, dtype=np.int32)
    keys0, cells0 = np.empty(1024), np.empty(1024, dtype=np.int64)
    keys1, cells1 = np.empty(1024), np.empty(1024, dtype=np.int64)
    tie = np.empty(64, dtype=np.int64)
    at = np.zeros(8, dtype=np.int64)
    size = 1024 if record else 0
    log = (
        np.empty(size, dtype=np.int32),
        np.empty(size, dtype=np.int32),
        np.empty(6 * size, dtype=np.int64),
        np.empty(size, dtype=np.int32),
        np.full(n if record else 0, -1, dtype=np.int32),
    )
    dist[source] = 0.0
    keys0[0] = 0.0
    cells0[0] = source
    at[1] = 1
    return dist, pred, (keys0, cells0, keys1, cells1, tie), log, at


@jit
def rewind(
    grid: tuple[np.ndarray, int, int, int, int, np.ndarray],
    blocked: np.ndarray,
    dist: np.ndarray,
    pred: np.ndarray,
    log: tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray, np.ndarray],
    at: np.ndarray,
) -> bool:
    """Make a recording search over ``grid`` the same search over ``blocked`` (the memory's
    padded counts now, copied into the grid): taken back to the start of the first group
    whose expansions read a cell that changed between free and blocked, so that going on
    pops what a new search over ``blocked`` would, with the same sums. Every group before
    it read only unchanged cells (a vertex reads its eight neighbours), so a new search
    passes through the very same state there. Returns whether the search was taken back
    (then it is not over).

    A recompute of the cost-to-go after a cell on its path was blocked then costs the part
    of the search after the changed cells, which lie within sensor range of the robot, the
    cell the search was run to: a fraction of the whole search."""
    old, pad, height, width, source, weights = grid
    undo_cell, undo_pred, groups, expanded, group_of = log
    n_groups = at[6]
    first = n_groups
    was, now = old.reshape(old.size), blocked.reshape(blocked.size)
    padded_width = width + 2 * pad
    for i in range(was.shape[0]):
        if was[i] == now[i]:
            continue
        changed = (was[i] > 0) != (now[i] > 0)
        was[i] = now[i]
        r, c = i // padded_width - pad, i % padded_width - pad
        if not changed or r < 0 or r >= height or c < 0 or c >= width:
            continue
        if r * width + c == source:  # the source is free whatever its count
            continue
        for rr in range(max(r - 1, 0), min(r + 2, height)):
            for cc in range(max(c - 1, 0), min(c + 2, width)):
                g = group_of[rr * width + cc]
                if g >= 0 and g < first:
                    first = g
    if first == n_groups:
        return False
    row = 6 * first
    stop = groups[row + 4]
    for i in range(at[5] - 1, stop - 1, -1):  # the writes undone, last first
        b, v = undo_cell[i], undo_pred[i]
        pred[b] = v
        if v < 0:
            dist[b] = np.inf
        elif b // width == v // width or b % width == v % width:
            dist[b] = dist[v] + weights[0]
        else:
            dist[b] = dist[v] + weights[4]
    for i in range(groups[row + 5], at[7]):
        group_of[expanded[i]] = -1
    for j in range(4):
        at[j] = groups[row + j]
    at[5], at[6], at[7] = stop, first, groups[row + 5]
    return True


def whole_search(
    blocked: np.ndarray, pad: int, height: int, width: int, source: int
) -> tuple[np.ndarray, np.ndarray]:
    """The cost-to-go's field from ``source`` over the cells whose count in ``blocked`` (the
    memory's grid padded by ``pad``) is at most 0, and the source: distances and
    predecessors (``int32``, -9999 where none), :func:`search` run to the end."""
    dist, pred, queues, log, at = start_search(height, width, source)
    search((blocked, pad, height, width, source, WEIGHTS), dist, pred, queues, log, at, -1)
    return dist, pred
