"""The compiled scan arithmetic (``scan_kernel``) gives the NumPy code's values bit for bit."""

from __future__ import annotations

import math

import numpy as np
import pytest
from kernel_forms import forms

from wolfnav.sensing import Lidar, Scan, lidar, scan_kernel


@pytest.mark.parametrize("kernel", forms(scan_kernel.ranges_loops, scan_kernel.RANGES))
def test_ranges_equal_numpy(kernel):
    rng = np.random.default_rng(3)
    inv = np.concatenate(
        [rng.normal(0, 1, 500), [0.0, -0.0, np.inf, -np.inf, np.nan, 1 / 6, 1e-300, -1e-300]]
    )
    floor = math.nextafter(1 / 6.0, 0.0)
    with np.errstate(divide="ignore", invalid="ignore"):
        want = np.minimum(np.divide(1.0, np.maximum(inv, floor)), 6.0)
    got = inv.copy()
    hits = np.empty(inv.shape[0], dtype=bool)
    kernel(got, floor, 6.0, hits)
    assert np.array_equal(np.isnan(got), np.isnan(want))
    ok = ~np.isnan(want)
    assert got[ok].tobytes() == want[ok].tobytes()
    assert np.array_equal(hits, want < 6.0)


@pytest.mark.parametrize("kernel", forms(scan_kernel.hit_points_loops, scan_kernel.HIT_POINTS))
def test_hit_points_equal_numpy(monkeypatch, kernel):
    scan = Lidar(6.0, 2 * math.pi, 120).scan(
        [0.3, -0.2, 1.0], [[2.0, 0.5, 0.7]], [[-3.0, -3.0, -3.0, 3.0], [1.0, -4.0, 4.0, -1.0]]
    )
    monkeypatch.setattr(lidar, "HIT_POINTS", None)
    want = Scan(scan.origin, scan.angles, scan.ranges, scan.hits, scan.max_range).points()
    monkeypatch.setattr(lidar, "HIT_POINTS", kernel)
    got = Scan(scan.origin, scan.angles, scan.ranges, scan.hits, scan.max_range).points()
    assert 0 < got.shape[0] < 120 and got.tobytes() == want.tobytes()
    assert not got.flags.writeable


@pytest.mark.parametrize(
    ("circles", "segments"),
    [
        ([[0.0, 0.0, 1.0]], []),  # inside a circle: in contact, every range 0
        ([], [[-1.0, 0.0, 1.0, 0.0]]),  # on a segment: in contact
        ([], []),  # nothing in play: every beam misses
        ([[9.0, 9.0, 0.5]], [[20.0, 20.0, 21.0, 21.0]]),  # all out of range
    ],
)
def test_hits_are_the_ranges_below_the_range_on_every_path(circles, segments):
    scan = Lidar(6.0, 2 * math.pi, 36).read(
        np.array([0.0, 0.0, 0.4]),
        np.array(circles).reshape(-1, 3),
        np.array(segments).reshape(-1, 4),
    )
    assert np.array_equal(scan.hits, scan.ranges < 6.0)
