"""Tests of the unicycle kinematics (paper eqs (1)-(2)) and angle wrapping."""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from wolfnav.errors import ParameterError
from wolfnav.robot import Unicycle, wrap_angle

ROBOT = Unicycle(radius=0.5, max_speed=1.0, max_turn_rate=2.0)


# --- wrap_angle ------------------------------------------------------------------------


def test_wrap_angle_values():
    assert wrap_angle(0.0) == 0.0
    assert wrap_angle(math.pi) == math.pi
    assert wrap_angle(-math.pi) == math.pi
    assert abs(wrap_angle(3 * math.pi)) == pytest.approx(math.pi)
    assert math.isnan(wrap_angle(math.inf)) and math.isnan(wrap_angle(math.nan))
    assert wrap_angle(1.5 * math.pi) == pytest.approx(-0.5 * math.pi)
    assert wrap_angle(-1.5 * math.pi) == pytest.approx(0.5 * math.pi)
    assert isinstance(wrap_angle(1.0), float)


def test_wrap_angle_is_vectorised():
    a = np.array([[0.0, 7.0], [-7.0, 100.0]])
    out = wrap_angle(a)
    assert isinstance(out, np.ndarray) and out.shape == (2, 2)
    np.testing.assert_allclose(np.cos(out), np.cos(a), atol=1e-12)
    np.testing.assert_allclose(np.sin(out), np.sin(a), atol=1e-12)


def test_wrap_angle_edge_just_above_pi():
    # np.mod may round 2π·k − tiny up to 2π; the result must still be in (−π, π].
    for a in (math.pi + 1e-17, math.pi * (1 + 2e-16), -math.pi, 3 * math.pi, -3 * math.pi):
        w = wrap_angle(a)
        assert -math.pi < w <= math.pi


@settings(max_examples=300, deadline=None)
@given(st.floats(-1e6, 1e6, allow_nan=False))
def test_wrap_angle_property(a):
    w = wrap_angle(a)
    assert -math.pi < w <= math.pi
    assert math.cos(w) == pytest.approx(math.cos(a), abs=1e-9)
    assert math.sin(w) == pytest.approx(math.sin(a), abs=1e-9)
    if -math.pi < a <= math.pi:
        assert w == a  # in range: unchanged, bit for bit
    assert wrap_angle(w) == w


# --- Unicycle --------------------------------------------------------------------------


@pytest.mark.parametrize(
    "args",
    [
        (0.0, 1.0, 1.0),
        (-0.5, 1.0, 1.0),
        (math.inf, 1.0, 1.0),
        (0.5, 0.0, 1.0),
        (0.5, math.inf, 1.0),
        (0.5, math.nan, 1.0),
        (0.5, 1.0, 0.0),
        (0.5, 1.0, -1.0),
        (0.5, 1.0, math.nan),
        (0.5, "fast", 1.0),
    ],
)
def test_unicycle_validation(args):
    with pytest.raises(ParameterError):
        Unicycle(*args)


def test_unicycle_fields_are_floats_and_frozen():
    r = Unicycle(1, 2, math.inf)
    assert (r.radius, r.max_speed, r.max_turn_rate) == (1.0, 2.0, math.inf)
    assert isinstance(r.radius, float)
    with pytest.raises(dataclasses.FrozenInstanceError):
        r.radius = 2.0  # type: ignore[misc]


def test_straight_line():
    pose = np.array([1.0, 2.0, 0.3])
    new = ROBOT.step(pose, 0.8, 0.0, 0.5)
    np.testing.assert_allclose(new, [1.0 + 0.4 * math.cos(0.3), 2.0 + 0.4 * math.sin(0.3), 0.3])
    assert pose.tolist() == [1.0, 2.0, 0.3]  # input untouched
    p = np.array([0.0, 0.0, math.pi / 2])
    for _ in range(10):
        p = ROBOT.step(p, 1.0, 0.0, 0.1)
    np.testing.assert_allclose(p, [0.0, 1.0, math.pi / 2], atol=1e-12)


def test_pure_rotation():
    new = ROBOT.step([3.0, -1.0, 0.0], 0.0, 1.5, 1.0)
    assert new[:2].tolist() == [3.0, -1.0]
    assert new[2] == pytest.approx(1.5)


def test_heading_turns_before_the_move():
    # Eqs (1)-(2) move along the heading chosen for the step, i.e. the new one.
    new = ROBOT.step([0.0, 0.0, 0.0], 1.0, 2.0, math.pi / 4)
    np.testing.assert_allclose(new, [0.0, math.pi / 4, math.pi / 2], atol=1e-12)


def test_speed_and_turn_rate_are_clipped():
    new = ROBOT.step([0.0, 0.0, 0.0], 5.0, 0.0, 1.0)
    np.testing.assert_allclose(new, [1.0, 0.0, 0.0])
    new = ROBOT.step([0.0, 0.0, 0.0], 0.0, -9.0, 0.5)
    assert new[2] == pytest.approx(-1.0)
    new = ROBOT.step([0.0, 0.0, 0.0], 0.0, 9.0, 0.5)
    assert new[2] == pytest.approx(1.0)


