"""TangentBug (Kamon, Rimon & Rivlin 1998) with the robot's range sensor.

Kamon, Rimon & Rivlin, "TangentBug: a range-sensor-based navigation algorithm" (IJRR
17(9), 1998); the notation follows Choset et al., *Principles of Robot Motion* (2005), §2.3.
Two behaviours alternate:

- **Motion to goal.** The scan is the discretised range function ``rho(x, theta)``. Its
  discontinuities (neighbouring beams whose ranges jump by more than the robot's width,
  or where one beam hits and the next sees nothing within range) are the endpoints ``O_i``
  of the local tangent graph. When the straight way to the target ``T`` is free within
  range, the robot heads for ``T``; otherwise for the ``O_i`` minimising the heuristic
  distance ``d(x, O_i) + d(O_i, T)``. When that heuristic starts increasing (rises above
  its minimum over this motion-to-goal phase by more than the sensor's resolution at
  full range, ``R * beam spacing``), the robot is at a local minimum of it and follows the
  boundary.
- **Boundary following.** The robot keeps the blocking obstacle on one side (the side of
  the last ``O_i``: around its left end, the obstacle stays on the right) at
  ``follow_distance`` from its nearest sensed point, and tracks ``d_followed``, the least
  distance to ``T`` of any point sensed on the followed obstacle (the run of neighbouring
  hits around the nearest one) since following began, and ``d_reach``, the least distance
  to ``T`` of a point of the visible free space (each beam up to its hit minus the
  clearance). It leaves when ``d_reach < d_followed`` and moves to the goal again.

Configuration space: the robot is a disc, so the ``O_i`` are placed ``follow_distance``
beside the obstacle edge that makes the discontinuity, and "free towards ``T``" means the
swept disc clears every sensed point. Every motion goes through the baselines' safety
layer (:meth:`~wolfnav.planners.sensed.SensedObstacles.steer`). The theory makes TangentBug
complete in static worlds; the discretised sensor and the disc make that a goal, not a
guarantee.
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np

from wolfnav.planners.base import Action, Observation, Planner, PlannerSpec
from wolfnav.planners.params import optional_non_negative, optional_positive
from wolfnav.planners.sensed import SensedObstacles, sensing_params
from wolfnav.sensing.lidar import Scan
from wolfnav.sensing.memory import OccupancyMemory
from wolfnav.sensing.tracking import cluster_hits

__all__ = ["TangentBugPlanner", "discontinuities", "followed_run"]

MOTION_TO_GOAL = "motion-to-goal"
BOUNDARY_FOLLOWING = "boundary-following"


def discontinuities(
    scan: Scan, jump: float, offset: float, memory: OccupancyMemory | None = None
) -> tuple[np.ndarray, np.ndarray]:
    """Endpoints of the range function's continuous runs, moved ``offset`` into free space.

    A discontinuity lies between neighbouring beams when exactly one of them hits, or both
    hit and their ranges differ by more than ``jump``. With a ``memory``, two hits whose
    connecting segment lies wholly in blocked cells are one continuous surface seen at a
    grazing angle (the robot cannot pass between them): no discontinuity. The endpoint is
    the nearer beam's end point, shifted ``offset`` sideways towards the farther beam.
    Returns the points (m, 2) and, for each, the side (+1: the free side is
    counter-clockwise of the edge).
    """
    ranges, hits, angles = scan.ranges, scan.hits, scan.angles
    n = ranges.size
    if n < 2:
        return np.empty((0, 2)), np.empty(0)
    a = np.arange(n if scan.full_circle else n - 1)
    b = (a + 1) % n
    mixed = hits[a] != hits[b]
    both = hits[a] & hits[b] & (np.abs(ranges[a] - ranges[b]) > jump)
    if memory is not None and both.any():
        pa, pb = a[both], b[both]
        ua = np.stack([np.cos(angles[pa]), np.sin(angles[pa])], axis=1) * ranges[pa, None]
        ub = np.stack([np.cos(angles[pb]), np.sin(angles[pb])], axis=1) * ranges[pb, None]
        length = np.linalg.norm(ub - ua, axis=1)
        samples = max(2, math.ceil(float(length.max()) / (0.5 * memory.cell)) + 1)
        frac = np.linspace(0.0, 1.0, samples)
        pts = scan.origin + ua[:, None, :] + frac[None, :, None] * (ub - ua)[:, None, :]
        row, col = memory.cells(pts)
        walled = memory.cells_blocked(row * memory.width + col).all(axis=1)
        both[np.flatnonzero(both)[walled]] = False
    edge = mixed | both
    a, b = a[edge], b[edge]
    a_near = np.where(hits[a] & hits[b], ranges[a] <= ranges[b], hits[a])
    near = np.where(a_near, a, b)
    far = np.where(a_near, b, a)
    side = np.sign(np.remainder(angles[far] - angles[near] + math.pi, 2 * math.pi) - math.pi)
    th = angles[near]
    u = np.stack([np.cos(th), np.sin(th)], axis=1)
    normal = side[:, None] * np.stack([-u[:, 1], u[:, 0]], axis=1)
    points = scan.origin + ranges[near, None] * u + offset * normal
    return points, side


def followed_run(scan: Scan, gap: float) -> np.ndarray:
    """Beam indices of the run of neighbouring hits around the nearest hit (the obstacle
    being followed): consecutive hits closer than ``gap`` to each other belong together."""
    beams, labels = cluster_hits(scan, gap)
    if beams.size == 0:
        return beams
    nearest = int(np.argmin(scan.ranges[beams]))
    return beams[labels == labels[nearest]]


class TangentBugPlanner(Planner):
    """TangentBug on the current scan (module docstring).

    Parameters
    ----------
    follow_distance:
        Distance (m) from the robot's centre to the followed boundary, and the offset of
        the tangent endpoints beside an obstacle edge; default radius + margin + radius / 2.
    safety_margin:
        Clearance (m) beyond the radius the safety layer keeps;
        default 0.1 x radius + 0.05 x unit (1 m; on a map, its resolution).
    hysteresis:
        Rise (m) of the heuristic distance that counts as "starts increasing"; default the
        sensor's resolution at full range, ``sensor_range x beam spacing``.
    cell_size:
        Memory cell (m) of the safety layer; default as the swarm planner.
    """

    def __init__(
        self,
        *,
        follow_distance: float | None = None,
        safety_margin: float | None = None,
        hysteresis: float | None = None,
        cell_size: float | None = None,
    ) -> None:
        self.follow_distance = optional_positive("follow_distance", follow_distance)
        self.safety_margin = optional_non_negative("safety_margin", safety_margin)
        self.hysteresis = optional_non_negative("hysteresis", hysteresis)
        self.cell_size = optional_positive("cell_size", cell_size)
        self.name = "tangent-bug"

    def reset(self, spec: PlannerSpec, rng: np.random.Generator) -> None:
        """Start an episode in motion-to-goal with an empty memory."""
        self.spec = spec
        self.rng = rng
        used = self._resolve(spec)
        self.sensing = SensedObstacles(spec, used["safety_margin"], used["cell_size"])
        clearance = self.sensing.limit
        self._follow = used["follow_distance"]
        self._hysteresis = used["hysteresis"]
        self._reach = self.sensing.lookahead + clearance
        self.mode = MOTION_TO_GOAL
        self._h_min = math.inf
        self._side = 1.0
        self.d_followed = math.inf
        self.d_reach = math.inf
        self.target: np.ndarray | None = None
        self.switches = 0

    def _resolve(self, spec: PlannerSpec) -> dict[str, Any]:
        """The wall-following distance (at least the clearance kept), the hysteresis, the
        margin and the memory cell under ``spec``."""
        sensing = sensing_params(spec, self.safety_margin, self.cell_size)
        clearance = spec.radius + sensing["safety_margin"]
        follow = self.follow_distance or clearance + 0.5 * spec.radius
        fov = spec.sensor_fov if spec.sensor_beams > 1 else 2 * math.pi
        spacing = min(fov, 2 * math.pi) / max(1, spec.sensor_beams)
        return {
            **sensing,
            "follow_distance": max(follow, clearance),
            "hysteresis": (
                self.hysteresis if self.hysteresis is not None else spec.sensor_range * spacing
            ),
        }

    def sensed_points(self) -> np.ndarray:
        """Every obstacle point in the memory, (k, 2)."""
        return self.sensing.memory.occupied_points()

    def _free_towards(self, p: np.ndarray, goal: np.ndarray, scan: Scan) -> bool:
        """Whether the disc can drive straight at ``goal`` as far as the sensor sees."""
        d = float(np.linalg.norm(goal - p))
        if d == 0.0:
            return True
        end = p + (goal - p) * min(1.0, scan.max_range / d)
        pts = np.concatenate([self.sensing.scan_points, self.sensing.points])
        return bool(self.sensing.moves_clear(p, end[None, :], pts)[0])

    def _reach_distance(self, p: np.ndarray, goal: np.ndarray, scan: Scan) -> float:
        """``d_reach``: least distance to ``goal`` over the visible free beams."""
        length = np.where(scan.hits, np.maximum(scan.ranges - self.sensing.limit, 0.0), scan.ranges)
        u = np.stack([np.cos(scan.angles), np.sin(scan.angles)], axis=1)
        along = np.clip((goal - p) @ u.T, 0.0, length)
        closest = p + along[:, None] * u
        return float(np.linalg.norm(closest - goal, axis=1).min())

    def _motion_to_goal(
        self, p: np.ndarray, goal: np.ndarray, scan: Scan
    ) -> tuple[np.ndarray | None, float, float]:
        """Target point, its heuristic distance and its side (0 for the goal itself)."""
        if self._free_towards(p, goal, scan):
            return goal, float(np.linalg.norm(goal - p)), 0.0
        nodes, sides = discontinuities(
            scan, 2 * self.sensing.limit, self._follow, self.sensing.memory
        )
        if nodes.shape[0] == 0:
            return None, math.inf, 0.0
        h = np.linalg.norm(nodes - p, axis=1) + np.linalg.norm(nodes - goal, axis=1)
        k = int(np.argmin(h))
        return nodes[k], float(h[k]), float(sides[k])

    def _start_following(self, p: np.ndarray, goal: np.ndarray, scan: Scan, side: float) -> None:
        self.mode = BOUNDARY_FOLLOWING
        self.switches += 1
        if side == 0.0:
            beams = followed_run(scan, 2 * self.sensing.limit)
            if beams.size:
                ahead = scan.angles[beams]
                to_goal = math.atan2(goal[1] - p[1], goal[0] - p[0])
                rel = np.remainder(ahead - to_goal + math.pi, 2 * math.pi) - math.pi
                side = 1.0 if rel.mean() <= 0 else -1.0
            else:
                side = 1.0
        self._side = side

    def _followed_seen(self, goal: np.ndarray, scan: Scan) -> float:
        """Least distance to ``goal`` of the points sensed now on the followed obstacle."""
        beams = followed_run(scan, 2 * self.sensing.limit)
        if beams.size == 0:
            return math.inf
        pts = scan.origin + scan.ranges[beams, None] * np.stack(
            [np.cos(scan.angles[beams]), np.sin(scan.angles[beams])], axis=1
        )
        return float(np.linalg.norm(pts - goal, axis=1).min())

    def _follow_heading(self, p: np.ndarray) -> float | None:
        hits = self.sensing.scan_points
        if hits.shape[0] == 0:
            return None
        rel = p - hits
        dist = np.linalg.norm(rel, axis=1)
        k = int(np.argmin(dist))
        n = rel[k] / max(dist[k], 1e-12)
        tangent = self._side * np.array([n[1], -n[0]])
        pull = float(np.clip((self._follow - dist[k]) / self._follow, -1.0, 1.0))
        heading = tangent + pull * n
        return math.atan2(heading[1], heading[0])

    def act(self, obs: Observation) -> Action:
        """One step of the motion-to-goal / boundary-following automaton."""
        pose = np.asarray(obs.pose, dtype=float)
        p = pose[:2]
        goal = np.asarray(obs.goal, dtype=float)
        scan = obs.scan
        self.sensing.update(obs, self._reach)
        if self.sensing.unreachable(obs):
            return Action(0.0, 0.0, unreachable=True)
        if self.mode == BOUNDARY_FOLLOWING:
            seen = self._followed_seen(goal, scan)
            self.d_reach = self._reach_distance(p, goal, scan)
            if self.d_reach < self.d_followed:
                self.mode = MOTION_TO_GOAL
                self._h_min = math.inf
            else:
                self.d_followed = min(self.d_followed, seen)
                heading = self._follow_heading(p)
                if heading is not None:
                    self.target = None
                    return self.sensing.steer(pose, heading)
                self.mode = MOTION_TO_GOAL
                self._h_min = math.inf
        target, h, side = self._motion_to_goal(p, goal, scan)
        if target is None or h > self._h_min + self._hysteresis:
            self._start_following(p, goal, scan, side)
            self.d_followed = self._followed_seen(goal, scan)
            heading = self._follow_heading(p)
            if heading is not None:
                self.target = None
                return self.sensing.steer(pose, heading)
            self.mode = MOTION_TO_GOAL
            target = goal
        self._h_min = min(self._h_min, h)
        self.target = target
        return self.sensing.steer(pose, math.atan2(target[1] - p[1], target[0] - p[0]))
