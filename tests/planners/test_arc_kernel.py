"""The compiled curved rollouts (``arc_kernel``) give ``arc_clearance``'s NumPy answer."""

from __future__ import annotations

import numpy as np
import pytest
from kernel_forms import forms

import wolfnav as wn
from wolfnav.planners import arc_kernel, dwa

LOOPS = (arc_kernel.arc_candidates_loops, arc_kernel.arc_near_loops, arc_kernel.arc_entry_loops)
KERNELS = [pytest.param(LOOPS, id="python")]
if arc_kernel.ARC_NEAR is not None:
    COMPILED = (arc_kernel.ARC_CANDIDATES, arc_kernel.ARC_NEAR, arc_kernel.ARC_ENTRY)
    KERNELS.append(pytest.param(COMPILED, id="compiled"))


def use(monkeypatch, kernels) -> None:
    for name, fn in zip(("ARC_CANDIDATES", "ARC_NEAR", "ARC_ENTRY"), kernels, strict=True):
        monkeypatch.setattr(dwa, name, fn)


def assert_same(monkeypatch, kernels, *args) -> tuple[np.ndarray, np.ndarray]:
    monkeypatch.setattr(dwa, "ARC_NEAR", None)
    want = dwa.arc_clearance(*args)
    use(monkeypatch, kernels)
    got = dwa.arc_clearance(*args)
    for a, b in zip(got, want, strict=True):
        assert a.tobytes() == b.tobytes()
    return want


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
        want = assert_same(monkeypatch, kernels, pose, v, w, 0.1, steps, points, need)
        contacts += int(np.isfinite(want[1]).sum())
    assert contacts > 100  # first contacts were found, not only misses


@pytest.mark.parametrize("kernels", KERNELS)
def test_skipped_entries_change_nothing_on_hard_cases(monkeypatch, kernels):
    """Nearly straight arcs (radius 1e8 m), turns on the spot (radius 0), points tied in
    distance, on the arc and exactly on the ``need`` boundary: the entries the kernel skips
    never change a closest approach or a first contact."""
    rng = np.random.default_rng(5)
    pose = np.array([0.3, -0.2, 0.7])
    v = np.repeat([0.0, 0.3, 1.0], 5)
    w = np.tile([-2.0, -1.0, 2e-9, 1e-8, 1.5], 3)
    ring = np.stack([np.cos(np.linspace(0, 6, 40)), np.sin(np.linspace(0, 6, 40))], 1)
    for scale in (0.01, 0.6, 2.0, 5.0):
        points = np.concatenate([pose[:2] + scale * ring, pose[:2] + rng.normal(0, scale, (30, 2))])
        for need in (0.05, 0.5, scale):
            assert_same(monkeypatch, kernels, pose, v, w, 0.1, 30, points, need)


def test_candidates_are_a_fraction_on_a_built_in_map(monkeypatch):
    """The point of the skipping: most (pair, point) entries are left out."""
    kept, total = [], []
    original = dwa.ARC_CANDIDATES or arc_kernel.arc_candidates_loops

    def counting(points, cx, *rest):
        k = original(points, cx, *rest)
        kept.append(k)
        total.append(points.shape[0] * cx.shape[0])
        return k

    use(monkeypatch, (counting, *(COMPILED if arc_kernel.ARC_NEAR else LOOPS)[1:]))
    wn.simulate("paper-map4-trap", "dwa", seed=0, max_steps=300, oracle=False)
    assert sum(total) > 10_000 and sum(kept) < 0.5 * sum(total), (sum(kept), sum(total))


@pytest.mark.parametrize(
    ("a", "b"), [(7.5, 2.0), (-7.5, 2.0), (7.5, -2.0), (-0.0, 6.28), (4.0, 2.0), (-4.0, 2.0)]
)
def test_remainder_is_numpys(a, b):
    got = arc_kernel._remainder(a, b)
    want = np.remainder(a, b)
    assert got == want and np.signbit(got) == np.signbit(want)


WINDOWS = forms(arc_kernel.window_loops, arc_kernel.WINDOW, python_id="python")


@pytest.mark.parametrize("kernel", WINDOWS)
def test_window_is_linspace_meshgrid(kernel):
    rng = np.random.default_rng(8)
    bounds = [(0.0, 0.0), (-0.5, 1.0), (1e-310, 3e-310), (0.0, 5e-324), (-1.0, -1.0), (2.0, -3.0)]
    bounds += [tuple(rng.normal(0, 3, 2)) for _ in range(50)]
    for (v_lo, v_hi), (w_lo, w_hi) in zip(bounds, bounds[::-1], strict=True):
        for nv, nw in ((2, 2), (11, 21), (3, 7)):
            v, w = np.empty(nv * nw), np.empty(nv * nw)
            kernel(v_lo, v_hi, nv, w_lo, w_hi, nw, v, w)
            gv, gw = np.meshgrid(np.linspace(v_lo, v_hi, nv), np.linspace(w_lo, w_hi, nw))
            assert v.tobytes() == gv.ravel().tobytes() and w.tobytes() == gw.ravel().tobytes()


@pytest.mark.parametrize("kernels", KERNELS)
def test_non_finite_points_give_numpys_nan(monkeypatch, kernels):
    """A NaN or infinite point is never skipped: the closest approach is NaN, as NumPy's."""
    pose = np.array([0.0, 0.0, 0.3])
    v, w = np.array([0.5, 0.5, 0.0]), np.array([1.0, -1.0, 2.0])
    for bad in (np.nan, np.inf):
        points = np.array([[1.0, 1.0], [bad, 0.5]])
        with np.errstate(invalid="ignore"):
            want = assert_same(monkeypatch, kernels, pose, v, w, 0.1, 30, points, 0.3)
        assert np.isnan(want[0]).all()
