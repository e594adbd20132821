"""The top-level package: lazy entry points and subpackages, and a clear miss."""

from __future__ import annotations

import pytest

import wolfnav as wn


def test_entry_points_and_subpackages_are_attributes():
    assert callable(wn.simulate) and callable(wn.load_scenario)
    assert "mgwo" in wn.planners.available()
    assert "gwo" in wn.optim.available()
    assert wn.world.load_scenario is wn.load_scenario


def test_an_unknown_attribute_is_an_attribute_error():
    with pytest.raises(AttributeError, match="has no attribute 'nope'"):
        wn.nope  # noqa: B018


def test_dir_lists_the_public_names_only():
    names = dir(wn)
    assert {"simulate", "load_scenario", "planners", "WolfnavError"} <= set(names)
    assert not {"importlib", "annotations", "Any"} & set(names)
