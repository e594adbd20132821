"""The compiled D* Lite (``dstar_kernel``) runs the Python search's exact steps."""

from __future__ import annotations

import numpy as np
import pytest

from wolfnav.planners import dstar_kernel as dk
from wolfnav.planners import dstar_lite
from wolfnav.planners.dstar_lite import CompiledDStarLite, DStarLite

LOOPS = {"SEARCH": dk.search_loops, "UPDATE_CELLS": dk.update_cells_loops, "PATH": dk.path_loops}
VARIANTS = [pytest.param(LOOPS, id="python-loops")]
if dk.SEARCH is not None:
    VARIANTS.append(
        pytest.param(
            {"SEARCH": dk.SEARCH, "UPDATE_CELLS": dk.UPDATE_CELLS, "PATH": dk.PATH}, id="compiled"
        )
    )


def _same(a: DStarLite, b: CompiledDStarLite) -> None:
    assert a.expansions == b.expansions
    assert a.cost_to_goal() == b.cost_to_goal()
    assert np.array_equal(np.array(a._g, dtype=float), b._g)
    assert np.array_equal(np.array(a._rhs, dtype=float), b._rhs)
    assert a.path(40) == b.path(40)


@pytest.mark.parametrize("kernels", VARIANTS)
@pytest.mark.parametrize("seed", range(6))
def test_same_search_as_python(monkeypatch, kernels, seed):
    """Random walls appear and vanish while the start walks along the path."""
    for name, fn in kernels.items():
        monkeypatch.setattr(dk, name, fn)
    rng = np.random.default_rng(seed)
    h, w = (int(x) for x in rng.integers(8, 40, 2))
    blocked = rng.random((h, w)) < 0.15 * (seed % 3)
    start, goal = (int(x) for x in rng.choice(h * w, 2, replace=False))
    a, b = DStarLite(blocked, start, goal), CompiledDStarLite(blocked, start, goal)
    for _ in range(25):
        a.compute_shortest_path()
        b.compute_shortest_path()
        _same(a, b)
        cells = rng.choice(h * w, int(rng.integers(1, 30)), replace=False)
        values = rng.random(cells.size) < 0.7
        assert a.update_cells(cells, values) == b.update_cells(cells, values)
        step = a.path(3)
        here = step[-1] if rng.random() < 0.8 else int(rng.integers(h * w))
        a.move_start(here)
        b.move_start(here)
    a.compute_shortest_path()
    b.compute_shortest_path()
    _same(a, b)
    assert a.expansions > 100


@pytest.mark.parametrize("kernels", VARIANTS[-1:])
def test_heap_grows_and_drops_stale_entries(monkeypatch, kernels):
    """A big open grid: the heap outgrows its first arrays; stale entries are dropped (the
    compiled loops, or as plain Python without Numba)."""
    for name, fn in kernels.items():
        monkeypatch.setattr(dk, name, fn)
    blocked = np.zeros((90, 110), dtype=bool)
    a, b = DStarLite(blocked, 0, 90 * 110 - 1), CompiledDStarLite(blocked, 0, 90 * 110 - 1)
    for k in range(4):
        wall = np.arange(20 + 10 * k, 90 * 110, 110)[:60]
        for s in (a, b):
            s.update_cells(wall, np.ones(wall.size, dtype=bool))
            s.compute_shortest_path()
        _same(a, b)
    assert b._hu.shape[0] > 1024


def test_planner_uses_the_compiled_search_when_available():
    want = DStarLite if dk.SEARCH is None else CompiledDStarLite
    assert type(dstar_lite.dstar_search(np.zeros((4, 4), dtype=bool), 0, 15)) is want
