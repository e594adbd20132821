"""The compiled scan fold (``memory_kernel``) leaves the memory as the NumPy update does."""

from __future__ import annotations

import copy

import numpy as np
import pytest

import wolfnav as wn
from wolfnav.sensing import memory, memory_kernel
from wolfnav.sensing.lidar import Scan
from wolfnav.sensing.memory import OccupancyMemory

KERNELS = [pytest.param(memory_kernel.fold_scan_loops, id="python-loops")]
if memory_kernel.FOLD_SCAN is not None:
    KERNELS.append(pytest.param(memory_kernel.FOLD_SCAN, id="compiled"))

STATE = ("evidence", "seen_free", "appeared", "points", "_blocked", "newly_freed", "stamps")


@pytest.mark.parametrize("kernel", KERNELS)
@pytest.mark.parametrize("name", ["paper-dynamic-obstacles", "paper-map4-trap", "grid"])
def test_fold_kernel_equals_numpy(monkeypatch, scenario_named, kernel, name):
    twins: dict[int, OccupancyMemory] = {}
    update = OccupancyMemory.update
    changes = []

    def shadowed(self, scan, keep=None):
        twin = twins.get(id(self))
        if twin is None:
            twin = twins[id(self)] = copy.deepcopy(self)
        monkeypatch.setattr(memory, "FOLD_SCAN", None)
        update(twin, scan, keep)
        monkeypatch.setattr(memory, "FOLD_SCAN", kernel)
        update(self, scan, keep)
        for attr in STATE:
            a, b = getattr(self, attr), getattr(twin, attr)
            assert np.array_equal(a, b) and np.asarray(a).tobytes() == np.asarray(b).tobytes()
        got, want = self.take_changes(), twin.take_changes()
        assert got[0].tobytes() == want[0].tobytes() and got[1] == want[1]
        changes.append(got[0].size + got[1])
        # Hand the changes back: the planner reads them from the real memory.
        self.newly_blocked, self.newly_freed = [got[0]], got[1]

    monkeypatch.setattr(OccupancyMemory, "update", shadowed)
    scenario = scenario_named(name)
    wn.simulate(scenario, planner="mgwo", seed=2, max_steps=200, oracle=False)
    assert len(changes) > 100 and sum(changes) > 0


@pytest.mark.parametrize("kernel", KERNELS)
@pytest.mark.parametrize(
    ("cell", "value", "ranges"),
    [((5, 7), 125, [2.0]), ((5, 6), -128, [3.0]), ((5, 6), 6, [3.0]), ((5, 7), 0, [2.0])],
)
def test_fold_kernel_int8_evidence_as_numpy(monkeypatch, kernel, cell, value, ranges):
    """Evidence outside 0..6 (never made by update, set here by hand) wraps in int8 as in
    NumPy; a hit adds to it and a crossing beam takes from it."""
    states = []
    for k in (None, kernel):
        mem = OccupancyMemory((0.0, 0.0, 10.0, 10.0), 1.0, 0.0)
        mem.evidence[cell] = value
        mem.points[cell] = (cell[1] + 0.5, cell[0] + 0.5)
        scan = Scan(np.array([5.5, 5.5]), np.array([0.0]), np.array(ranges), np.array([True]), 5.0)
        monkeypatch.setattr(memory, "FOLD_SCAN", k)
        mem.update(scan)
        states.append(
            [getattr(mem, a).tobytes() for a in STATE[:5]] + [mem.take_changes()[0].tolist()]
        )
    assert states[0] == states[1]
