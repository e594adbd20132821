"""The compiled ray casting (``ray_kernel``) gives the NumPy ranges bit for bit."""

from __future__ import annotations

import numpy as np
import pytest

from wolfnav import _jit
from wolfnav.sensing import lidar, ray_kernel

pytestmark = pytest.mark.skipif(
    not _jit.blas_is_fma_chain(), reason="needs Numba and a BLAS that multiplies with FMA chains"
)

VARIANTS = [
    pytest.param((ray_kernel.segments_inverse_loops, ray_kernel.circles_inverse_loops), id="python")
]
if ray_kernel.SEGMENTS_INVERSE is not None:
    VARIANTS.append(
        pytest.param((ray_kernel.SEGMENTS_INVERSE, ray_kernel.CIRCLES_INVERSE), id="compiled")
    )


def _scene(rng: np.random.Generator, trial: int) -> tuple[np.ndarray, ...]:
    k = int(rng.choice([0, 1, 2, 5, 20, 70]))
    m = int(rng.choice([0, 1, 2, 4]))
    ends = rng.uniform(-10.0, 10.0, (k, 2))
    seg = np.hstack((ends, ends + rng.normal(0.0, 3.0, (k, 2))))
    if trial % 7 == 0 and k:
        seg[0] = [-3.0, 0.0, 3.0, 0.0]  # a wall whose line runs through the origin's row
    circ = np.column_stack((rng.uniform(-10.0, 10.0, (m, 2)), rng.uniform(0.1, 2.0, m)))
    origin = rng.uniform(-2.0, 2.0, 2)
    if trial % 7 == 0:
        origin[1] = 0.0
    return origin, circ, seg


@pytest.mark.parametrize("kernels", VARIANTS)
def test_cast_equals_numpy(monkeypatch, kernels):
    rng = np.random.default_rng(4)
    hits = 0
    for trial in range(150):
        origin, circ, seg = _scene(rng, trial)
        beams = int(rng.choice([1, 2, 37, 120]))
        angles = np.sort(rng.uniform(-np.pi, np.pi, beams))
        max_range = float(rng.choice([3.0, 12.0, 40.0]))
        monkeypatch.setattr(lidar, "SEGMENTS_INVERSE", None)
        monkeypatch.setattr(lidar, "CIRCLES_INVERSE", None)
        want = lidar.cast_rays(origin, angles, max_range, circ, seg)
        monkeypatch.setattr(lidar, "SEGMENTS_INVERSE", kernels[0])
        monkeypatch.setattr(lidar, "CIRCLES_INVERSE", kernels[1])
        got = lidar.cast_rays(origin, angles, max_range, circ, seg)
        assert np.array_equal(got, want)
        hits += int((want < max_range).sum())
    assert hits > 1000


def test_chain_product_equals_matmul():
    rng = np.random.default_rng(8)
    for n, k, m in ((2, 2, 2), (9, 3, 40), (6, 4, 300), (120, 2, 7)):
        a, b = rng.normal(size=(n, k)), rng.normal(size=(k, m))
        out = np.empty((n, m))
        _jit.chain_product_loops(a, b, out)
        assert np.array_equal(out, a @ b)


def test_beyond_the_checked_sizes_numpy_answers(monkeypatch):
    """More circles than MAX_CIRCLES: the kernel declines and NumPy's products are used."""
    rng = np.random.default_rng(9)
    circ = np.column_stack((rng.uniform(-30, 30, (300, 2)), rng.uniform(0.05, 0.3, 300)))
    circ = circ[np.hypot(circ[:, 0], circ[:, 1]) > 1.0]
    rel = np.ascontiguousarray(circ.T)
    kappa = rel[0] ** 2 + rel[1] ** 2 - rel[2] ** 2
    dirs3 = np.vstack((np.cos(np.arange(8.0)), np.sin(np.arange(8.0)), np.ones(8)))
    assert not ray_kernel.circles_inverse_loops(rel, kappa, lidar._CIRC_MAP_T, dirs3, np.empty(8))
    angles = np.linspace(-np.pi, np.pi, 90, endpoint=False)
    got = lidar.cast_rays((0.0, 0.0), angles, 40.0, circ, np.empty((0, 4)))
    monkeypatch.setattr(lidar, "CIRCLES_INVERSE", None)
    assert np.array_equal(got, lidar.cast_rays((0.0, 0.0), angles, 40.0, circ, np.empty((0, 4))))
