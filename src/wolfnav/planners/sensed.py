"""What the baseline planners know of the obstacles, and the safety layer over it.

The scan is split
by :class:`~wolfnav.sensing.tracking.MotionTracker`; static hits go into an
:class:`~wolfnav.sensing.memory.OccupancyMemory`. The obstacle points near the robot are
the remembered ones plus every hit of the current scan (moving ones at their current
position). A commanded step is refused (speed set to zero) when its swept disc would come
closer than ``radius + margin / 2`` to one of those points, or closer than the robot
already is (:func:`moves_clear_of`, the swarm planner's rule too).
"""

from __future__ import annotations

import math

import numpy as np

from wolfnav._jit import jit
from wolfnav.planners.base import Action, Observation, PlannerSpec
from wolfnav.planners.reachability import NOISE_DEVIATIONS, Unreachability
from wolfnav.sensing.memory import OccupancyMemory
from wolfnav.sensing.tracking import MotionTracker
from wolfnav.world.geometry import segment_gap2

MAX_MEMORY_CELLS = 40_000
STEER_HEADINGS = 72
PASSAGE_SHARE = 0.5


def default_cell_size(spec: PlannerSpec) -> float:
    """Memory cell (m): half the robot radius, coarsened so the grid has at most 40 000
    cells, but never coarser than the robot's diameter (a passage the robot fits through
    must stay open in the memory).

    On a grid world (``spec.grid_resolution`` set) the cell is the whole multiple of the
    map's resolution nearest below that, at least one map cell: the memory is then aligned
    with the map, an occupied memory cell is a union of occupied map cells and a one-cell
    passage stays open whatever the radius.
    """
    xmin, ymin, xmax, ymax = spec.bounds
    area_cell = math.sqrt((xmax - xmin) * (ymax - ymin) / MAX_MEMORY_CELLS)
    cell = min(max(spec.radius / 2, area_cell), 2 * spec.radius)
    res = spec.grid_resolution
    if res is None:
        return cell
    return res * max(1, math.floor(cell / res + 1e-9))


def memory_for(spec: PlannerSpec, cell: float | None, inflation: float) -> OccupancyMemory:
    """The occupancy memory of a planner: ``cell`` (default :func:`default_cell_size`) and
    aligned with the map when the world has one and the cell is a multiple of its resolution."""
    cell = cell or default_cell_size(spec)
    res = spec.grid_resolution
    aligned = res is not None and abs(cell / res - round(cell / res)) < 1e-9
    return OccupancyMemory(spec.bounds, cell, inflation, aligned=aligned, map_cell=res)


_NO_POINTS = np.empty((0, 2))  # no scan points to add to the memory's (open_from)
_NO_TAKE = np.empty(0, dtype=bool)


@jit
def segment_min(a: np.ndarray, ends: np.ndarray, q: np.ndarray, out: np.ndarray) -> None:
    """Write to ``out[i]`` the distance from the segment ``a -> ends[i]`` to the nearest of
    the points ``q`` (m, 2), m >= 1."""
    for i in range(ends.shape[0]):
        best = math.inf
        for j in range(q.shape[0]):
            gap2 = segment_gap2(q[j, 0], q[j, 1], a[0], a[1], ends[i, 0], ends[i, 1])
            best = min(best, gap2)
        out[i] = math.sqrt(best)


@jit
def moves_clear_of(
    start: np.ndarray, ends: np.ndarray, points: np.ndarray, limit: float
) -> np.ndarray:
    """Whether each straight move ``start -> ends[i]`` keeps the disc ``limit`` off the
    ``points`` (m, 2); a robot already closer than that may get no closer. ``(n,)`` bools."""
    ok = np.ones(ends.shape[0], dtype=np.bool_)
    if points.shape[0] == 0:
        return ok
    here2 = math.inf
    for j in range(points.shape[0]):
        here2 = min(here2, (points[j, 0] - start[0]) ** 2 + (points[j, 1] - start[1]) ** 2)
    need = min(limit, math.sqrt(here2) - 1e-9)
    gap = np.empty(ends.shape[0])
    segment_min(start, ends, points, gap)
    for i in range(ends.shape[0]):
        ok[i] = gap[i] >= need
    return ok


def open_from(
    memory: OccupancyMemory, position: np.ndarray, ends: np.ndarray, clearance: float
) -> np.ndarray:
    """Whether the robot at ``position`` can drive straight to each of ``ends`` (k, 2)
    keeping ``clearance`` (the clearance its moves keep) from every remembered obstacle
    point, or, when it is closer already, getting no closer: a way out of a blocked cell
    that the robot can drive, not through the wall beside it nor a gap narrower than it."""
    reach = float(np.max(np.linalg.norm(ends - position, axis=1), initial=0.0)) + clearance
    points = memory.obstacles_near(position, reach, reach * reach, _NO_POINTS, _NO_TAKE)
    return moves_clear_of(position, ends, points, clearance)


