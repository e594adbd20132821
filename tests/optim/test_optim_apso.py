"""APSO's evolutionary-state estimation (Zhan et al. 2009) and the WDO/PSO specifics."""

from __future__ import annotations

import math

import numpy as np
import pytest

from wolfnav.optim.apso import (
    CONVERGENCE,
    EXPLOITATION,
    EXPLORATION,
    JUMPING_OUT,
    apso_inertia,
    classify_state,
    evolutionary_factor,
    state_memberships,
)


@pytest.mark.parametrize(
    ("f", "mu"),
    [
        (0.0, (0, 0, 1, 0)),
        (0.1, (0, 0, 1, 0)),
        (0.25, (0, 0.5, 0.25, 0)),
        (0.35, (0, 1, 0, 0)),
        (0.5, (0.5, 0.5, 0, 0)),
        (0.65, (1, 0, 0, 0)),
        (0.75, (0.5, 0, 0, 0.25)),
        (0.85, (0, 0, 0, 0.75)),
        (1.0, (0, 0, 0, 1)),
    ],
)
def test_membership_functions(f: float, mu: tuple[float, ...]) -> None:
    assert np.allclose(state_memberships(f), mu, atol=1e-12)


def test_every_factor_belongs_to_some_state() -> None:
    for f in np.linspace(0, 1, 1001):
        mu = state_memberships(float(f))
        assert 1 <= sum(m > 0 for m in mu) <= 2
        assert all(0 <= m <= 1 for m in mu)


def test_classification_single_state_and_overlaps() -> None:
    assert classify_state(0.05, EXPLORATION) == CONVERGENCE
    assert classify_state(0.35, CONVERGENCE) == EXPLOITATION
    assert classify_state(0.65, JUMPING_OUT) == EXPLORATION
    assert classify_state(0.95, CONVERGENCE) == JUMPING_OUT
    # Overlap S1/S2 at 0.45 (mu1 = 0.25, mu2 = 0.75): the previous state is kept if it
    # is a candidate, otherwise the larger membership wins.
    assert classify_state(0.45, EXPLORATION) == EXPLORATION
    assert classify_state(0.45, EXPLOITATION) == EXPLOITATION
    assert classify_state(0.45, CONVERGENCE) == EXPLOITATION
    assert classify_state(0.55, JUMPING_OUT) == EXPLORATION
    assert classify_state(0.75, JUMPING_OUT) == JUMPING_OUT
    assert classify_state(0.75, EXPLOITATION) == EXPLORATION


def test_inertia_range() -> None:
    assert apso_inertia(0.0) == pytest.approx(0.4)
    assert apso_inertia(1.0) == pytest.approx(1 / (1 + 1.5 * math.exp(-2.6)))
    assert 0.89 < apso_inertia(1.0) < 0.9


def test_evolutionary_factor() -> None:
    X = np.array([[0.0], [1.0], [2.0], [10.0]])
    # mean distances: 13/3, 11/3, 11/3, 27/3 -> d_min 11/3, d_max 9
    assert evolutionary_factor(X, 3) == pytest.approx(1.0)
    assert evolutionary_factor(X, 1) == pytest.approx(0.0)
    assert evolutionary_factor(X, 0) == pytest.approx((13 / 3 - 11 / 3) / (9 - 11 / 3))
    assert evolutionary_factor(np.zeros((3, 2)), 0) == 0.0
