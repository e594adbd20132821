"""The former home of ``World``, the specs and the loader, kept for the imports of other
packages until they import from :mod:`wolfnav.world` (or :mod:`~wolfnav.world.world`,
:mod:`~wolfnav.world.specs`, :mod:`~wolfnav.world.parse`, :mod:`~wolfnav.world.load`)."""

from __future__ import annotations

from wolfnav.world.load import load_scenario
from wolfnav.world.specs import MAX_STEPS, Scenario
from wolfnav.world.world import World

__all__ = ["MAX_STEPS", "Scenario", "World", "load_scenario"]
