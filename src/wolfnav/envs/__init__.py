"""wolfnav.envs: the Gymnasium environment ``wolfnav/Navigate-v0`` and a planner policy.

Importing this package registers the id, so after ``import wolfnav.envs``::

    env = gymnasium.make("wolfnav/Navigate-v0", scenario="paper-map3-local-minima")

and without it ``gymnasium.make("wolfnav.envs:wolfnav/Navigate-v0", ...)`` imports it
first (Gymnasium 1.x loads no plugins from entry points). Gymnasium is an optional
dependency: ``pip install 'wolfnav[gym]'``. See ``docs/envs.md``.
"""

from __future__ import annotations

from wolfnav.errors import DependencyError

try:
    import gymnasium
except ImportError:
    raise DependencyError("wolfnav.envs needs Gymnasium: pip install 'wolfnav[gym]'") from None

from wolfnav.envs.navigate import DEFAULT_SCENARIO, TERMINAL, NavigateEnv, Reward
from wolfnav.envs.policy import PlannerPolicy

ENV_ID = "wolfnav/Navigate-v0"

if ENV_ID not in gymnasium.registry:
    gymnasium.register(id=ENV_ID, entry_point="wolfnav.envs.navigate:NavigateEnv")

__all__ = ["DEFAULT_SCENARIO", "ENV_ID", "TERMINAL", "NavigateEnv", "PlannerPolicy", "Reward"]
