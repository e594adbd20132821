"""Whether the followed path is still open, as one compiled loop (see :mod:`wolfnav._jit`).

:func:`chain_broken_loops` is the test of :meth:`wolfnav.planners.geodesic.CostToGo._broken`
(integer work only, so any loop gives the NumPy answer); :data:`CHAIN_BROKEN` is it
compiled, or ``None`` without Numba.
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