def length_unit(spec: PlannerSpec) -> float:
    """The length (m) the planners' absolute defaults are given in: 1 m, or the map's
    resolution on a grid world, so a map behaves the same in cells at any resolution."""
    return 1.0 if spec.grid_resolution is None else spec.grid_resolution


def make_tracker(spec: PlannerSpec) -> MotionTracker:
    """The moving-obstacle tracker every planner uses, its lengths in :func:`length_unit`;
    hits on the arena's bounds (within the range noise's doubt) are its static walls."""
    unit = length_unit(spec)
    return MotionTracker(
        gap=0.6 * unit,
        max_speed=4 * spec.max_speed + 1.0 * unit,
        min_speed=0.15 * unit,
        bounds=spec.bounds,
        wall_tolerance=max(1e-6 * unit, NOISE_DEVIATIONS * spec.sensor_noise_std),
    )


def default_margin(spec: PlannerSpec) -> float:
    """The safety margin every planner keeps by default (m): 0.1 x radius + 0.05 x unit,
    the unit 1 m, or the map's resolution on a grid world (so a map's margin is the same
    in cells at any resolution)."""
    return 0.1 * spec.radius + 0.05 * length_unit(spec)


def passage_margin(spec: PlannerSpec, margin: float) -> float:
    """The margin (m) a planner keeps while it follows the relaxed route
    (:meth:`~wolfnav.planners.reachability.Unreachability.detour`) through a passage its
    inflated memory closes: half its ``margin``, and at least the hit points' doubt
    under range noise (what the proof allows for too). A robot that kept the whole margin
    could not pass a passage between its diameter and its diameter plus twice the margin,
    nor prove it closed."""
    return max(PASSAGE_SHARE * margin, NOISE_DEVIATIONS * spec.sensor_noise_std)


def sensing_params(
    spec: PlannerSpec, safety_margin: float | None, cell_size: float | None
) -> dict[str, float]:
    """The ``safety_margin`` and ``cell_size`` a planner uses under ``spec``: the given ones,
    or :func:`default_margin` and :func:`default_cell_size`."""
    return {
        "safety_margin": float(default_margin(spec) if safety_margin is None else safety_margin),
        "cell_size": float(cell_size or default_cell_size(spec)),
    }


