"""Generated world families: ``generate(family, seed, **options)`` builds one scenario of a
family (``clutter``, ``forest``, ``traps``, ``offices``, ``mazes``, ``barn``) from a seed,
with its start and goal far apart and, unless asked to be unreachable, connected for the
robot's diameter. ``docs/generated-worlds.md`` describes the families, their options and
the record ``wolfnav generate`` writes.

Every draw comes from ``numpy.random.default_rng(seed)``: one seed, one world. The world
layer cannot call the oracle (it is a planner); the generators check connectivity on a
conservative raster of the configuration space (:mod:`.raster`) and ``wolfnav generate``
records the oracle's verdict beside each file.
"""

from __future__ import annotations

import math
import time
from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from wolfnav.errors import ParameterError, ScenarioError
from wolfnav.world.generate.barn import barn
from wolfnav.world.generate.build import Layout, block, distance, pick_far_pair
from wolfnav.world.generate.metrics import METRICS, difficulty
from wolfnav.world.generate.raster import rasterize
from wolfnav.world.generate.rooms import mazes, offices
from wolfnav.world.generate.scatter import clutter, forest
from wolfnav.world.generate.traps import TRAP_KINDS, traps
from wolfnav.world.specs import GoalSpec, RobotSpec, Scenario, SensorSpec, SimSpec
from wolfnav.world.validation import suggestion
from wolfnav.world.world import World

__all__ = ["FAMILIES", "METRICS", "OPTIONS", "GeneratedWorld", "family_options", "generate"]

Builder = Callable[[np.random.Generator, float, float, dict[str, Any]], Layout]


@dataclass(frozen=True)
class Option:
    """One option of a family: its default, type, allowed range and meaning."""

    default: Any
    lo: float | None = None
    hi: float | None = None
    help: str = ""
    choices: tuple[str, ...] = ()

    def check(self, name: str, value: Any) -> Any:
        """The value, converted to the default's type, or a ``ParameterError``."""
        if self.choices:
            if value not in self.choices:
                raise ParameterError(
                    f"{name}: expected one of {', '.join(self.choices)}, got {value!r}"
                    f"{suggestion(str(value), self.choices)}"
                )
            return value
        kind = type(self.default)
        try:
            if isinstance(value, bool) or (kind is int and float(value) != int(float(value))):
                raise ValueError
            converted = kind(float(value)) if kind is int else kind(value)
        except (TypeError, ValueError):
            raise ParameterError(
                f"{name}: expected {'an integer' if kind is int else 'a number'}, got {value!r}"
            ) from None
        if not math.isfinite(converted) or (
            (self.lo is not None and converted < self.lo)
            or (self.hi is not None and converted > self.hi)
        ):
            raise ParameterError(
                f"{name}: expected a value in [{self.lo}, {self.hi}], got {value!r}"
            )
        return converted


COMMON: dict[str, Option] = {
    "radius": Option(0.5, 0.05, 5.0, "robot radius (m); gaps and doors scale with its diameter"),
    "size": Option(50.0, 10.0, 200.0, "side of the square world (m)"),
    "far": Option(0.6, 0.1, 1.0, "least start-goal distance, as a share of the world's side"),
    "dispersion_radius": Option(2.0, 0.1, 20.0, "radius of the dispersion metric (m)"),
}

