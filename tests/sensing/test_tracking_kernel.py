"""The compiled tracker update (``tracking_kernel``) classifies as the NumPy one does."""

from __future__ import annotations

import pytest
from kernel_forms import forms

import wolfnav as wn
from wolfnav.sensing import tracking, tracking_kernel
from wolfnav.sensing.tracking import MotionTracker

KERNELS = forms(tracking_kernel.track_loops, tracking_kernel.TRACK)


@pytest.mark.parametrize("kernel", KERNELS)
@pytest.mark.parametrize("name", ["paper-dynamic-obstacles", "paper-map2-narrow", "grid"])
def test_tracker_kernel_equals_numpy(monkeypatch, scenario_named, kernel, name):
    twins: dict[int, MotionTracker] = {}
    update = MotionTracker.update
    compared = []

    def shadowed(self, scan, memory, time):
        twin = twins.setdefault(
            id(self), MotionTracker(self.gap, self.max_speed, self.min_speed, self.smoothing)
        )
        monkeypatch.setattr(tracking, "TRACK", None)
        want = update(twin, scan, memory, time)
        monkeypatch.setattr(tracking, "TRACK", kernel)
        got = update(self, scan, memory, time)
        for field in ("static", "moving_points", "moving_velocities"):
            a, b = getattr(got, field), getattr(want, field)
            assert a.dtype == b.dtype and a.shape == b.shape and a.tobytes() == b.tobytes()
        for attr in ("_centroids", "_velocities", "_moving"):
            assert getattr(self, attr).tobytes() == getattr(twin, attr).tobytes()
        compared.append(want.moving_points.shape[0])
        return got

    monkeypatch.setattr(MotionTracker, "update", shadowed)
    monkeypatch.setattr(tracking, "TRACK_AND_FOLD", None)  # through update, as without Numba
    scenario = scenario_named(name)
    wn.simulate(scenario, planner="mgwo", seed=1, max_steps=250, oracle=False)
    assert len(compared) > 100
    if name == "paper-dynamic-obstacles":
        assert sum(compared) > 0  # moving obstacles were tracked and compared
