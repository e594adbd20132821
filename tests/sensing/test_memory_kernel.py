"""The compiled scan fold (``memory_kernel``) leaves the memory as the NumPy update does."""

from __future__ import annotations

import copy

import numpy as np
import pytest
from kernel_forms import forms

import wolfnav as wn
from wolfnav.sensing import memory, memory_kernel, tracking
from wolfnav.sensing.lidar import Scan
from wolfnav.sensing.memory import OccupancyMemory

KERNELS = forms(memory_kernel.fold_scan_loops, memory_kernel.FOLD_SCAN)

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
    monkeypatch.setattr(tracking, "TRACK_AND_FOLD", None)  # through update, as without Numba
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


def _random_memory(rng: np.random.Generator, aligned: bool) -> OccupancyMemory:
    mem = OccupancyMemory((0.0, 0.0, 12.0, 9.0), 0.5, 0.6, aligned=aligned, map_cell=0.25)
    occupied = rng.random(mem.evidence.shape) < 0.2
    mem.evidence[occupied] = rng.integers(1, 7, int(occupied.sum()))
    rows, cols = np.mgrid[0 : mem.height, 0 : mem.width]
    mem.points[..., 0] = (cols + rng.random(cols.shape)) * mem.cell
    mem.points[..., 1] = (rows + rng.random(rows.shape)) * mem.cell
    return mem


@pytest.mark.parametrize("kernel", forms(memory_kernel.hit_cells_loops, memory_kernel.HIT_CELLS))
@pytest.mark.parametrize("aligned", [False, True])
def test_hit_cells_kernel_equals_numpy(monkeypatch, kernel, aligned):
    rng = np.random.default_rng(11)
    mem = _random_memory(rng, aligned)
    # Points anywhere (outside the grid too), on lattice lines and on lattice vertices.
    pts = rng.uniform(-1.0, 13.0, (3000, 2))
    pts[:1000] = np.round(pts[:1000] * 4) / 4
    pts[1000:2000, 0] = np.round(pts[1000:2000, 0] * 4) / 4 + rng.choice([0, 1e-7, -1e-9], 1000)
    angles = rng.uniform(-np.pi, np.pi, pts.shape[0])
    angles[::5] = rng.choice([0.0, np.pi / 2, np.pi, -np.pi / 2], angles[::5].shape[0])
    cos, sin = np.cos(angles), np.sin(angles)
    monkeypatch.setattr(memory, "HIT_CELLS", kernel)
    got = mem.hit_cells(pts, cos, sin)
    monkeypatch.setattr(memory, "HIT_CELLS", None)
    want = mem.hit_cells(pts, cos, sin)
    for a, b in zip(got, want, strict=True):
        assert a.dtype == b.dtype and np.array_equal(a, b)
    assert want[2].any() == aligned


def _same_points(monkeypatch, name: str, kernel, gather, args: tuple) -> int:
    """``gather(*args)`` with the memory's kernel ``name`` set to ``kernel`` and with none
    (the NumPy code): the same points bit for bit; returns how many."""
    monkeypatch.setattr(memory, name, kernel)
    got = gather(*args)
    monkeypatch.setattr(memory, name, None)
    want = gather(*args)
    assert got.shape == want.shape and got.tobytes() == want.tobytes()
    return want.shape[0]


NEAR = forms(
    (memory_kernel.near_points_around_loops, memory_kernel.near_points_loops),
    None
    if memory_kernel.NEAR_POINTS_AROUND is None
    else (memory_kernel.NEAR_POINTS_AROUND, memory_kernel.NEAR_POINTS),
)