OPTIONS: dict[str, dict[str, Option]] = {
    "clutter": {
        "count": Option(45, 1, 400, "obstacles to place"),
        "clusters": Option(3, 1, 50, "at most this many clusters"),
        "gap_min": Option(0.3, 0.05, 10.0, "least gap between obstacles (robot diameters)"),
        "gap_max": Option(3.0, 0.1, 20.0, "greatest gap to an obstacle's neighbour (diameters)"),
        "size_min": Option(1.0, 0.1, 20.0, "least obstacle side (m)"),
        "size_max": Option(5.0, 0.1, 40.0, "greatest obstacle side (m)"),
    },
    "forest": {
        "density": Option(0.03, 0.001, 0.3, "trees per square metre"),
        "r_min": Option(0.15, 0.02, 5.0, "least trunk radius (m)"),
        "r_max": Option(1.0, 0.02, 10.0, "greatest trunk radius (m)"),
        "gap_min": Option(0.3, 0.0, 10.0, "least gap between trunks (robot diameters)"),
    },
    "traps": {
        "kind": Option("any", help="trap kind", choices=("any", *TRAP_KINDS)),
        "thickness": Option(0.4, 0.05, 3.0, "wall thickness (m)"),
    },
    "offices": {
        "room_min": Option(6.0, 2.0, 50.0, "least room side (m)"),
        "room_max": Option(14.0, 3.0, 100.0, "rooms larger than this are split (m)"),
        "narrow_share": Option(0.35, 0.0, 1.0, "share of doors narrower than the robot"),
        "extra_doors": Option(0.3, 0.0, 1.0, "chance of a door in a wall the tree needs not"),
        "thickness": Option(0.2, 0.05, 2.0, "wall thickness (m)"),
    },
    "mazes": {
        "width_min": Option(1.6, 1.05, 20.0, "least corridor pitch (robot diameters)"),
        "width_max": Option(4.0, 1.1, 40.0, "greatest corridor pitch (robot diameters)"),
        "loops": Option(0.1, 0.0, 1.0, "share of inner walls removed after the perfect maze"),
        "narrow_share": Option(0.15, 0.0, 1.0, "share of openings narrowed below the robot"),
        "thickness": Option(0.2, 0.05, 2.0, "wall thickness (m)"),
    },
    "barn": {
        "cells": Option(75, 10, 400, "cellular-automaton grid side (cells)"),
        "cell": Option(0.4, 0.05, 5.0, "cell side (m); with the defaults a 30 m obstacle field"),
        "fill_min": Option(0.15, 0.0, 0.9, "least initial fill share"),
        "fill_max": Option(0.45, 0.0, 0.9, "greatest initial fill share"),
        "smooth_min": Option(2, 0, 20, "least smoothing iterations"),
        "smooth_max": Option(4, 0, 20, "greatest smoothing iterations"),
        "margin": Option(4.0, 1.0, 50.0, "free strip before and after the field (m)"),
    },
}

BUILDERS: dict[str, Builder] = {
    "clutter": clutter,
    "forest": forest,
    "traps": traps,
    "offices": offices,
    "mazes": mazes,
    "barn": barn,
}
FAMILIES = tuple(BUILDERS)
_ATTEMPTS = 25


def family_options(family: str) -> dict[str, Option]:
    """The options ``family`` takes (its own and the common ones)."""
    return {**COMMON, **OPTIONS[_family(family)]}


def _family(family: str) -> str:
    if family not in BUILDERS:
        raise ParameterError(
            f"unknown world family {family!r}; expected one of {', '.join(FAMILIES)}"
            f"{suggestion(str(family), FAMILIES)}"
        )
    return family


def _options(family: str, given: dict[str, Any]) -> dict[str, Any]:
    allowed = family_options(family)
    out = {name: opt.default for name, opt in allowed.items()}
    for name, value in given.items():
        if name not in allowed:
            hint = suggestion(name, allowed) or f"; expected one of {', '.join(allowed)}"
            raise ParameterError(f"{family}: unknown option {name!r}{hint}")
        out[name] = allowed[name].check(name, value)
    for lo, hi in (("gap_min", "gap_max"), ("size_min", "size_max"), ("r_min", "r_max"),
                   ("room_min", "room_max"), ("width_min", "width_max"),
                   ("fill_min", "fill_max"), ("smooth_min", "smooth_max")):  # fmt: skip
        if lo in out and hi in out and out[lo] > out[hi]:
            raise ParameterError(f"{family}: {lo} {out[lo]} is greater than {hi} {out[hi]}")
    return out


