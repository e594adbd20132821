"""The compiled angle wrap (``angle_kernel``) gives NumPy's wrap bit for bit."""

from __future__ import annotations

import math

import numpy as np
import pytest
from kernel_forms import forms

from wolfnav.robot import angle_kernel, kinematics

KERNELS = forms(angle_kernel.wrap_loops, angle_kernel.WRAP)


def numpy_wrap(a: np.ndarray) -> np.ndarray:
    with np.errstate(invalid="ignore"):
        out = np.fmod(a, 2 * math.pi)
    np.subtract(out, 2 * math.pi, out=out, where=out > math.pi)
    np.add(out, 2 * math.pi, out=out, where=out <= -math.pi)
    return out


@pytest.mark.parametrize("kernel", KERNELS)
def test_wrap_kernel_equals_numpy(kernel):
    rng = np.random.default_rng(4)
    two_pi = 2 * math.pi
    special = [0.0, -0.0, math.pi, -math.pi, two_pi, -two_pi, 3 * math.pi, -3 * math.pi]
    special += [np.nextafter(math.pi, 4), np.nextafter(-math.pi, -4), 1e300, -1e300, 5e-324]
    special += [math.inf, -math.inf, math.nan]
    a = np.concatenate([special, rng.uniform(-40, 40, 2000), rng.normal(0, 1e6, 200)])
    for offset, shift in ((0.0, False), (-0.0, True), (0.0, True), (2.5, True), (-7.0, True)):
        out = np.empty_like(a)
        kernel(a, offset, shift, out)
        with np.errstate(invalid="ignore"):
            want = numpy_wrap(a + offset if shift else a)
        assert np.array_equal(np.isnan(out), np.isnan(want))
        ok = ~np.isnan(want)
        assert out[ok].tobytes() == want[ok].tobytes()
        assert ((out[ok] > -math.pi) & (out[ok] <= math.pi)).all()


def test_wrap_angle_uses_the_kernel_on_vectors_only(monkeypatch):
    a = np.array([[4.0, -4.0], [7.0, 0.5]])
    assert np.array_equal(kinematics.wrap_angle(a), numpy_wrap(a))
    monkeypatch.setattr(kinematics, "WRAP", None)
    v = np.linspace(-20, 20, 101)
    assert kinematics.wrap_angle(v).tobytes() == numpy_wrap(v).tobytes()
    assert kinematics.wrap_shifted(v, -0.0).tobytes() == numpy_wrap(v + -0.0).tobytes()
