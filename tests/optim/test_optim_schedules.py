"""Control-parameter schedules (eqs 11, 15) and adaptive leader weights (eqs 17-22)."""

from __future__ import annotations

import math

import numpy as np
import pytest

from wolfnav.optim import control_parameter_cosine, control_parameter_linear, leader_weights
from wolfnav.optim.gwo import schedule

T = 100


@pytest.mark.parametrize(
    ("t", "expected"), [(0, 2.0), (T / 4, 1.5), (T / 2, 1.0), (3 * T / 4, 0.5), (T, 0.0)]
)
def test_linear_control_parameter(t: float, expected: float) -> None:
    assert control_parameter_linear(t, T) == pytest.approx(expected, abs=1e-15)


@pytest.mark.parametrize(
    ("t", "expected"),
    [
        (0, 2.0),  # 1 - cos(pi)
        (T / 4, 1.0 - math.cos(0.75**2 * math.pi)),  # 1 + sin(pi/16) = 1.19509...
        (T / 2, 1.0 - math.cos(0.25 * math.pi)),  # 1 - sqrt(2)/2
        (T, 0.0),  # 1 - cos(0)
    ],
)
def test_cosine_control_parameter(t: float, expected: float) -> None:
    assert control_parameter_cosine(t, T) == pytest.approx(expected, abs=1e-15)


def test_cosine_closed_form_values() -> None:
    assert control_parameter_cosine(T / 4, T) == pytest.approx(
        1.0 + math.sin(math.pi / 16), abs=1e-15
    )
    assert control_parameter_cosine(T / 2, T) == pytest.approx(1.0 - math.sqrt(2) / 2, abs=1e-15)


def test_cosine_exponent_k_changes_shape() -> None:
    # k = 1: 1 - cos((1 - t/T) pi); at t = T/2 that is exactly 1.
    assert control_parameter_cosine(T / 2, T, k=1.0) == pytest.approx(1.0, abs=1e-15)
    assert control_parameter_cosine(T / 2, T, k=3.0) < control_parameter_cosine(T / 2, T, k=2.0)


def test_schedules_vectorised_match_scalar() -> None:
    t = np.arange(T + 1, dtype=float)
    lin = control_parameter_linear(t, T)
    cos = control_parameter_cosine(t, T)
    assert np.allclose(lin, [control_parameter_linear(float(s), T) for s in t], atol=1e-15)
    assert np.allclose(cos, [control_parameter_cosine(float(s), T) for s in t], atol=1e-15)
    assert np.all(np.diff(lin) < 0) and np.all(np.diff(cos) < 0)
    # With k = 2 the cosine schedule is above the linear one only for t/T < 0.119 and
    # well below it afterwards (a = 1 already at t/T = 1 - sqrt(1/2) = 0.293).
    assert np.all(cos[1:12] > lin[1:12]) and np.all(cos[12:T] < lin[12:T])
    assert control_parameter_cosine(T * (1 - math.sqrt(0.5)), T) == pytest.approx(1.0)


def _closed_form_weights(t: float) -> tuple[float, float, float]:
    theta = 2.0 / math.pi * math.acos(1.0 / 3.0) * math.atan(t)
    phi = 0.5 * math.atan(t)
    wa = math.cos(theta)
    wb = 0.5 * math.sin(theta) * math.cos(phi)
    return wa, wb, 1.0 - wa - wb


@pytest.mark.parametrize("t", [0, 1, 2, 3, 5, 10, 25, 100, 1000])
def test_leader_weights_closed_form_sum_and_order(t: int) -> None:
    w = leader_weights(t)
    assert w.shape == (3,)
    assert np.allclose(w, _closed_form_weights(t), atol=1e-15)
    assert w.sum() == pytest.approx(1.0, abs=1e-15)
    assert w[0] >= w[1] >= w[2]


def test_leader_weights_endpoints() -> None:
    assert np.allclose(leader_weights(0), [1.0, 0.0, 0.0], atol=1e-15)
    assert np.allclose(leader_weights(1e12), [1 / 3, 1 / 3, 1 / 3], atol=1e-9)
    # With 0.33 instead of 1/3 (the paper's rounding) the limit would not be equal weights.
    # At t = 1 w_delta is negative: a documented property of eqs (18)-(22), not a bug.
    assert leader_weights(1)[2] == pytest.approx(-0.0831976, abs=1e-6)


def test_leader_weights_vectorised() -> None:
    t = np.arange(0, 500, dtype=float)
    W = leader_weights(t)
    assert W.shape == (500, 3)
    assert np.allclose(W.sum(axis=1), 1.0, atol=1e-15)
    assert np.all(W[:, 0] >= W[:, 1]) and np.all(W[:, 1] >= W[:, 2])
    assert np.all(np.diff(W[:, 0]) < 0)  # alpha's weight only falls


@pytest.mark.parametrize(
    ("control", "adaptive", "k"),
    [("linear", False, 2.0), ("cosine", False, 2.0), ("linear", True, 2.0), ("cosine", True, 3.0)],
)
def test_run_schedule_is_the_closed_forms_from_t_zero(control, adaptive, k) -> None:
    """Update t = 0 .. T-1 uses a(t, T) of eq (11) or (15) and w(t) of eqs (17)-(22)."""
    T = 10
    S = schedule(control, adaptive, k, T)
    assert S.shape == (T, 4)
    for t in range(T):
        if control == "linear":
            a = 2.0 - 2.0 * t / T
        else:
            a = 1.0 - math.cos((1.0 - t / T) ** k * math.pi)
        if adaptive:
            theta = 2.0 / math.pi * math.acos(1.0 / 3.0) * math.atan(t)
            wa = math.cos(theta)
            wb = 0.5 * math.sin(theta) * math.cos(0.5 * math.atan(t))
            w = (wa, wb, 1.0 - wa - wb)
        else:
            w = (1 / 3, 1 / 3, 1 / 3)
        assert S[t] == pytest.approx((a, *w), abs=1e-14)