@pytest.mark.parametrize("kernels", NEAR)
@pytest.mark.parametrize("aligned", [False, True])
def test_near_points_kernel_equals_numpy(monkeypatch, kernels, aligned):
    """The window around the robot (found in the kernel, as ``_window`` finds it, near the
    grid's edges and beyond them too) and the points gathered in it."""
    kernel, inner = kernels
    monkeypatch.setattr(memory_kernel, "_near_points", inner)
    rng = np.random.default_rng(12)
    mem = _random_memory(rng, aligned)
    sizes = []
    for _ in range(60):
        center = rng.uniform(-1.0, 13.0, 2)
        reach = float(rng.uniform(0.3, 4.0))
        extra = center + rng.normal(0.0, 2.0, (int(rng.integers(0, 40)), 2))
        take = rng.random(extra.shape[0]) < 0.7
        d2 = ((extra - center) ** 2).sum(axis=1)
        dense2 = float(rng.choice([np.inf, rng.uniform(0.1, 4.0), *d2[:1]]))
        reach2 = reach * reach
        if d2.size and d2[-1] < reach2 and rng.random() < 0.5:
            reach2 = float(d2[-1])  # a bound met exactly: "at most" keeps the point
        args = (center, reach, reach2, extra, take, dense2)
        sizes.append(
            _same_points(monkeypatch, "NEAR_POINTS_AROUND", kernel, mem.obstacles_near, args)
        )
    assert min(sizes) == 0 and max(sizes) > 20


@pytest.mark.parametrize(
    "kernel", forms(memory_kernel.near_points_scan_loops, memory_kernel.NEAR_POINTS_SCAN)
)
@pytest.mark.parametrize("aligned", [False, True])
def test_near_points_of_a_scan_kernel_equals_numpy(monkeypatch, kernel, aligned):
    """The scan's static hits within a range, picked in the kernel, and the points gathered
    with them: as the mask built by NumPy and :meth:`obstacles_near`. Ranges equal to the
    bound are kept."""
    rng = np.random.default_rng(13)
    mem = _random_memory(rng, aligned)
    sizes = []
    for _ in range(60):
        center = rng.uniform(-1.0, 13.0, 2)
        beams = int(rng.integers(1, 50))
        angles = np.sort(rng.uniform(-np.pi, np.pi, beams))
        ranges = rng.uniform(0.0, 5.0, beams)
        within = float(rng.uniform(0.5, 4.0))
        ranges[rng.random(beams) < 0.2] = within
        hits = rng.random(beams) < 0.8
        ranges[~hits] = 5.0
        scan = Scan(center.copy(), angles, ranges, hits, 5.0)
        static = rng.random(beams) < 0.7
        reach = float(rng.uniform(0.3, 4.0))
        args = (center, reach, reach * reach, scan, static, within)
        sizes.append(
            _same_points(monkeypatch, "NEAR_POINTS_SCAN", kernel, mem.obstacles_near_scan, args)
        )
    assert min(sizes) == 0 and max(sizes) > 20


@pytest.mark.parametrize("kernel", forms(memory_kernel.stamp_loops, memory_kernel.STAMP))
@pytest.mark.parametrize("aligned", [False, True])
def test_stamp_kernel_equals_numpy(monkeypatch, kernel, aligned):
    """Stamping cells in and out (overlapping stamps, cells on the border whose stamps
    spill into the padding) leaves the counts and the newly blocked cells as NumPy does."""
    rng = np.random.default_rng(13)
    twins_ = [_random_memory(np.random.default_rng(1), aligned) for _ in range(2)]
    fresh_total = 0
    for _ in range(40):
        mem_cells = twins_[0].height * twins_[0].width
        flat = np.unique(rng.integers(0, mem_cells, int(rng.integers(1, 12))))
        flat[0] = rng.choice([0, mem_cells - 1, flat[0]])
        sign = int(rng.choice([1, 1, -1]))
        for mem, stamp in zip(twins_, (kernel, None), strict=True):
            monkeypatch.setattr(memory, "STAMP", stamp)
            mem._stamp_cells(np.unique(flat), sign)
        got, want = (mem.take_changes()[0] for mem in twins_)
        assert got.dtype == want.dtype and np.array_equal(got, want)
        assert np.array_equal(twins_[0]._blocked, twins_[1]._blocked)
        fresh_total += want.size
    assert fresh_total > 50
