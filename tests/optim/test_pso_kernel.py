"""The compiled PSO and WDO bookkeeping (``pso_kernel``) gives the NumPy runs bit for bit."""

from __future__ import annotations

import numpy as np
import pytest
from kernel_forms import forms

from wolfnav import optim
from wolfnav.optim import pso, pso_kernel, wdo

LOOPS = (pso_kernel.swarm_move_loops, pso_kernel.personal_best_loops, pso_kernel.wind_move_loops)
COMPILED = (
    (pso_kernel.SWARM_MOVE, pso_kernel.PERSONAL_BEST, pso_kernel.WIND_MOVE)
    if pso_kernel.SWARM_MOVE is not None
    else None
)
VARIANTS = forms(LOOPS, COMPILED)


def _run(kernels, name, f, d, seed):
    saved = pso.SWARM_MOVE, pso.PERSONAL_BEST, wdo.WIND_MOVE
    pso.SWARM_MOVE, pso.PERSONAL_BEST, wdo.WIND_MOVE = kernels
    try:
        return optim.make(name).minimize(
            f, [-5.0] * d, [5.0] * d, n_agents=8, n_iter=40, rng=np.random.default_rng(seed)
        )
    finally:
        pso.SWARM_MOVE, pso.PERSONAL_BEST, wdo.WIND_MOVE = saved


@pytest.mark.parametrize("kernels", VARIANTS)
@pytest.mark.parametrize("name", ["pso", "apso", "wdo"])
@pytest.mark.parametrize("d", [1, 3])
def test_kernel_run_equals_numpy_run(kernels, name, cost, d):
    for seed in range(3):
        got = _run(kernels, name, cost, d, seed)
        want = _run((None, None, None), name, cost, d, seed)
        assert got.x.tobytes() == want.x.tobytes() and got.fun == want.fun
        assert got.history.tobytes() == want.history.tobytes()
