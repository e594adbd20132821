"""The compiled open-path test (``field_kernel``) answers as ``CostToGo._broken`` does."""

from __future__ import annotations

import numpy as np
import pytest

from wolfnav.planners import field_kernel, geodesic
from wolfnav.planners.geodesic import CostToGo
from wolfnav.sensing.memory import OccupancyMemory

KERNELS = [pytest.param(field_kernel.chain_broken_loops, id="python-loops")]
if field_kernel.CHAIN_BROKEN is not None:
    KERNELS.append(pytest.param(field_kernel.CHAIN_BROKEN, id="compiled"))


@pytest.mark.parametrize("kernel", KERNELS)
@pytest.mark.parametrize("aligned", [True, False])
def test_chain_broken_equals_numpy(monkeypatch, kernel, aligned):
    rng = np.random.default_rng(5)
    mem = OccupancyMemory((0.0, 0.0, 30.0, 20.0), 1.0, 0.0, aligned=aligned)
    blocked, pad = mem.padded_blocked
    blocked[pad:-pad, pad:-pad] = rng.random((mem.height, mem.width)) < 0.08
    field = CostToGo(mem, lookahead=5.0)
    answers = []
    for _ in range(300):
        # A random 8-connected walk, sometimes through the goal cell.
        r, c = int(rng.integers(1, mem.height - 1)), int(rng.integers(1, mem.width - 1))
        chain = [r * mem.width + c]
        for _ in range(int(rng.integers(1, 12))):
            r = min(max(r + int(rng.integers(-1, 2)), 0), mem.height - 1)
            c = min(max(c + int(rng.integers(-1, 2)), 0), mem.width - 1)
            chain.append(r * mem.width + c)
        field._goal_cell = chain[-1] if rng.random() < 0.3 else -1
        monkeypatch.setattr(geodesic, "CHAIN_BROKEN", None)
        want = field._broken(chain)
        monkeypatch.setattr(geodesic, "CHAIN_BROKEN", kernel)
        assert field._broken(chain) == want
        answers.append(want)
    assert 0 < sum(answers) < len(answers)


EDGES = [pytest.param(field_kernel.open_edges_loops, id="python-loops")]
if field_kernel.OPEN_EDGES is not None:
    EDGES.append(pytest.param(field_kernel.OPEN_EDGES, id="compiled"))


@pytest.mark.parametrize("kernel", EDGES)
@pytest.mark.parametrize(("height", "width"), [(1, 1), (1, 6), (5, 1), (7, 9), (31, 23)])
def test_open_edges_equal_numpy(monkeypatch, kernel, height, width):
    """The CSR arrays (hence SciPy's distances and predecessors) equal the NumPy build's."""
    rng = np.random.default_rng(height * 100 + width)
    for density in (0.0, 0.15, 0.5, 1.0):
        free = rng.random((height, width)) >= density
        graph = geodesic.GridGraph(height, width)
        monkeypatch.setattr(geodesic, "OPEN_EDGES", None)
        want = graph.open_edges(free)
        want_dist, want_pred = graph.distances(free, 0)
        monkeypatch.setattr(geodesic, "OPEN_EDGES", kernel)
        got = graph.open_edges(free)
        for a, b in zip(got, want, strict=True):
            assert a.dtype == b.dtype and np.array_equal(a, b)
        dist, pred = graph.distances(free, 0)
        assert np.array_equal(dist, want_dist) and np.array_equal(pred, want_pred)
