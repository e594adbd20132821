"""The compiled move clearance (``clearance_kernel``) equals the NumPy distances' minimum."""

from __future__ import annotations

import numpy as np
import pytest
from kernel_forms import forms

from wolfnav.planners import clearance_kernel, sensed

KERNELS = forms(clearance_kernel.segment_min_loops, clearance_kernel.SEGMENT_MIN)


@pytest.mark.parametrize("kernel", KERNELS)
def test_segment_min_equals_numpy(monkeypatch, kernel):
    rng = np.random.default_rng(3)
    for _ in range(200):
        a = rng.uniform(-5, 5, 2)
        n = int(rng.integers(1, 5))
        ends = a + rng.normal(0, 1, (n, 2))
        ends[0] = a if rng.random() < 0.2 else ends[0]  # a zero-length move
        q = rng.uniform(-6, 6, (int(rng.integers(1, 80)), 2))
        monkeypatch.setattr(sensed, "SEGMENT_MIN", None)
        want = sensed.segment_min_distances(a, ends, q)
        monkeypatch.setattr(sensed, "SEGMENT_MIN", kernel)
        got = sensed.segment_min_distances(a, ends, q)
        assert got.tobytes() == want.tobytes()
        # One move at a time takes NumPy's one-row path: the same bits again.
        for i in range(n):
            one = sensed.segment_distances(a, ends[i : i + 1], q).min()
            assert got[i].tobytes() == one.tobytes()


def test_no_points_is_an_error_either_way(monkeypatch):
    for kernel in (None, clearance_kernel.SEGMENT_MIN):
        monkeypatch.setattr(sensed, "SEGMENT_MIN", kernel)
        with pytest.raises(ValueError):
            sensed.segment_min_distances(np.zeros(2), np.ones((1, 2)), np.empty((0, 2)))
