"""The swarm planner's GWO iterations on eq (5) as one compiled loop (see :mod:`wolfnav._jit`).

:func:`gwo_eq5_loops` is the iteration loop of :meth:`wolfnav.optim.gwo.GWO._minimize`
(compiled branch) with the planner's fused eq (5) cost inlined: the ``(r1 − ½)·D`` slabs,
the leader combination (the ``(3, 6) @ (6, n·d)`` product, as BLAS's FMA chains compute it),
the clip to the box, the pack's costs and the leader merge, operation for operation. The
pieces are :mod:`wolfnav.optim.gwo_kernel`'s and
:func:`wolfnav.planners.cost_kernel.eq5_fused_loops`, so the loop gives GWO's answer bit for
bit; it is used only where the fused cost is (its checks of this machine's NumPy and BLAS
passed). One call replaces about fifty NumPy and kernel calls per control step.
:data:`GWO_EQ5` is it compiled, or ``None`` without Numba.
"""

from __future__ import annotations

import numpy as np

from wolfnav._jit import chain_product_loops, kernel
from wolfnav.optim.gwo_kernel import (
    CLIP,
    MERGE_LEADERS,
    PACK_MOVES,
    clip_loops,
    merge_leaders_loops,
    pack_moves_loops,
)
from wolfnav.planners.cost_kernel import eq5_fused_loops

_FUSED = kernel(eq5_fused_loops)
_PRODUCT = kernel(chain_product_loops)
# What the loop calls: compiled when it is, plain Python in the tests' loops.
_moves = PACK_MOVES if PACK_MOVES is not None else pack_moves_loops
_clip = CLIP if CLIP is not None else clip_loops
_merge = MERGE_LEADERS if MERGE_LEADERS is not None else merge_leaders_loops
_fused = _FUSED if _FUSED is not None else eq5_fused_loops
_product = _PRODUCT if _PRODUCT is not None else chain_product_loops


def gwo_eq5_loops(
    H: np.ndarray,
    C: np.ndarray,
    W: np.ndarray,
    B: np.ndarray,
    XX: np.ndarray,
    LO: np.ndarray,
    HI: np.ndarray,
    Q: np.ndarray,
    cb: np.ndarray,
    top3: np.ndarray,
    hist: np.ndarray,
    best: float,
    cost_args: tuple,
    out: np.ndarray,
) -> float:
    """Run the ``H.shape[0]`` GWO updates of one block on GWO's working arrays and return
    the best cost; ``hist[t]`` gets the best cost after update ``t``.

    ``H``, ``C`` (m, 3, n, d) are the block's ``r1 − ½`` and ``2·r2``, ``W`` (m, 3, 6) its
    combination weights; ``B``, ``XX``, ``LO``, ``HI``, ``Q``, ``cb``, ``top3`` are
    :meth:`~wolfnav.optim.gwo.GWO._minimize`'s (the pack is ``XX[0]``). ``cost_args`` are
    :func:`~wolfnav.planners.cost_kernel.eq5_fused_loops`' arguments between the pack and
    ``out``, the pack's costs.
    """
    nd = XX.shape[1] * XX.shape[2]
    LL = B[:3]
    tmp = B[3:]
    B2 = B.reshape(6, nd)
    XX2 = XX.reshape(3, nd)
    X = XX[0]
    for j in range(H.shape[0]):
        _moves(C[j], LL, XX, H[j], tmp)
        _product(W[j], B2, XX2)
        _clip(XX, LO, HI)
        _fused(X, *cost_args, out)
        if _merge(cb, out, Q, LL, top3):
            best = cb[0]
        hist[j] = best
    return best


GWO_EQ5 = kernel(gwo_eq5_loops)
