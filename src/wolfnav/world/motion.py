"""Motions of obstacles and of the goal: static, linear (optionally bouncing), waypoints.

A motion answers ``offset(t)``, the displacement (2,) of the moved thing from where it was
at t = 0, and ``velocity(t)``; only a bouncing one knows the shape it moves and what it
bounces off (:mod:`wolfnav.world.bounce`). Obstacles and the goal use the same classes.
``MotionGroup`` evaluates many motions at once (one compiled pass per motion type:
:func:`linear_loops`, :func:`waypoint_loops`), which is what the world does every control step.
"""

from __future__ import annotations

import math
from abc import ABC, abstractmethod
from collections.abc import Sequence
from dataclasses import dataclass, field
from functools import cached_property
from typing import Any, ClassVar

import numpy as np

from wolfnav._jit import jit
from wolfnav.errors import ParameterError
from wolfnav.world._util import ArrayEq, as_bounds, as_point, as_points, as_real, fmt, readonly
from wolfnav.world.bounce import Arena, Track, box_body

BBox = tuple[float, float, float, float]


class _Batch(ABC):
    """m motions of one type evaluated together: t -> (offsets (m, 2), velocities (m, 2))."""

    @abstractmethod
    def __call__(self, t: float) -> tuple[np.ndarray, np.ndarray]:
        """Offsets and velocities of all m motions at time t."""


class Motion(ABC):
    """How something moves: ``offset(t)`` from its t = 0 position, ``velocity(t)``."""

    type_name: ClassVar[str]

    @classmethod
    @abstractmethod
    def _batch(cls, motions: Sequence[Any]) -> _Batch:
        """An evaluator of several motions of this class at once."""

    @cached_property
    def _single(self) -> _Batch:
        return type(self)._batch([self])

    def offset(self, t: float) -> np.ndarray:
        """Displacement (2,) at time t from the position at t = 0."""
        return self._single(float(t))[0][0]

    def velocity(self, t: float) -> np.ndarray:
        """Velocity (2,) at time t."""
        return self._single(float(t))[1][0]

    @property
    @abstractmethod
    def is_static(self) -> bool:
        """True when the offset is zero at all times."""

    @abstractmethod
    def to_dict(self) -> dict[str, Any]:
        """The scenario-file form of this motion."""


class _StaticBatch(_Batch):
    def __init__(self, count: int) -> None:
        self._zeros = readonly(np.zeros((count, 2)))

    def __call__(self, t: float) -> tuple[np.ndarray, np.ndarray]:
        return self._zeros.copy(), self._zeros.copy()


@dataclass(frozen=True, eq=False)
class StaticMotion(ArrayEq, Motion):
    """Does not move."""

    type_name: ClassVar[str] = "static"

    @classmethod
    def _batch(cls, motions: Sequence[Any]) -> _Batch:
        return _StaticBatch(len(motions))

    @property
    def is_static(self) -> bool:
        """Always True."""
        return True

    def to_dict(self) -> dict[str, Any]:
        """``{type: static}``."""
        return {"type": "static"}


class _LinearBatch(_Batch):
    def __init__(self, motions: Sequence[LinearMotion]) -> None:
        m = len(motions)
        self._v = np.array([mo.velocity_vector for mo in motions]).reshape(m, 2)
        self._tracks = [(i, mo.track) for i, mo in enumerate(motions) if mo.bounce]
        free = (np.zeros(m, dtype=np.intp),) * 2 + (np.empty(0), np.empty((0, 2)), np.empty((0, 2)))
        self._stack: tuple[float, tuple[np.ndarray, ...]] = (
            -1.0 if self._tracks else math.inf,
            free,
        )

    def _stacked(self, t: float) -> tuple[np.ndarray, ...]:
        """Every row's events stacked (none for a free row), covering time t."""
        covered, stacked = self._stack
        if t <= covered:
            return stacked
        first, count = np.zeros(self._v.shape[0], dtype=np.intp), stacked[1].copy()
        parts, horizons, rows = [], [], 0
        for i, track in self._tracks:
            events, horizon = track.covering(t)
            first[i], count[i] = rows, events[0].shape[0]
            rows += count[i]
            parts.append(events)
            horizons.append(horizon)
        events = tuple(np.concatenate([p[k] for p in parts]) for k in range(3))
        stacked = (first, count, *events)
        self._stack = (min(horizons), stacked)  # one assignment: a reader sees old or new
        return stacked

    def __call__(self, t: float) -> tuple[np.ndarray, np.ndarray]:
        off, vel = np.empty(self._v.shape), np.empty(self._v.shape)
        linear_loops(self._v, *self._stacked(t), t, off, vel)
        return off, vel


