"""The compiled tracker update (``tracking_kernel``) classifies as the NumPy one does."""

from __future__ import annotations

import pytest

import wolfnav as wn
from wolfnav.sensing import tracking, tracking_kernel
from wolfnav.sensing.tracking import MotionTracker

KERNELS = [pytest.param(tracking_kernel.track_loops, id="python-loops")]
if tracking_kernel.TRACK is not None:
    KERNELS.append(pytest.param(tracking_kernel.TRACK, id="compiled"))


GRID_MAP = "\n".join(
    [
        "type octile",
        "height 20",
        "width 20",
        "map",
        *["." * 20] * 3,
        *["...@@@@......@@@...."] * 4,
        *["." * 20] * 4,
        *["......@@@@@@@@......"] * 3,
        *["." * 20] * 6,
    ]
)


@pytest.mark.parametrize("kernel", KERNELS)
@pytest.mark.parametrize("name", ["paper-dynamic-obstacles", "paper-map2-narrow", "grid"])
def test_tracker_kernel_equals_numpy(monkeypatch, tmp_path, kernel, name):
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
    if name == "grid":  # an aligned memory: hits on cell faces and vertices
        (tmp_path / "g.map").write_text(GRID_MAP + "\n")
        scenario = wn.load_scenario(tmp_path / "g.map", start=(1, 1), goal=(18, 18))
    else:
        scenario = wn.load_scenario(name)
    wn.simulate(scenario, planner="mgwo", seed=1, max_steps=250, oracle=False)
    assert len(compared) > 100
    if name == "paper-dynamic-obstacles":
        assert sum(compared) > 0  # moving obstacles were tracked and compared
