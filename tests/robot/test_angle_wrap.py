"""The compiled angle wrap against ``math.remainder``."""

from __future__ import annotations

import math

import numpy as np

from wolfnav.robot.angle_kernel import wrap_loops, wrap_one
from wolfnav.robot.kinematics import wrap_angle


def _reference(x: float) -> float:
    """``x`` minus the nearest multiple of 2π, with −π moved to π."""
    r = math.remainder(x, 2 * math.pi)
    return math.pi if r <= -math.pi else r


def test_wrap_matches_remainder():
    rng = np.random.default_rng(4)
    angles = np.concatenate([rng.uniform(-40, 40, 2000), rng.normal(0, 1e4, 200)])
    angles = np.concatenate([angles, [0.0, -0.0, math.pi, 2 * math.pi, 3 * math.pi, 5e-324]])
    out = np.empty_like(angles)
    wrap_loops(angles, out)
    want = np.array([_reference(a) for a in angles])
    # Near ±π the two may pick different ends; elsewhere they agree to rounding.
    gap = np.abs(np.abs(out) - math.pi)
    np.testing.assert_allclose(out[gap > 1e-9], want[gap > 1e-9], atol=1e-12 * 1e4)
    assert ((out > -math.pi) & (out <= math.pi)).all()
    assert all(wrap_one(a) == o for a, o in zip(angles[:50], out[:50], strict=True))


def test_wrap_is_exact_and_idempotent():
    a = np.linspace(-3.0, 3.0, 101)
    assert wrap_angle(a).tobytes() == a.tobytes()
    once = wrap_angle(np.linspace(-50, 50, 1001))
    assert wrap_angle(once).tobytes() == once.tobytes()
    assert wrap_angle(-math.pi) == math.pi and wrap_angle(math.pi) == math.pi


def test_non_finite_angles_give_nan_and_shapes_are_kept():
    out = wrap_angle(np.array([[math.inf, -math.inf], [math.nan, 7.0]]))
    assert out.shape == (2, 2) and np.isnan(out[0]).all() and np.isnan(out[1, 0])
    assert math.isclose(out[1, 1], 7.0 - 2 * math.pi)
    assert math.isnan(wrap_angle(math.inf)) and isinstance(wrap_angle(1), float)