@jit
def linear_loops(
    v: np.ndarray,
    first: np.ndarray,
    count: np.ndarray,
    times: np.ndarray,
    offsets: np.ndarray,
    velocities: np.ndarray,
    t: float,
    off: np.ndarray,
    vel: np.ndarray,
) -> None:
    """Offsets ``off`` and velocities ``vel`` (m, 2) at time ``t`` of linear motions. A free
    row (``count`` 0) moves at ``v`` forever; a bouncing row i follows its track, rows
    ``first[i]`` to ``first[i] + count[i]`` of ``times`` (increasing), ``offsets`` and
    ``velocities`` (:class:`~wolfnav.world.bounce.Track`), resting at its start before t = 0."""
    for i in range(v.shape[0]):
        if count[i] == 0:
            for j in range(2):
                off[i, j] = v[i, j] * t
                vel[i, j] = v[i, j]
            continue
        if t < 0.0:
            off[i, 0], off[i, 1], vel[i, 0], vel[i, 1] = 0.0, 0.0, 0.0, 0.0
            continue
        lo, hi = first[i], first[i] + count[i] - 1
        while lo < hi:  # the last row whose time is <= t
            mid = (lo + hi + 1) // 2
            if times[mid] <= t:
                lo = mid
            else:
                hi = mid - 1
        dt = t - times[lo]
        for j in range(2):
            off[i, j] = offsets[lo, j] + velocities[lo, j] * dt
            vel[i, j] = velocities[lo, j]


@dataclass(frozen=True, eq=False, init=False)
class LinearMotion(ArrayEq, Motion):
    """Constant ``velocity``; with ``bounce`` it reflects off walls and static obstacles.

    On its own a bouncing motion keeps the box ``extent`` (the moved shape's bounding box
    ``(xmin, ymin, xmax, ymax)`` at t = 0; a point's is ``(x, y, x, y)``) inside ``bounds``,
    reflecting off their walls; both are required when ``bounce`` is set and dropped
    otherwise. In a :class:`~wolfnav.world.World` (and for a scenario's goal) it is bound
    with :meth:`within` to the exact shape and the world's walls, static obstacles and grid,
    and reflects off all of them (:mod:`wolfnav.world.bounce`). A bouncing motion rests at
    its start before t = 0; without ``bounce`` the shape moves on forever. The constant
    vector is the attribute ``velocity_vector`` (``velocity(t)`` is the method every motion
    has).
    """

    velocity_vector: np.ndarray
    bounce: bool
    bounds: BBox | None
    extent: BBox | None
    type_name: ClassVar[str] = "linear"

    def __init__(
        self,
        velocity: Any,
        bounce: bool = False,
        bounds: BBox | None = None,
        extent: BBox | None = None,
    ) -> None:
        object.__setattr__(self, "velocity_vector", as_point(velocity, "velocity"))
        if not isinstance(bounce, bool | np.bool_):
            raise ParameterError(f"bounce: expected true or false, got {fmt(bounce)}")
        object.__setattr__(self, "bounce", bool(bounce))
        object.__setattr__(self, "bounds", None)
        object.__setattr__(self, "extent", None)
        object.__setattr__(self, "_bound", None)
        if not bounce:
            return
        if bounds is None or extent is None:
            raise ParameterError(
                "bounce: a bouncing motion needs the world bounds and the moved shape's extent"
            )
        checked = as_bounds(bounds, "bounds")
        box = tuple(float(v) for v in np.asarray(extent, dtype=float).reshape(4))
        inside = (
            checked[0] <= box[0]
            and checked[1] <= box[1]
            and box[2] <= checked[2]
            and box[3] <= checked[3]
        )
        if not inside:
            raise ParameterError(
                f"extent: expected a bouncing shape inside bounds {fmt(checked)}, "
                f"got one spanning {fmt(box)}"
            )
        object.__setattr__(self, "bounds", checked)
        object.__setattr__(self, "extent", box)

    def within(
        self, arena: Arena, body: tuple[np.ndarray, np.ndarray], where: str = ""
    ) -> LinearMotion:
        """This motion bouncing off everything in ``arena`` with the moved shape's exact
        ``body`` (:func:`~wolfnav.world.bounce.body_arrays`); itself when not bouncing.
        ``where`` (``"obstacles[2].motion"``) starts the messages of its errors."""
        if not self.bounce:
            return self
        bound = LinearMotion(self.velocity_vector, True, self.bounds, self.extent)
        object.__setattr__(bound, "_bound", (arena, body, where))
        return bound

    @cached_property
    def track(self) -> Track:
        """The reflections of a bouncing motion (box ``extent`` in ``bounds`` unless bound
        with :meth:`within`)."""
        if not self.bounce or self.bounds is None or self.extent is None:
            raise ParameterError("bounce: only a bouncing motion has a track")
        bound = getattr(self, "_bound", None)
        if bound is None:
            return Track(self.velocity_vector, box_body(self.extent), Arena(self.bounds))
        arena, body, where = bound
        return Track(self.velocity_vector, body, arena, where)

    @classmethod
    def _batch(cls, motions: Sequence[Any]) -> _Batch:
        return _LinearBatch(motions)

    @property
    def is_static(self) -> bool:
        """True for a zero velocity."""
        return not np.any(self.velocity_vector)

    def to_dict(self) -> dict[str, Any]:
        """``{type: linear, velocity, bounce}`` (bounds and extent come from the world)."""
        return {"type": "linear", "velocity": self.velocity_vector.tolist(), "bounce": self.bounce}


