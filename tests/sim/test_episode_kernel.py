"""The compiled stuck rule (``episode_kernel``) answers as NumPy's norm does."""

from __future__ import annotations

import numpy as np
import pytest
from kernel_forms import forms

from wolfnav.sim import episode_kernel

KERNELS = forms(episode_kernel.stayed_loops, episode_kernel.STAYED)


def numpy_stayed(traj: np.ndarray, start: int, stop: int, progress: float) -> bool:
    recent = traj[start:stop, :2]
    return bool(np.linalg.norm(recent - recent[0], axis=1).max() < progress)


@pytest.mark.parametrize("kernel", KERNELS)
def test_stayed_kernel_equals_numpy(kernel):
    rng = np.random.default_rng(9)
    answers = set()
    for trial in range(400):
        n = int(rng.integers(2, 60))
        traj = np.cumsum(rng.normal(0, 0.05, (n, 3)), axis=0)
        if trial % 7 == 0:
            traj[rng.integers(n), rng.integers(2)] = np.nan
        start = int(rng.integers(0, n - 1))
        stop = int(rng.integers(start + 1, n + 1))
        recent = traj[start:stop, :2]
        with np.errstate(invalid="ignore"):
            d = np.linalg.norm(recent - recent[0], axis=1)
        # Bounds at, just above and just below the largest distance, and a typical one.
        for progress in (d.max(initial=0.0), np.nextafter(d.max(initial=0.0), 1), 0.2, 0.0):
            want = numpy_stayed(traj, start, stop, progress)
            assert bool(kernel(traj, start, stop, progress)) == want
            answers.add(want)
    assert answers == {True, False}


def test_stayed_without_kernel(monkeypatch):
    traj = np.array([[0.0, 0.0, 0.0], [0.1, 0.0, 0.0], [0.0, 0.3, 0.0]])
    monkeypatch.setattr(episode_kernel, "STAYED", None)
    assert episode_kernel.stayed(traj, 0, 2, 0.2) and not episode_kernel.stayed(traj, 0, 3, 0.2)
