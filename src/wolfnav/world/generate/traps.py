"""The ``traps`` family: the shapes that hold a reactive planner in a local minimum. Each
is built in a frame where the start lies towards -x and the goal towards +x, then turned
by a drawn angle about the world's centre:

* ``cup``: a U open towards the start, the goal behind its bottom;
* ``nested-cups``: a smaller cup inside a larger one, both open towards the start;
* ``bug-trap``: the start inside a chamber whose only way out is a funnel on the side away
  from the goal, its lips pointing inwards;
* ``comb``: a wall between start and goal with teeth towards the start (dead-end slots);
* ``spiral``: the goal at the heart of a square spiral, the start outside.
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np

from wolfnav.world.generate.build import DIGITS, Layout, segment_wall
from wolfnav.world.geometry import Shape

__all__ = ["TRAP_KINDS", "traps"]

TRAP_KINDS = ("cup", "nested-cups", "bug-trap", "comb", "spiral")
Segment = tuple[tuple[float, float], tuple[float, float]]


def _cup(x_open: float, x_bottom: float, half_width: float) -> list[Segment]:
    """A U from its open end at ``x_open`` to its bottom at ``x_bottom``."""
    w = half_width
    return [
        ((x_open, -w), (x_bottom, -w)),
        ((x_bottom, -w), (x_bottom, w)),
        ((x_bottom, w), (x_open, w)),
    ]


def _cup_world(rng: np.random.Generator, d: float, s: float) -> tuple[list[Segment], float, float]:
    half = rng.uniform(0.12, 0.22) * s
    depth = rng.uniform(0.6, 1.2) * half
    x_bottom = depth / 2
    return (
        _cup(-depth / 2, x_bottom, half),
        -depth / 2 - rng.uniform(3, 8),
        x_bottom + rng.uniform(2, 5),
    )


def _nested(rng: np.random.Generator, d: float, s: float) -> tuple[list[Segment], float, float]:
    half = rng.uniform(0.16, 0.24) * s
    depth = rng.uniform(0.8, 1.3) * half
    x_bottom = depth / 2
    inner_half = rng.uniform(0.35, 0.55) * half
    inner_bottom = x_bottom - rng.uniform(2.0, 4.0) * max(d, 1.0)
    inner_open = inner_bottom - rng.uniform(0.5, 0.8) * depth
    walls = _cup(-depth / 2, x_bottom, half) + _cup(inner_open, inner_bottom, inner_half)
    return walls, -depth / 2 - rng.uniform(3, 8), x_bottom + rng.uniform(2, 5)


def _bug_trap(rng: np.random.Generator, d: float, s: float) -> tuple[list[Segment], float, float]:
    a = rng.uniform(0.08, 0.14) * s
    neck = rng.uniform(1.5, 3.0) * d
    mouth = neck / 2 + rng.uniform(1.0, 2.5)
    lip = rng.uniform(0.25, 0.45) * a
    walls: list[Segment] = [
        ((-a, -a), (a, -a)),
        ((a, -a), (a, a)),
        ((a, a), (-a, a)),
        ((-a, a), (-a, mouth)),
        ((-a, -mouth), (-a, -a)),
        ((-a, mouth), (-a + lip, neck / 2)),
        ((-a, -mouth), (-a + lip, -neck / 2)),
    ]
    return walls, rng.uniform(0.0, 0.5) * a, a + rng.uniform(4, 10)


def _comb(rng: np.random.Generator, d: float, s: float) -> tuple[list[Segment], float, float]:
    half = rng.uniform(0.2, 0.32) * s
    tooth = rng.uniform(3.0, 8.0)
    pitch = rng.uniform(1.5, 4.0) * d
    walls: list[Segment] = [((0.0, -half), (0.0, half))]
    y = -half
    while y <= half + 1e-9:
        walls.append(((0.0, y), (-tooth, y)))
        y += pitch
    return walls, -tooth - rng.uniform(3, 8), rng.uniform(2, 6)


def _spiral(
    rng: np.random.Generator, d: float, s: float, t: float
) -> tuple[list[Segment], float, float]:
    pitch = rng.uniform(1.6, 3.5) * d + t
    turns = int(rng.integers(2, 5))
    while (turns + 1) * pitch > 0.3 * s and turns > 1:
        turns -= 1
    p = np.zeros(2)
    heading = np.array([1.0, 0.0])
    walls: list[Segment] = []
    for i in range(4 * turns):
        q = p + heading * pitch * (i // 2 + 1)
        walls.append(((float(p[0]), float(p[1])), (float(q[0]), float(q[1]))))
        p = q
        heading = np.array([-heading[1], heading[0]])
    extent = (turns + 1) * pitch
    return walls, -extent - rng.uniform(3, 6), 0.0


def traps(rng: np.random.Generator, radius: float, size: float, opts: dict[str, Any]) -> Layout:
    """One trap of ``opts['kind']`` (``any``: drawn), turned by a drawn angle."""
    d, t = 2.0 * radius, float(opts["thickness"])
    kind = str(opts["kind"]) if opts["kind"] != "any" else str(rng.choice(TRAP_KINDS))
    if kind == "spiral":
        walls, x_start, x_goal = _spiral(rng, d, size, t)
        pitch = math.hypot(*np.subtract(walls[0][1], walls[0][0]))
        goal_local = np.array([0.0, pitch / 2])
    else:
        maker = {"cup": _cup_world, "nested-cups": _nested, "bug-trap": _bug_trap, "comb": _comb}
        walls, x_start, x_goal = maker[kind](rng, d, size)
        goal_local = np.array([x_goal, rng.uniform(-0.1, 0.1) * size])
    start_local = np.array([x_start, rng.uniform(-0.1, 0.1) * size])
    angle = float(rng.uniform(0.0, 2.0 * math.pi))
    c, s = math.cos(angle), math.sin(angle)
    turn = np.array([[c, -s], [s, c]])
    centre = size / 2 + rng.uniform(-0.05, 0.05, size=2) * size

    def place(p: np.ndarray) -> np.ndarray:
        return np.round(turn @ np.asarray(p, float) + centre, DIGITS)

    shapes: list[Shape] = [segment_wall(place(a), place(b), t) for a, b in walls]
    start, goal = place(start_local), place(goal_local)
    edge = radius + 0.5
    start = np.clip(start, edge, size - edge)
    goal = np.clip(goal, edge, size - edge)
    return Layout((0.0, 0.0, size, size), shapes, start, goal, kind)