class _WaypointBatch(_Batch):
    def __init__(self, motions: Sequence[WaypointMotion]) -> None:
        m = len(motions)
        width = max(len(mo.points) for mo in motions)
        self._start = np.zeros((m, width, 2))
        self._unit = np.zeros((m, width, 2))
        self._arc = np.full((m, width), np.inf)
        for row, mo in enumerate(motions):
            ring = np.vstack([mo.points, mo.points[:1]]) if mo.loop else mo.points
            seg = np.diff(ring, axis=0)
            length = np.linalg.norm(seg, axis=1)
            k = seg.shape[0]
            self._start[row, :k] = ring[:-1]
            self._unit[row, :k] = seg / np.where(length > 0, length, 1.0)[:, None]
            self._arc[row, :k] = np.concatenate([[0.0], np.cumsum(length)[:-1]])
        self._origin = np.array([mo.points[0] for mo in motions])
        self._total = np.array([mo.path_length for mo in motions])
        self._speed = np.array([mo.speed for mo in motions])
        self._loop = np.array([mo.loop for mo in motions], dtype=bool)

    def __call__(self, t: float) -> tuple[np.ndarray, np.ndarray]:
        off, vel = np.empty(self._origin.shape), np.empty(self._origin.shape)
        arrays = (self._start, self._unit, self._arc, self._origin, self._total, self._speed)
        waypoint_loops(*arrays, self._loop, t, off, vel)
        return off, vel


