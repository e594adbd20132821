"""The compiled curved rollouts (``arc_kernel``) give ``arc_clearance``'s NumPy answer."""

from __future__ import annotations

import numpy as np
import pytest

from wolfnav.planners import arc_kernel, dwa

KERNELS = [pytest.param((arc_kernel.arc_near_loops, arc_kernel.arc_entry_loops), id="python")]
if arc_kernel.ARC_NEAR is not None:
    KERNELS.append(pytest.param((arc_kernel.ARC_NEAR, arc_kernel.ARC_ENTRY), id="compiled"))


@pytest.mark.parametrize("kernels", KERNELS)
def test_arc_clearance_equals_numpy(monkeypatch, kernels):
    rng = np.random.default_rng(11)
    contacts = 0
    for trial in range(120):
        pose = np.array([*rng.uniform(-5, 5, 2), rng.uniform(-np.pi, np.pi)])
        v, w = np.meshgrid(np.linspace(-0.5, 1.0, 7), np.linspace(-2.0, 2.0, 9))
        v, w = v.ravel(), w.ravel()
        if trial % 4 == 0:
            w[::5] = 0.0  # straight pairs beside the curved ones
        k = int(rng.integers(1, 60))
        points = pose[:2] + rng.normal(0.0, 1.5 if trial % 2 else 0.4, (k, 2))
        need = float(rng.uniform(0.05, 0.6))
        steps = int(rng.integers(1, 40))
        monkeypatch.setattr(dwa, "ARC_NEAR", None)
        want = dwa.arc_clearance(pose, v, w, 0.1, steps, points, need)
        monkeypatch.setattr(dwa, "ARC_NEAR", kernels[0])
        monkeypatch.setattr(dwa, "ARC_ENTRY", kernels[1])
        got = dwa.arc_clearance(pose, v, w, 0.1, steps, points, need)
        for a, b in zip(got, want, strict=True):
            assert np.array_equal(a, b)
        contacts += int(np.isfinite(want[1]).sum())
    assert contacts > 100  # first contacts were found, not only misses


@pytest.mark.parametrize(
    ("a", "b"), [(7.5, 2.0), (-7.5, 2.0), (7.5, -2.0), (-0.0, 6.28), (4.0, 2.0), (-4.0, 2.0)]
)
def test_remainder_is_numpys(a, b):
    got = arc_kernel._remainder(a, b)
    want = np.remainder(a, b)
    assert got == want and np.signbit(got) == np.signbit(want)
