"""The compiled GWO bookkeeping (``gwo_kernel``) gives the NumPy runs bit for bit."""

from __future__ import annotations

import numpy as np
import pytest
from kernel_forms import forms

from wolfnav import optim
from wolfnav.optim import gwo, gwo_kernel

LOOPS = (gwo_kernel.pack_moves_loops, gwo_kernel.clip_loops, gwo_kernel.merge_leaders_loops)
COMPILED = (
    (gwo_kernel.PACK_MOVES, gwo_kernel.CLIP, gwo_kernel.MERGE_LEADERS)
    if gwo_kernel.MERGE_LEADERS is not None
    else None
)
VARIANTS = forms(LOOPS, COMPILED)


def _run(kernels, name, f, d, seed):
    saved = gwo.PACK_MOVES, gwo.CLIP, gwo.MERGE_LEADERS
    gwo.PACK_MOVES, gwo.CLIP, gwo.MERGE_LEADERS = kernels
    try:
        return optim.make(name).minimize(
            f, [-5.0] * d, [5.0] * d, n_agents=8, n_iter=15, rng=np.random.default_rng(seed)
        )
    finally:
        gwo.PACK_MOVES, gwo.CLIP, gwo.MERGE_LEADERS = saved


@pytest.mark.parametrize("kernels", VARIANTS)
@pytest.mark.parametrize("name", ["gwo", "mgwo-a", "mgwo-w", "mgwo"])
@pytest.mark.parametrize("d", [1, 3])
def test_kernel_run_equals_numpy_run(kernels, name, cost, d):
    for seed in range(3):
        got = _run(kernels, name, cost, d, seed)
        want = _run((None, None, None), name, cost, d, seed)
        assert got.x.tobytes() == want.x.tobytes() and got.fun == want.fun
        assert got.history.tobytes() == want.history.tobytes()