@jit
def waypoint_loops(
    start: np.ndarray,
    unit: np.ndarray,
    arc: np.ndarray,
    origin: np.ndarray,
    total: np.ndarray,
    speed: np.ndarray,
    loop: np.ndarray,
    t: float,
    off: np.ndarray,
    vel: np.ndarray,
) -> None:
    """Offsets ``off`` and velocities ``vel`` (m, 2) at time ``t`` along polylines: segment
    ``k`` of row ``i`` starts at ``start[i, k]`` with direction ``unit[i, k]`` at arc length
    ``arc[i, k]`` (``inf`` past the row's last); ``loop`` rows go round, the others stop at
    their end (and wait at their start before t = 0)."""
    for i in range(start.shape[0]):
        travelled = speed[i] * t
        if loop[i]:
            along = np.fmod(travelled, total[i])
            if along < 0.0:
                along += total[i]
        else:
            along = min(max(travelled, 0.0), total[i])
        k = 0
        while k + 1 < arc.shape[1] and arc[i, k + 1] <= along:
            k += 1
        moving = loop[i] or (travelled >= 0.0 and travelled < total[i])
        for j in range(2):
            position = start[i, k, j] + (along - arc[i, k]) * unit[i, k, j]
            off[i, j] = position - origin[i, j]
            vel[i, j] = speed[i] * unit[i, k, j] if moving else 0.0


@dataclass(frozen=True, eq=False)
class WaypointMotion(ArrayEq, Motion):
    """Constant ``speed`` along the polyline through ``points`` (k, 2), k >= 2.

    The path starts at ``points[0]`` at t = 0. With ``loop`` it runs
    ``points[0] -> ... -> points[-1] -> points[0]`` and repeats with period
    ``path_length / speed``; without it, it stops at ``points[-1]``. The motion is relative:
    ``offset(t) = path(t) - points[0]``, so a shape placed elsewhere follows a parallel path.
    """

    points: np.ndarray
    speed: float
    loop: bool = False
    type_name: ClassVar[str] = "waypoints"
    path_length: float = field(init=False, compare=False)

    def __post_init__(self) -> None:
        pts = as_points(self.points, "points", 2)
        object.__setattr__(self, "points", pts)
        object.__setattr__(self, "speed", as_real(self.speed, "speed", positive=True))
        if not isinstance(self.loop, bool | np.bool_):
            raise ParameterError(f"loop: expected true or false, got {fmt(self.loop)}")
        object.__setattr__(self, "loop", bool(self.loop))
        ring = np.vstack([pts, pts[:1]]) if self.loop else pts
        length = float(np.linalg.norm(np.diff(ring, axis=0), axis=1).sum())
        if not length > 0.0:
            raise ParameterError(f"points: expected at least two different points, got {fmt(pts)}")
        object.__setattr__(self, "path_length", length)

    @property
    def period(self) -> float:
        """Time for one pass of the path (one full cycle when looping)."""
        return self.path_length / self.speed

    @classmethod
    def _batch(cls, motions: Sequence[Any]) -> _Batch:
        return _WaypointBatch(motions)

    @property
    def is_static(self) -> bool:
        """Always False: the path has positive length and the speed is positive."""
        return False

    def to_dict(self) -> dict[str, Any]:
        """``{type: waypoints, points, speed, loop}``."""
        return {
            "type": "waypoints",
            "points": self.points.tolist(),
            "speed": self.speed,
            "loop": self.loop,
        }


MOTION_TYPES: dict[str, type[Motion]] = {
    "static": StaticMotion,
    "linear": LinearMotion,
    "waypoints": WaypointMotion,
}


class MotionGroup:
    """Many motions evaluated together: one compiled pass per motion type."""

    def __init__(self, motions: Sequence[Motion]) -> None:
        self._count = len(motions)
        by_type: dict[type[Motion], list[int]] = {}
        for i, mo in enumerate(motions):
            by_type.setdefault(type(mo), []).append(i)
        self._parts = [
            (np.array(idx), cls._batch([motions[i] for i in idx])) for cls, idx in by_type.items()
        ]

    def __len__(self) -> int:
        return self._count

    def evaluate(self, t: float) -> tuple[np.ndarray, np.ndarray]:
        """Offsets (m, 2) and velocities (m, 2) of all motions at time t, in input order."""
        offsets = np.zeros((self._count, 2))
        velocities = np.zeros((self._count, 2))
        for idx, batch in self._parts:
            offsets[idx], velocities[idx] = batch(float(t))
        return offsets, velocities

    def offsets(self, t: float) -> np.ndarray:
        """Offsets (m, 2) at time t."""
        return self.evaluate(t)[0]

    def velocities(self, t: float) -> np.ndarray:
        """Velocities (m, 2) at time t."""
        return self.evaluate(t)[1]
