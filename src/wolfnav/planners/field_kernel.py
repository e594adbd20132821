"""The cost-to-go's grid work as compiled loops (see :mod:`wolfnav._jit`).

:func:`chain_broken_loops` is the test of :meth:`wolfnav.planners.geodesic.CostToGo._broken`;
:func:`open_edges_loops` builds the CSR arrays of the open moves that
:meth:`wolfnav.planners.geodesic.GridGraph.distances` hands to SciPy's Dijkstra. Both do
integer work and copies only, so any loop gives the NumPy answer. :data:`CHAIN_BROKEN` and
:data:`OPEN_EDGES` are them compiled, or ``None`` without Numba.
"""

from __future__ import annotations

import numpy as np

from wolfnav._jit import kernel


def chain_broken_loops(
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


CHAIN_BROKEN = kernel(chain_broken_loops)


def open_edges_loops(
    free: np.ndarray,
    height: int,
    width: int,
    drow: np.ndarray,
    dcol: np.ndarray,
    weights: np.ndarray,
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """CSR ``(data, indices, indptr)`` of the open 8-connected moves over ``free`` (flat,
    row-major): both cells free and, for a diagonal, both cells beside it free.

    Rows are source cells; within a row the moves follow the neighbour order given by
    ``drow``, ``dcol`` and ``weights`` (those of :data:`wolfnav.planners.geodesic._NEIGHBOURS`),
    so the arrays equal those :class:`~wolfnav.planners.geodesic.GridGraph` builds with NumPy.
    """
    n = height * width
    indptr = np.zeros(n + 1, dtype=np.int64)
    indices = np.empty(8 * n, dtype=np.int64)
    data = np.empty(8 * n)
    m = 0
    for r in range(height):
        for c in range(width):
            a = r * width + c
            if free[a]:
                for k in range(8):
                    r2, c2 = r + drow[k], c + dcol[k]
                    if r2 < 0 or r2 >= height or c2 < 0 or c2 >= width:
                        continue
                    b = r2 * width + c2
                    if free[b] and free[r * width + c2] and free[r2 * width + c]:
                        indices[m] = b
                        data[m] = weights[k]
                        m += 1
            indptr[a + 1] = m
    return data[:m], indices[:m], indptr


OPEN_EDGES = kernel(open_edges_loops)
