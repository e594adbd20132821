"""D* Lite's search as compiled loops over arrays (:class:`~wolfnav.planners.dstar_lite.DStarLite`).

The state is ``g`` and ``rhs`` per padded cell, the queued key of each cell (``key1``,
``key2``, ``queued``), and a binary heap of ``(k1, k2, cell)`` entries with lazy deletion
(an entry is live while the cell is queued with that key). Costs are integers (micro-cells)
held in float64, exact far beyond any grid here; the heap pops in the order of the
``(k1, k2, cell)`` tuples, so ties are broken the same way on every machine.

``state`` holds ``[heap size, start, goal, expansions, padded width, start row, start
column, queued cells]``; ``moves`` is ``(8, 3)``: each move's offset and the offsets of the
two cells beside a diagonal (0 for a straight move); ``costs`` their integer costs (the
straight ones first, then the diagonals).
"""

from __future__ import annotations

import math

import numpy as np

from wolfnav._jit import jit

SIZE, START, GOAL, EXPANSIONS, WIDE, START_ROW, START_COL, QUEUED = range(8)
# The most heap entries one expansion pushes: its eight neighbours and itself.
PUSHES_PER_EXPANSION = 9


@jit
def _before(a1: float, a2: float, au: int, b1: float, b2: float, bu: int) -> bool:
    """``(a1, a2, au) < (b1, b2, bu)``, as Python compares tuples."""
    if a1 != b1:
        return a1 < b1
    if a2 != b2:
        return a2 < b2
    return au < bu


@jit
def _push(
    hk1: np.ndarray,
    hk2: np.ndarray,
    hu: np.ndarray,
    state: np.ndarray,
    k1: float,
    k2: float,
    u: int,
) -> None:
    """Push ``(k1, k2, u)`` (the arrays have room)."""
    i = state[SIZE]
    state[SIZE] = i + 1
    while i > 0:
        p = (i - 1) >> 1
        if _before(k1, k2, u, hk1[p], hk2[p], hu[p]):
            hk1[i], hk2[i], hu[i] = hk1[p], hk2[p], hu[p]
            i = p
        else:
            break
    hk1[i], hk2[i], hu[i] = k1, k2, u


@jit
def _pop(hk1: np.ndarray, hk2: np.ndarray, hu: np.ndarray, state: np.ndarray) -> None:
    """Drop the top entry."""
    size = state[SIZE] - 1
    state[SIZE] = size
    if size == 0:
        return
    k1, k2, u = hk1[size], hk2[size], hu[size]
    i = 0
    while True:
        c = 2 * i + 1
        if c >= size:
            break
        if c + 1 < size and _before(hk1[c + 1], hk2[c + 1], hu[c + 1], hk1[c], hk2[c], hu[c]):
            c += 1
        if _before(hk1[c], hk2[c], hu[c], k1, k2, u):
            hk1[i], hk2[i], hu[i] = hk1[c], hk2[c], hu[c]
            i = c
        else:
            break
    hk1[i], hk2[i], hu[i] = k1, k2, u


@jit
def _h(state: np.ndarray, s: int, diagonal: float, unit: float) -> float:
    """Octile distance in micro-cells from the start to padded cell ``s``."""
    wide = state[WIDE]
    r = s // wide
    dr = abs(r - state[START_ROW])
    dc = abs(s - r * wide - state[START_COL])
    if dr < dc:
        dr, dc = dc, dr
    return (diagonal - unit) * dc + unit * dr


@jit
def _cost(blocked: np.ndarray, moves: np.ndarray, costs: np.ndarray, u: int, k: int) -> float:
    """The cost of move ``k`` from ``u`` (``inf`` when an end or a cell beside it is blocked)."""
    if (
        blocked[u]
        or blocked[u + moves[k, 0]]
        or blocked[u + moves[k, 1]]
        or blocked[u + moves[k, 2]]
    ):
        return math.inf
    return costs[k]


@jit
def _best_rhs(
    blocked: np.ndarray, moves: np.ndarray, costs: np.ndarray, g: np.ndarray, u: int
) -> float:
    best = math.inf
    for k in range(8):
        t = _cost(blocked, moves, costs, u, k) + g[u + moves[k, 0]]
        if t < best:
            best = t
    return best


@jit
def _update_vertex(
    g: np.ndarray,
    rhs: np.ndarray,
    key1: np.ndarray,
    key2: np.ndarray,
    queued: np.ndarray,
    hk1: np.ndarray,
    hk2: np.ndarray,
    hu: np.ndarray,
    state: np.ndarray,
    km: float,
    diagonal: float,
    unit: float,
    u: int,
) -> None:
    """Fig. 4's UpdateVertex with a lazily deleted queue."""
    if g[u] != rhs[u]:
        m = g[u] if g[u] < rhs[u] else rhs[u]
        k1 = m + _h(state, u, diagonal, unit) + km
        if not (queued[u] and key1[u] == k1 and key2[u] == m):
            if not queued[u]:
                queued[u] = 1
                state[QUEUED] += 1
            key1[u], key2[u] = k1, m
            _push(hk1, hk2, hu, state, k1, m, u)
    elif queued[u]:
        queued[u] = 0
        state[QUEUED] -= 1


