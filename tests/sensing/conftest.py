"""Shared fixtures of the sensing tests."""

from __future__ import annotations

from collections.abc import Callable

import pytest

import wolfnav as wn

# A small MovingAI map: an aligned memory, hits on cell faces and vertices, void hits.
GRID_MAP = "\n".join(
    [
        "type octile",
        "height 20",
        "width 20",
        "map",
        *["." * 20] * 3,
        *["...@@@@......@@@...."] * 4,
        *["." * 20] * 4,
        *["......@@@@@@@@......"] * 3,
        *["." * 20] * 6,
    ]
)


@pytest.fixture
def scenario_named(tmp_path) -> Callable[[str], wn.Scenario]:
    """``scenario_named(name)``: a built-in scenario, or ``"grid"`` for the small map above."""

    def load(name: str) -> wn.Scenario:
        if name != "grid":
            return wn.load_scenario(name)
        (tmp_path / "g.map").write_text(GRID_MAP + "\n")
        return wn.load_scenario(tmp_path / "g.map", start=(1, 1), goal=(18, 18))

    return load
