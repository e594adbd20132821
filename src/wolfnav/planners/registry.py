"""Planner names: ``wolfnav.planners.make(name, **params)`` and ``available()``.

Besides the names of ``available()``, ``library:CLASS`` (``mealpy:OriginalWOA``,
``niapy:GreyWolfOptimizer``, ``nevergrad:CMA``) is the swarm planner driven by that
library's optimizer (:mod:`wolfnav.optim.external`), resolved when it is made.
"""

from __future__ import annotations

import difflib
import inspect
from collections.abc import Callable
from typing import Any

from wolfnav import optim
from wolfnav.errors import ParameterError
from wolfnav.planners.apf import APFPlanner
from wolfnav.planners.base import Planner
from wolfnav.planners.dstar_lite import DStarLitePlanner
from wolfnav.planners.dwa import DWAPlanner
from wolfnav.planners.swarm import SwarmPlanner
from wolfnav.planners.tangent_bug import TangentBugPlanner

SWARM_OPTIMIZERS = ("mgwo", "gwo", "mgwo-a", "mgwo-w", "pso", "apso", "wdo")


def _swarm(optimizer: str, **fixed: Any) -> Callable[..., Planner]:
    def build(**params: Any) -> Planner:
        return SwarmPlanner(optimizer, **{**fixed, **params})

    sig = inspect.signature(SwarmPlanner)
    build.__signature__ = sig.replace(  # type: ignore[attr-defined]
        parameters=[p for n, p in sig.parameters.items() if n != "optimizer"]
    )
    return build


_FACTORIES: dict[str, Callable[..., Planner]] = {name: _swarm(name) for name in SWARM_OPTIMIZERS}
_FACTORIES["mgwo-euclid"] = _swarm("mgwo", goal_metric="euclidean")
_FACTORIES["apf"] = APFPlanner
_FACTORIES["dwa"] = DWAPlanner
_FACTORIES["tangent-bug"] = TangentBugPlanner
_FACTORIES["dstar-lite"] = DStarLitePlanner

DESCRIPTIONS = {
    "mgwo": "swarm planner, MGWO (eq 15 + eqs 16-22), geodesic goal term: the paper's method",
    "gwo": "swarm planner, classic GWO (Mirjalili 2014)",
    "mgwo-a": "swarm planner, GWO with the cosine control parameter only (eq 15)",
    "mgwo-w": "swarm planner, GWO with the adaptive weights only (eqs 16-22)",
    "pso": "swarm planner, PSO with inertia 0.9 -> 0.4",
    "apso": "swarm planner, adaptive PSO (Zhan et al. 2009), the paper's rival",
    "wdo": "swarm planner, wind driven optimization (stands in for fuzzy-WDO)",
    "mgwo-euclid": "swarm planner, MGWO with the euclidean goal term of eq (3): the paper as "
    "written",
    "apf": "baseline, artificial potential field over the sensed points (Khatib 1986)",
    "dwa": "baseline, dynamic window approach (Fox, Burgard & Thrun 1997), PythonRobotics weights",
    "tangent-bug": "baseline, TangentBug with the range sensor (Kamon, Rimon & Rivlin 1998)",
    "dstar-lite": "baseline, D* Lite on the memory grid, free-space assumption (Koenig & "
    "Likhachev 2002)",
}


def _parameters(factory: Any) -> set[str] | None:
    """The keyword parameters a planner factory takes (None when it takes any)."""
    try:
        sig = inspect.signature(factory)
    except (TypeError, ValueError):
        return None
    kinds = (inspect.Parameter.KEYWORD_ONLY, inspect.Parameter.POSITIONAL_OR_KEYWORD)
    if any(p.kind is inspect.Parameter.VAR_KEYWORD for p in sig.parameters.values()):
        return None
    return {n for n, p in sig.parameters.items() if p.kind in kinds}


EXTERNAL = f"the swarm planner with {optim.PATTERN}"


def available() -> tuple[str, ...]:
    """Names accepted by :func:`make` (and any ``library:CLASS``, see :data:`EXTERNAL`)."""
    return tuple(_FACTORIES)


def check_name(name: str) -> str:
    """``name`` if :func:`make` accepts it; a ``library:CLASS`` name is looked up in its
    library (which must be installed). Otherwise a ``ParameterError`` with close matches."""
    if optim.is_external(name):
        optim.make(name)
    elif name not in _FACTORIES:
        _unknown(name)
    return name


def _unknown(name: str) -> None:
    hint = difflib.get_close_matches(str(name).lower(), _FACTORIES, n=1)
    suggestion = f" (did you mean {hint[0]!r}?)" if hint else ""
    raise ParameterError(
        f"unknown planner {name!r}{suggestion}; valid planners: {', '.join(_FACTORIES)}, or "
        f"{optim.PATTERN}"
    )


def make(name: str, **params: Any) -> Planner:
    """A new planner by name; keyword ``params`` go to its constructor."""
    factory = _FACTORIES.get(name)
    if factory is None and optim.is_external(name):
        factory = _swarm(name)
    if factory is None:
        _unknown(name)
    accepted = _parameters(factory)
    unknown = [key for key in params if accepted is not None and key not in accepted]
    if unknown:
        hint = difflib.get_close_matches(unknown[0], accepted or (), n=1)
        suggestion = f"; did you mean {hint[0]!r}?" if hint else ""
        raise ParameterError(
            f"planner {name!r} has no parameter {unknown[0]!r}{suggestion}; its parameters: "
            f"{', '.join(sorted(accepted or ()))}"
        )
    try:
        planner = factory(**params)
    except TypeError as exc:
        raise ParameterError(f"planner {name!r}: {exc}") from None
    planner.name = name
    return planner