@jit
def search(
    blocked: np.ndarray,
    moves: np.ndarray,
    costs: np.ndarray,
    g: np.ndarray,
    rhs: np.ndarray,
    key1: np.ndarray,
    key2: np.ndarray,
    queued: np.ndarray,
    hk1: np.ndarray,
    hk2: np.ndarray,
    hu: np.ndarray,
    state: np.ndarray,
    km: float,
) -> bool:
    """Fig. 4's ComputeShortestPath, as :meth:`DStarLite.compute_shortest_path` runs it.

    Returns True when it stopped because the heap might not hold the next expansion's
    pushes (grow the heap arrays and call again), False when done."""
    s = state[START]
    goal = state[GOAL]
    unit, diagonal = costs[0], costs[4]  # a straight and a diagonal move
    while True:
        while state[SIZE] > 0:  # the top live entry
            u = hu[0]
            if queued[u] and key1[u] == hk1[0] and key2[u] == hk2[0]:
                break
            _pop(hk1, hk2, hu, state)
        if state[SIZE] == 0:
            return False
        if state[SIZE] + PUSHES_PER_EXPANSION > hu.shape[0]:
            return True
        k1, k2, u = hk1[0], hk2[0], hu[0]
        ms = g[s] if g[s] < rhs[s] else rhs[s]
        s1 = ms + _h(state, s, diagonal, unit) + km
        if not ((k1 < s1 or (k1 == s1 and k2 < ms)) or rhs[s] > g[s]):
            return False
        mu = g[u] if g[u] < rhs[u] else rhs[u]
        n1 = mu + _h(state, u, diagonal, unit) + km
        if k1 < n1 or (k1 == n1 and k2 < mu):
            key1[u], key2[u] = n1, mu
            _push(hk1, hk2, hu, state, n1, mu, u)
            continue
        _pop(hk1, hk2, hu, state)
        queued[u] = 0
        state[QUEUED] -= 1
        state[EXPANSIONS] += 1
        if g[u] > rhs[u]:
            gu = rhs[u]
            g[u] = gu
            for k in range(8):
                v = u + moves[k, 0]
                cost = _cost(blocked, moves, costs, u, k)
                if cost + gu < rhs[v] and v != goal:
                    rhs[v] = cost + gu
                _update_vertex(
                    g, rhs, key1, key2, queued, hk1, hk2, hu, state, km, diagonal, unit, v
                )
        else:
            g_old = g[u]
            g[u] = math.inf
            for k in range(8):
                v = u + moves[k, 0]
                cost = _cost(blocked, moves, costs, u, k)
                if cost < math.inf and v != goal and rhs[v] == cost + g_old:
                    rhs[v] = _best_rhs(blocked, moves, costs, g, v)
                _update_vertex(
                    g, rhs, key1, key2, queued, hk1, hk2, hu, state, km, diagonal, unit, v
                )
            _update_vertex(g, rhs, key1, key2, queued, hk1, hk2, hu, state, km, diagonal, unit, u)


@jit
def update_cells(
    blocked: np.ndarray,
    cells: np.ndarray,
    values: np.ndarray,
    height: int,
    width: int,
    moves: np.ndarray,
    costs: np.ndarray,
    g: np.ndarray,
    rhs: np.ndarray,
    key1: np.ndarray,
    key2: np.ndarray,
    queued: np.ndarray,
    hk1: np.ndarray,
    hk2: np.ndarray,
    hu: np.ndarray,
    state: np.ndarray,
    km: float,
) -> int:
    """:meth:`DStarLite.update_cells` on padded ``cells`` (the heap has room for 72 pushes
    per cell): set their blocked status, handle every directed edge whose cost changed from
    each touched cell once (the result does not depend on their order: the new ``rhs`` values
    read only ``g``, which this leaves alone); returns how many edges changed."""
    goal = state[GOAL]
    unit, diagonal = costs[0], costs[4]  # a straight and a diagonal move
    wide = state[WIDE]
    old = blocked.copy()
    touched = np.empty(9 * cells.shape[0], dtype=np.int64)
    m = 0
    for i in range(cells.shape[0]):
        p = cells[i]
        value = 1 if values[i] else 0
        if p == goal or blocked[p] == value:
            continue
        blocked[p] = value
        for dr in range(-1, 2):
            for dc in range(-1, 2):
                u = p + dr * wide + dc
                r = u // wide
                if 0 < r <= height and 0 < u - r * wide <= width:
                    touched[m] = u
                    m += 1
    seen = np.zeros(blocked.shape[0], dtype=np.uint8)
    changed = 0
    for i in range(m):
        u = touched[i]
        if seen[u]:
            continue
        seen[u] = 1
        for k in range(8):
            c_old = _cost(old, moves, costs, u, k)
            c_new = _cost(blocked, moves, costs, u, k)
            if c_old == c_new:
                continue
            changed += 1
            gv = g[u + moves[k, 0]]
            if c_old > c_new:
                if u != goal and c_new + gv < rhs[u]:
                    rhs[u] = c_new + gv
            elif u != goal and rhs[u] == c_old + gv:
                rhs[u] = _best_rhs(blocked, moves, costs, g, u)
            _update_vertex(g, rhs, key1, key2, queued, hk1, hk2, hu, state, km, diagonal, unit, u)
    return changed


@jit
def path(
    blocked: np.ndarray,
    moves: np.ndarray,
    costs: np.ndarray,
    g: np.ndarray,
    state: np.ndarray,
    limit: int,
) -> np.ndarray:
    """:meth:`DStarLite.path` in padded cells: from the start, up to ``limit`` successors
    each minimising ``c + g`` (first in move order on ties), stopping at the goal, a dead
    end or a cell already on the path."""
    out = np.empty(limit + 1, dtype=np.int64)
    node = state[START]
    out[0] = node
    n = 1
    for _ in range(limit):
        if node == state[GOAL]:
            break
        best, best_cost = -1, math.inf
        for k in range(8):
            t = _cost(blocked, moves, costs, node, k) + g[node + moves[k, 0]]
            if t < best_cost:
                best, best_cost = node + moves[k, 0], t
        if best < 0:
            break
        seen = False
        for j in range(n):
            if out[j] == best:
                seen = True
                break
        if seen:
            break
        out[n] = best
        n += 1
        node = best
    return out[:n]