def test_negative_speed_backs_off():
    new = ROBOT.step([0.0, 0.0, 0.0], -0.5, 0.0, 1.0)
    np.testing.assert_allclose(new, [-0.5, 0.0, 0.0])
    new = ROBOT.step([0.0, 0.0, math.pi / 2], -3.0, 0.0, 1.0)
    np.testing.assert_allclose(new, [0.0, -1.0, math.pi / 2], atol=1e-12)


def test_heading_is_wrapped():
    new = ROBOT.step([0.0, 0.0, 3.0], 0.0, 2.0, 0.5)
    assert new[2] == pytest.approx(4.0 - 2 * math.pi)
    new = ROBOT.step([0.0, 0.0, -3.0], 0.0, -2.0, 0.5)
    assert new[2] == pytest.approx(2 * math.pi - 4.0)
    new = ROBOT.step([0.0, 0.0, 50.0], 0.0, 0.0, 0.1)
    assert -math.pi < new[2] <= math.pi


@pytest.mark.parametrize(
    "call",
    [
        lambda: ROBOT.step([0.0, 0.0], 1.0, 0.0, 0.1),
        lambda: ROBOT.step([0.0, math.nan, 0.0], 1.0, 0.0, 0.1),
        lambda: ROBOT.step([0.0, 0.0, 0.0], math.nan, 0.0, 0.1),
        lambda: ROBOT.step([0.0, 0.0, 0.0], 1.0, math.inf, 0.1),
        lambda: ROBOT.step([0.0, 0.0, 0.0], 1.0, 0.0, 0.0),
        lambda: ROBOT.step([0.0, 0.0, 0.0], 1.0, 0.0, -0.1),
        lambda: ROBOT.predict([0.0, 0.0, 0.0], [[0.0]], 1.0, 0.1),
        lambda: ROBOT.predict([0.0, 0.0, 0.0], [0.0, math.nan], 1.0, 0.1),
        lambda: ROBOT.predict([0.0, 0.0, 0.0], [0.0, 1.0], [1.0, 1.0, 1.0], 0.1),
        lambda: ROBOT.predict([0.0, 0.0, 0.0], [0.0, 1.0], 1.0, 0.0),
        lambda: ROBOT.turn_rate_toward(0.0, 1.0, 0.0),
    ],
)
def test_bad_arguments_raise(call):
    with pytest.raises(ParameterError):
        call()


def test_turn_rate_toward_takes_the_short_way_and_clips():
    assert ROBOT.turn_rate_toward(0.0, 0.1, 0.1) == pytest.approx(1.0)
    assert ROBOT.turn_rate_toward(3.0, -3.0, 1.0) == pytest.approx(2 * math.pi - 6.0)
    assert ROBOT.turn_rate_toward(0.0, 3.0, 0.1) == 2.0
    rates = ROBOT.turn_rate_toward(0.0, np.array([-3.0, 0.05, 3.0]), 0.1)
    np.testing.assert_allclose(rates, [-2.0, 0.5, 2.0])


def test_predict_reaches_commanded_heading_within_limits():
    pose = np.array([1.0, 1.0, 0.0])
    headings = np.array([0.0, 0.1, -0.15])
    out = ROBOT.predict(pose, headings, 0.5, 0.1)
    assert out.shape == (3, 2)
    want = pose[:2] + 0.05 * np.column_stack((np.cos(headings), np.sin(headings)))
    np.testing.assert_allclose(out, want, atol=1e-15)
    # A heading beyond max_turn_rate·dt is only reached up to the limit.
    far = ROBOT.predict(pose, np.array([math.pi / 2]), 0.5, 0.1)
    np.testing.assert_allclose(far[0], pose[:2] + 0.05 * np.array([math.cos(0.2), math.sin(0.2)]))


def test_predict_speed_per_candidate_and_clipping():
    out = ROBOT.predict([0.0, 0.0, 0.0], [0.0, 0.0, 0.0], np.array([0.5, 3.0, -3.0]), 1.0)
    np.testing.assert_allclose(out, [[0.5, 0.0], [1.0, 0.0], [-1.0, 0.0]])


@settings(max_examples=200, deadline=None)
@given(
    x=st.floats(-50, 50),
    y=st.floats(-50, 50),
    theta=st.floats(-math.pi, math.pi),
    headings=st.lists(st.floats(-10, 10), min_size=1, max_size=8),
    speed=st.floats(-2.0, 2.0),
    dt=st.floats(0.01, 2.0),
)
def test_predict_is_step_for_each_candidate(x, y, theta, headings, speed, dt):
    pose = np.array([x, y, theta])
    out = ROBOT.predict(pose, np.array(headings), speed, dt)
    for phi, got in zip(headings, out, strict=True):
        rate = ROBOT.turn_rate_toward(theta, phi, dt)
        want = ROBOT.step(pose, speed, rate, dt)
        np.testing.assert_allclose(got, want[:2], rtol=0, atol=1e-12)


def test_advance_is_step_without_the_checks():
    body = Unicycle(0.5, 1.0, 2.0)
    rng = np.random.default_rng(3)
    for _ in range(200):
        pose = np.array([*rng.normal(0, 10, 2), rng.uniform(-4, 4)])
        speed, rate = rng.uniform(-3, 3), rng.uniform(-5, 5)
        assert (
            body.advance(pose, speed, rate, 0.1).tobytes()
            == body.step(pose, speed, rate, 0.1).tobytes()
        )
