"""The GWO iteration's bookkeeping as compiled loops (see :mod:`wolfnav._jit`).

Three pieces of :meth:`wolfnav.optim.gwo.GWO._minimize`, operation for operation: the
``(r1 − ½)·D`` slabs (:func:`pack_moves_loops`), the clip to the box
(:func:`clip_loops`), and the elitist leader merge (:func:`merge_leaders_loops`, a stable
ranking with NaN last, as ``argsort(kind="stable")`` ranks). The leader combination
itself (a BLAS product) and the cost function stay where they are. :data:`PACK_MOVES`,
:data:`CLIP` and :data:`MERGE_LEADERS` are the compiled versions, or ``None`` without Numba.
"""

from __future__ import annotations

import math

import numpy as np

from wolfnav._jit import fmax, fmin, kernel


def pack_moves_loops(
    C: np.ndarray, L: np.ndarray, X: np.ndarray, H: np.ndarray, out: np.ndarray
) -> None:
    """``out = |C·L − X|·H`` elementwise over ``(3, n, d)``: eq (12) times the random part
    of eq (9)."""
    for k in range(out.shape[0]):
        for i in range(out.shape[1]):
            for j in range(out.shape[2]):
                out[k, i, j] = abs(C[k, i, j] * L[k, i, j] - X[k, i, j]) * H[k, i, j]


def clip_loops(X: np.ndarray, lo: np.ndarray, hi: np.ndarray) -> None:
    """``X = minimum(maximum(X, lo), hi)`` in place over ``(3, n, d)``."""
    for k in range(X.shape[0]):
        for i in range(X.shape[1]):
            for j in range(X.shape[2]):
                X[k, i, j] = fmin(fmax(X[k, i, j], lo[k, i, j]), hi[k, i, j])


def _before(a: float, b: float) -> bool:
    """Whether ``a`` ranks strictly before ``b`` in an ascending sort with NaN last."""
    return a < b or (b != b and a == a)


def top3_loops(cb: np.ndarray, top: np.ndarray) -> None:
    """The indices of the three first of ``cb`` in a stable ascending sort, NaN last."""
    filled = 0
    for i in range(cb.shape[0]):
        v = cb[i]
        p = filled
        while p > 0 and _before(v, cb[top[p - 1]]):
            p -= 1
        if p < 3:
            for q in range(min(filled, 2), p, -1):
                top[q] = top[q - 1]
            top[p] = i
            filled = min(filled + 1, 3)


def merge_leaders_loops(
    cb: np.ndarray, c: np.ndarray, Q: np.ndarray, L: np.ndarray, top: np.ndarray
) -> bool:
    """Rank the leaders' costs ``cb[:3]`` and the pack's ``c`` (written to ``cb[3:]``); when
    someone beat delta, make the three best (ties keep the older, NaN and -inf ranked as
    +inf) the leaders: rows 0-2 of ``Q`` and ``cb``, and ``L[k]`` = leader ``k`` over the
    agents. Returns whether the leaders were merged."""
    n = c.shape[0]
    for i in range(n):
        cb[3 + i] = c[i]
    _top3(cb, top)
    if top[2] == 2:
        return False
    if not (cb[top[0]] > -math.inf and cb[top[2]] == cb[top[2]]):
        for i in range(n):
            cb[3 + i] = c[i] if c[i] > -math.inf else math.inf
        _top3(cb, top)
    d = Q.shape[1]
    rows = np.empty((3, d))
    values = np.empty(3)
    for k in range(3):
        values[k] = cb[top[k]]
        for j in range(d):
            rows[k, j] = Q[top[k], j]
    for k in range(3):
        cb[k] = values[k]
        for j in range(d):
            Q[k, j] = rows[k, j]
            for i in range(L.shape[1]):
                L[k, i, j] = rows[k, j]
    return True


PACK_MOVES = kernel(pack_moves_loops)
CLIP = kernel(clip_loops)
TOP3 = None
_top3 = top3_loops
if PACK_MOVES is not None:  # compiled helpers for the compiled merge (callable from Python too)
    _before = kernel(_before)
    _top3 = TOP3 = kernel(top3_loops)
MERGE_LEADERS = kernel(merge_leaders_loops)
