"""Tracking and folding a scan in one compiled call (``sense_kernel``) leaves the tracker and
the memory as the tracker's update and the memory's update do, one after the other."""

from __future__ import annotations

import copy

import numpy as np
import pytest
from kernel_forms import forms

import wolfnav as wn
from wolfnav.sensing import Lidar, sense_kernel, tracking
from wolfnav.sensing.memory import OccupancyMemory
from wolfnav.sensing.tracking import MotionTracker

KERNELS = forms(sense_kernel.track_and_fold_loops, sense_kernel.TRACK_AND_FOLD)
MEMORY = ("evidence", "seen_free", "appeared", "points", "_blocked", "newly_freed", "stamps")
TRACKS = ("_centroids", "_velocities", "_moving", "_time")


def _same(a: object, b: object) -> bool:
    if isinstance(a, np.ndarray):
        return a.dtype == b.dtype and a.shape == b.shape and a.tobytes() == b.tobytes()
    return a == b


@pytest.mark.parametrize("kernel", KERNELS)
@pytest.mark.parametrize(
    ("name", "planner"),
    [
        ("paper-dynamic-obstacles", "mgwo"),
        ("paper-map4-trap", "mgwo"),
        ("grid", "mgwo"),
        ("paper-dynamic-target", "dwa"),
        ("paper-map1-free", "apf"),  # open space: many scans without a hit
    ],
)
def test_track_and_fold_equals_update_then_fold(monkeypatch, scenario_named, kernel, name, planner):
    fused = MotionTracker.update_and_fold
    counts = {"moving": 0, "blocked": 0, "freed": 0, "no hits": 0}

    def shadowed(self, scan, memory, time):
        tracker, twin = copy.deepcopy(self), copy.deepcopy(memory)
        want = tracker.update(scan, twin, time)
        twin.update(scan, want.static)
        monkeypatch.setattr(tracking, "TRACK_AND_FOLD", kernel)
        got = fused(self, scan, memory, time)
        for field in ("static", "moving_points", "moving_velocities"):
            assert _same(getattr(got, field), getattr(want, field)), field
        for attr in TRACKS:
            assert _same(getattr(self, attr), getattr(tracker, attr)), attr
        for attr in MEMORY:
            assert _same(getattr(memory, attr), getattr(twin, attr)), attr
        assert len(memory.newly_blocked) == len(twin.newly_blocked)
        for a, b in zip(memory.newly_blocked, twin.newly_blocked, strict=True):
            assert _same(a, b)
        for a, b in zip(memory.scan_hit_cells(scan), twin.scan_hit_cells(scan), strict=True):
            assert _same(a, b)
        counts["moving"] += want.moving_points.shape[0]
        counts["no hits"] += not scan.hits.any()
        counts["blocked"] += sum(c.size for c in twin.newly_blocked)
        counts["freed"] += twin.newly_freed
        return got

    monkeypatch.setattr(MotionTracker, "update_and_fold", shadowed)
    wn.simulate(scenario_named(name), planner=planner, seed=2, max_steps=200, oracle=False)
    if name == "paper-map1-free":
        assert counts["no hits"] > 20
    else:
        assert counts["blocked"] > 0
    if name.startswith("paper-dynamic"):
        assert counts["moving"] > 0 and counts["freed"] > 0  # tracked, and cells cleared


@pytest.mark.parametrize("kernel", KERNELS)
def test_a_scan_without_hits_forgets_the_tracks(monkeypatch, kernel):
    """No hits: the tracker forgets its tracks and the memory folds the free beams, as the
    two updates do."""
    memory = OccupancyMemory((0.0, 0.0, 10.0, 10.0), 0.5, 0.3)
    lidar = Lidar(3.0, 2 * np.pi, 36)
    wall = np.array([[6.0, 4.0, 6.0, 6.0]])
    tracker = MotionTracker()
    monkeypatch.setattr(tracking, "TRACK_AND_FOLD", kernel)
    tracker.update_and_fold(lidar.scan((5.0, 5.0, 0.0), np.empty((0, 3)), wall), memory, 0.0)
    assert tracker._centroids.shape[0] > 0  # a track to forget
    twin, twin_memory = copy.deepcopy(tracker), copy.deepcopy(memory)
    scan = lidar.scan((2.0, 2.0, 0.0), np.empty((0, 3)), np.empty((0, 4)))
    tracked = tracker.update_and_fold(scan, memory, 0.1)
    want = twin.update(scan, twin_memory, 0.1)
    twin_memory.update(scan, want.static)
    assert not tracked.static.any() and tracked.moving_points.shape == (0, 2)
    for attr in TRACKS:
        assert _same(getattr(tracker, attr), getattr(twin, attr)), attr
    for attr in MEMORY:
        assert _same(getattr(memory, attr), getattr(twin_memory, attr)), attr


def test_a_subclass_that_overrides_update_has_it_called(scenario_named):
    """The fused call is for the classes' own updates: an override is honoured."""
    calls = []

    class Counting(MotionTracker):
        def update(self, scan, memory, time):
            calls.append(time)
            return super().update(scan, memory, time)

    memory = OccupancyMemory((0.0, 0.0, 10.0, 10.0), 0.5, 0.3)
    scan = Lidar(3.0, 2 * np.pi, 36).scan((5.0, 5.0, 0.0), np.empty((0, 3)), np.empty((0, 4)))
    Counting().update_and_fold(scan, memory, 0.5)
    assert calls == [0.5] and memory.seen_free.sum() > 20
