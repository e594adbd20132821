"""A plain reference for the grid searches: SciPy's Dijkstra over an explicit 8-connected graph."""

from __future__ import annotations

import math

import numpy as np
from scipy.sparse import csr_matrix
from scipy.sparse.csgraph import dijkstra


def octile_field(free: np.ndarray, source: int) -> np.ndarray:
    """Shortest path lengths (cells) from ``source`` over the moves between free cells of the
    (h, w) grid ``free``: 8-connected, a diagonal only when both cells beside it are free."""
    h, w = free.shape
    row, col = np.divmod(np.arange(h * w), w)
    src, dst, cost = [], [], []
    for dr, dc in ((0, 1), (0, -1), (1, 0), (-1, 0), (1, 1), (1, -1), (-1, 1), (-1, -1)):
        r2, c2 = row + dr, col + dc
        inside = (r2 >= 0) & (r2 < h) & (c2 >= 0) & (c2 < w)
        a, r2, c2 = np.flatnonzero(inside), r2[inside], c2[inside]
        r, c = row[a], col[a]
        ok = free[r, c] & free[r2, c2] & free[r, c2] & free[r2, c]
        src.append(a[ok])
        dst.append(r2[ok] * w + c2[ok])
        cost.append(np.full(int(ok.sum()), math.hypot(dr, dc)))
    edges = (np.concatenate(cost), (np.concatenate(src), np.concatenate(dst)))
    return dijkstra(csr_matrix(edges, shape=(h * w, h * w)), directed=True, indices=source)