class SensedObstacles:
    """What a baseline knows of the obstacles, and the safety layer over it.

    ``margin`` is the clearance (m) beyond the radius that motions are planned to keep;
    ``inflation`` (default ``radius + margin``) is the memory's blocked-cell radius;
    ``cell_size`` the memory cell (default as the swarm planner: half the radius, coarsened
    to at most 40 000 cells).
    """

    def __init__(
        self,
        spec: PlannerSpec,
        margin: float,
        cell_size: float | None = None,
        inflation: float | None = None,
        fine_proof: bool = False,
    ) -> None:
        self.spec = spec
        self.margin = float(margin)
        self.limit = spec.radius + self.margin
        self.memory = memory_for(spec, cell_size, self.limit if inflation is None else inflation)
        self.tracker = make_tracker(spec)
        # A planner that asks for the proof each period (no search of its own) gets it on the
        # memory's cells: the finer ones cost a pass over 16 times the cells each time.
        self.verdict = Unreachability(spec, refine=fine_proof)
        self.step_length = spec.max_speed * spec.dt
        self.lookahead = max(2 * spec.radius, 5 * self.step_length)
        self.points = np.empty((0, 2))
        self.scan_points = np.empty((0, 2))
        self.static_hits = np.empty((0, 2))
        offsets = np.linspace(-math.pi, math.pi, STEER_HEADINGS, endpoint=False)
        self._offsets = offsets[np.argsort(np.abs(offsets), kind="stable")]

    def update(self, obs: Observation, reach: float, dense: float | None = None) -> np.ndarray:
        """Fold the scan into the memory; the obstacle points within ``reach`` of the robot.

        The memory keeps one point per cell; the scan's own hits (denser near the robot,
        where corners matter) are added within ``dense`` (default ``reach``). Also sets
        ``scan_points``: every hit of this scan, (h, 2), in beam order, and ``static_hits``:
        those the tracker takes for static.
        """
        scan = obs.scan
        tracked = self.tracker.update_and_fold(scan, self.memory, obs.time)
        self.memory.take_changes()
        hits = scan.points()
        self.scan_points = hits
        self.static_hits = hits[tracked.static[scan.hits]]
        dense = reach if dense is None else min(dense, reach)
        self.points = self.memory.obstacles_near(
            obs.pose, reach, reach * reach, hits, np.ones(hits.shape[0], dtype=bool), dense * dense
        )
        return self.points

    def unreachable(self, obs: Observation) -> bool:
        """Whether the memory proves the target unreachable (:meth:`Unreachability.claim`):
        asked when the planner's own path search found no path, or every step by a planner
        without one."""
        return self.verdict.claim(self.memory, obs.pose[:2], obs.goal, obs.time, self.static_hits)

    def moves_clear(
        self, start: np.ndarray, ends: np.ndarray, points: np.ndarray, limit: float | None = None
    ) -> np.ndarray:
        """:func:`moves_clear_of` for each move ``start -> ends[i]``, ``limit`` by default
        ``radius + margin``."""
        return moves_clear_of(
            np.ascontiguousarray(start, dtype=float),
            np.ascontiguousarray(np.atleast_2d(ends), dtype=float),
            np.ascontiguousarray(points, dtype=float),
            float(self.limit if limit is None else limit),
        )

    def step_safe(
        self, pose: np.ndarray, speed: float, turn_rate: float, margin: float | None = None
    ) -> bool:
        """Whether the unicycle step (turn first, then drive) keeps ``radius + margin/2``
        clear (``margin`` by default the planner's)."""
        if speed == 0.0 or self.points.shape[0] == 0:
            return True
        spec = self.spec
        rate = max(-spec.max_turn_rate, min(spec.max_turn_rate, turn_rate))
        heading = pose[2] + rate * spec.dt
        start = pose[:2]
        end = start + speed * spec.dt * np.array([math.cos(heading), math.sin(heading)])
        limit = spec.radius + 0.5 * (self.margin if margin is None else margin)
        return bool(self.moves_clear(start, end[None, :], self.points, limit)[0])

    def command(
        self, pose: np.ndarray, phi: float, factor: float = 1.0, margin: float | None = None
    ) -> Action:
        """Turn towards ``phi``, slower the more misaligned; zero speed when the step is
        unsafe (:meth:`step_safe` with ``margin``)."""
        spec = self.spec
        error = math.remainder(phi - pose[2], 2 * math.pi)
        turn_rate = max(-spec.max_turn_rate, min(spec.max_turn_rate, error / spec.dt))
        residual = math.remainder(phi - (pose[2] + turn_rate * spec.dt), 2 * math.pi)
        speed = spec.max_speed * factor * max(0.0, math.cos(residual))
        if not self.step_safe(pose, speed, turn_rate, margin):
            speed = 0.0
        return Action(speed=speed, turn_rate=turn_rate)

    def steer(
        self,
        pose: np.ndarray,
        desired: float,
        factor: float = 1.0,
        margin: float | None = None,
        reach: float | None = None,
    ) -> Action:
        """Head as close to ``desired`` as the sensed points allow, then :meth:`command`.

        Candidates are 72 headings around the circle starting at ``desired``, nearest first;
        one is feasible when a straight move of the look-ahead length (at most ``reach``,
        the distance to the point steered at, but a step: a longer move past a carrot at a
        corner runs into the wall beyond it) along it keeps ``radius + margin`` clear
        (``margin`` by default the planner's; shorter moves are tried when none is). Without any
        feasible heading the robot backs off from a point in front of it, or else stops and
        turns towards ``desired``.
        """
        p = pose[:2]
        points = self.points
        if points.shape[0] == 0:
            return self.command(pose, desired, factor)
        limit = self.limit if margin is None else self.spec.radius + margin
        headings = desired + self._offsets
        dirs = np.stack([np.cos(headings), np.sin(headings)], axis=1)
        ahead = (
            self.lookahead if reach is None else max(min(self.lookahead, reach), self.step_length)
        )
        for length in (ahead, 0.5 * ahead, self.step_length):
            ok = self.moves_clear(p, p + length * dirs, points, limit)
            if ok.any():
                return self.command(pose, float(headings[int(np.argmax(ok))]), factor, margin)
        nearest = points[np.argmin(np.einsum("ij,ij->i", points - p, points - p))]
        toward = math.atan2(nearest[1] - p[1], nearest[0] - p[0])
        backing = self.step_safe(pose, -self.spec.max_speed, 0.0, margin)
        if math.cos(toward - pose[2]) > 0 and backing:
            return Action(speed=-self.spec.max_speed, turn_rate=0.0)
        spec = self.spec
        error = math.remainder(desired - pose[2], 2 * math.pi)
        return Action(0.0, max(-spec.max_turn_rate, min(spec.max_turn_rate, error / spec.dt)))
