"""Episodes for the viz tests: real ``simulate`` runs on the built-in scenarios."""

from __future__ import annotations

import pytest

from wolfnav.sim import EpisodeResult, simulate


@pytest.fixture(scope="session")
def map3() -> EpisodeResult:
    """The paper's local-minima cup, the paper's planner: a long, recorded episode."""
    return simulate("paper-map3-local-minima", planner="mgwo", seed=0, record_scans=True)


@pytest.fixture(scope="session")
def dynamic() -> EpisodeResult:
    """Two moving obstacles (paper Fig. 11)."""
    return simulate("paper-dynamic-obstacles", planner="mgwo", seed=0, record_scans=True)


@pytest.fixture(scope="session")
def dynamic_apso() -> EpisodeResult:
    """The same scenario with the paper's rival planner."""
    return simulate("paper-dynamic-obstacles", planner="apso", seed=1, record_scans=True)


@pytest.fixture(scope="session")
def moving_target() -> EpisodeResult:
    """A target moving around a loop (paper Fig. 12)."""
    return simulate("paper-dynamic-target", planner="mgwo", seed=0, record_scans=True)


@pytest.fixture(scope="session")
def short_run() -> EpisodeResult:
    """A few steps without scans and without the oracle."""
    return simulate("paper-map2-narrow", planner="mgwo", seed=0, max_steps=15, oracle=False)


@pytest.fixture(scope="session")
def maze() -> EpisodeResult:
    """The paper's serpentine maze (Fig. 10): a wide map, whose three-panel grid once had
    its figure title over the middle panel's."""
    return simulate("paper-map5-maze", planner="mgwo", seed=0)