@dataclass(frozen=True, eq=False)
class GeneratedWorld:
    """One generated world: the scenario, how it was made and its difficulty metrics.

    ``reachable`` is the intent of the construction (False: a blocker cuts every path;
    ``blocker`` says which); the oracle's verdict is recorded by ``wolfnav generate``.
    ``metrics`` are BARN's (:mod:`.metrics`), measured on the world before any blocker, plus
    ``raster_length`` (the raster path's length, m) and ``straight`` (start-goal distance).
    ``attempts`` counts the family's draws until one had a connected start and goal (the
    rejected ones are BARN's regeneration: a bias towards more open worlds, reported).
    """

    scenario: Scenario
    family: str
    seed: int
    reachable: bool
    blocker: str
    metrics: dict[str, float]
    options: dict[str, Any] = field(default_factory=dict)
    seconds: float = 0.0
    attempts: int = 1


def generate(
    family: str, seed: int, *, unreachable: bool = False, **options: Any
) -> GeneratedWorld:
    """Build one world of ``family`` from ``seed`` (see :data:`OPTIONS` and ``COMMON`` for
    ``options``); with ``unreachable`` a blocker walls the goal in or cuts the world in two.

    Raises ``ParameterError`` for an unknown family or option or a bad value, and
    ``ScenarioError`` if no valid world was found in 25 attempts of the family's draws.
    """
    began = time.perf_counter()
    family = _family(family)
    if isinstance(seed, bool) or not isinstance(seed, int | np.integer) or seed < 0:
        raise ParameterError(f"seed: expected a non-negative integer, got {seed!r}")
    opts = _options(family, options)
    rng = np.random.default_rng(int(seed))
    radius, size = float(opts["radius"]), float(opts["size"])
    attempts = 0
    for _ in range(_ATTEMPTS):
        attempts += 1
        layout = BUILDERS[family](rng, radius, size, opts)
        raster = rasterize(layout.shapes, layout.bounds, radius)
        if layout.start is None or layout.goal is None:
            side = min(layout.bounds[2] - layout.bounds[0], layout.bounds[3] - layout.bounds[1])
            pair = pick_far_pair(raster, rng, opts["far"] * side)
            if pair is None:
                continue
            start, goal = pair
        else:
            start, goal = layout.start, layout.goal
            if not raster.connected(start, goal):
                continue
        break
    else:
        raise ScenarioError(
            f"{family}: no connected start and goal in {_ATTEMPTS} worlds of seed {seed}; "
            "the options leave too little free space"
        )
    path = raster.path(start, goal)
    metrics = difficulty(raster, path, opts["dispersion_radius"])
    length = float(np.hypot(*np.diff(path, axis=0).T).sum())
    metrics["raster_length"] = length
    metrics["straight"] = distance(start, goal)
    shapes = list(layout.shapes)
    blocker = ""
    if unreachable:
        walls, blocker = block(layout.bounds, start, goal, radius, rng)
        shapes.extend(walls)
    heading = float(rng.uniform(-math.pi, math.pi))
    # Time for five times the raster path at full speed, at least the default 300 s.
    duration = max(300.0, 5.0 * length / 1.0)
    tags = [f"family {family}", f"seed {seed}", layout.note]
    if blocker:
        tags.append(f"unreachable by construction: {blocker}")
    scenario = Scenario(
        name=f"{family}-{seed:05d}",
        world=World(layout.bounds, shapes),
        robot=RobotSpec(start, heading=round(heading, 3), radius=radius),
        sensor=SensorSpec(),
        goal=GoalSpec(goal),
        sim=SimSpec(max_steps=math.ceil(duration / 0.1)),
        description="Generated world (wolfnav generate): " + "; ".join(t for t in tags if t) + ".",
    )
    return GeneratedWorld(
        scenario, family, int(seed), not unreachable, blocker, metrics, opts,
        time.perf_counter() - began,
        attempts,
    )  # fmt: skip
