"""The cost-to-go's path from the robot and the carrot on it, as compiled loops.

:func:`chain`, :func:`mark_chain` and :func:`chain_broken` follow and test the field's path
(the predecessors of :mod:`wolfnav.planners.field_kernel`'s search) from the robot's cell,
and :func:`carrot_path` does all that and picks the carrot on the path in one call
(:meth:`wolfnav.planners.geodesic.CostToGo.carrot`).
"""

from __future__ import annotations

import numpy as np

from wolfnav._jit import jit
from wolfnav.sensing.sight import first_sampled, samples_needed


@jit
def chain_broken(
    cells: np.ndarray, blocked: np.ndarray, pad: int, goal_cell: int, edges: bool
) -> bool:
    """Whether a move along ``cells`` (row-major indices) is closed in ``blocked`` (the
    memory's grid padded by ``pad``, a cell blocked when > 0).

    ``edges``: every move between consecutive cells must have both cells and, for a
    diagonal, both cells beside it unblocked, the goal cell counting as free; otherwise
    only the cells after the first must be unblocked.
    """
    width = blocked.shape[1] - 2 * pad
    for i in range(1, cells.shape[0]):
        rb, cb = divmod(cells[i], width)
        if not edges:
            if blocked[rb + pad, cb + pad] > 0:
                return True
            continue
        ra, ca = divmod(cells[i - 1], width)
        for r, c in ((ra, ca), (rb, cb), (ra, cb), (rb, ca)):
            if blocked[r + pad, c + pad] > 0 and r * width + c != goal_cell:
                return True
    return False


@jit
def chain(pred: np.ndarray, start: int, out: np.ndarray) -> int:
    """The cells from ``start`` along ``pred`` (each cell's next one towards the goal) into
    ``out``, at most ``out.shape[0]``; returns how many (:meth:`CostToGo._chain`)."""
    out[0] = start
    count = 1
    node = start
    while count < out.shape[0]:
        node = pred[node]
        if node < 0:
            break
        out[count] = node
        count += 1
    return count


@jit
def mark_chain(pred: np.ndarray, start: int, on_path: np.ndarray) -> None:
    """``on_path`` set on every cell from ``start`` along ``pred`` to its end (at most one
    pass over the grid)."""
    node = start
    on_path[node] = True
    for _ in range(on_path.shape[0]):
        node = pred[node]
        if node < 0:
            return
        on_path[node] = True


@jit
def sighted_carrot(
    chain: np.ndarray,
    position: np.ndarray,
    goal: np.ndarray,
    goal_cell: int,
    origin: np.ndarray,
    cell: float,
    blocked: np.ndarray,
    pad: int,
    out: np.ndarray,
) -> int:
    """The carrot of :meth:`CostToGo.carrot` on a memory that is not aligned (and of the
    relaxed route, :meth:`~wolfnav.planners.reachability.Unreachability.detour`): of the centres
    of ``chain``'s cells (the goal itself for the goal cell at its end), the last one in
    straight sight of ``position`` (the first, when none is), into ``out``; returns its
    index, or -1 for coordinates too large to sample (the caller then asks the memory).

    Sight is :meth:`~wolfnav.sensing.memory.OccupancyMemory.segments_clear` over the whole
    chain (the samples per segment are the chain's), tested from the far end back: the
    first clear one is the carrot.
    """
    width = blocked.shape[1] - 2 * pad
    count = chain.shape[0]
    ends = np.empty((count, 2))
    for i in range(count):
        row, col = divmod(chain[i], width)
        ends[i, 0] = origin[0] + (col + 0.5) * cell
        ends[i, 1] = origin[1] + (row + 0.5) * cell
    if chain[count - 1] == goal_cell:
        ends[count - 1, 0] = goal[0]
        ends[count - 1, 1] = goal[1]
    n = samples_needed(position, ends, origin, cell)
    if n < 0:
        return -1
    k = 0
    for i in range(count - 1, -1, -1):
        if first_sampled(position, ends[i, 0], ends[i, 1], n, origin, cell, blocked, pad) < 0:
            k = i
            break
    out[0] = ends[k, 0]
    out[1] = ends[k, 1]
    return k


@jit
def carrot_path(
    pred: np.ndarray,
    entry: int,
    limit: int,
    stale: bool,
    blocked: np.ndarray,
    pad: int,
    goal_cell: int,
    position: np.ndarray,
    goal: np.ndarray,
    origin: np.ndarray,
    cell: float,
    on_path: np.ndarray,
    out: np.ndarray,
) -> tuple[int, int]:
    """What :meth:`CostToGo.carrot` does on a memory that is not aligned once the robot's
    entry cell is known, in one call: the path of at most ``limit`` moves from ``entry``
    (:func:`chain`); unless the field was just made (``stale``), whether a cell of it
    is now blocked (:func:`chain_broken`), which ends the call with ``(-2, -1)`` and
    nothing changed; the path marked in ``on_path`` (to the goal when ``stale``,
    :func:`mark_chain`, else the part found); and the carrot on it into ``out``
    (:func:`sighted_carrot`). Returns the carrot's index on the path and its cell, or
    ``(-1, -1)`` for coordinates too large to sample (``on_path`` marked)."""
    cells = np.empty(limit + 1, dtype=np.intp)
    path = cells[: chain(pred, entry, cells)]
    if not stale and chain_broken(path, blocked, pad, goal_cell, False):
        return -2, -1
    if stale:
        mark_chain(pred, entry, on_path)
    else:
        for c in path:
            on_path[c] = True
    k = sighted_carrot(path, position, goal, goal_cell, origin, cell, blocked, pad, out)
    return k, path[k] if k >= 0 else -1
