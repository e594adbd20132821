"""One episode, one control step at a time: sense, act, move, check.

:class:`Episode` holds the world, the robot's state and the record of one episode and
advances it by one velocity command per :meth:`Episode.step`; it is the only
implementation of the episode's step. :func:`wolfnav.sim.simulate` drives it with a
planner, and the Gymnasium environment (:mod:`wolfnav.envs`) drives it with whatever
chooses the actions.

An episode ends at the robot's first contact with anything, a static obstacle, a wall or a
moving obstacle (status ``collision``, as in BARN and CrowdNav): reaching the target counts
only without contact. It ends ``unreachable`` when the action claims that no path to the
target exists (``Action.unreachable``, :mod:`wolfnav.planners.reachability`), ``stuck`` by
the stuck rule of :class:`~wolfnav.world.specs.SimSpec` and ``timeout`` at the step limit.

Only the episode and the metrics see the world's obstacles; the robot's motion, its
collision check against the static shapes and walls, and the stuck rule of one step are
one compiled call (:func:`move_and_check`). Random draws come from two streams spawned from
the seed (sensor noise, planner), so the same scenario, actions and seed give the same
trajectory bit for bit, and turning sensor noise on does not change the planner's draws.
"""

from __future__ import annotations

import math
import time
from typing import Any

import numpy as np

from wolfnav._jit import jit
from wolfnav.errors import ParameterError, ScenarioError, WolfnavError
from wolfnav.planners import Observation, PlannerSpec
from wolfnav.planners.oracle import OraclePath
from wolfnav.robot.kinematics import unicycle_step
from wolfnav.sensing.lidar import Lidar, Scan
from wolfnav.sim.metrics import Metrics, path_length, percentile_ms, retrace_share, total_turn
from wolfnav.world import Scenario
from wolfnav.world._util import as_count
from wolfnav.world.geometry import signed_distance_loops
from wolfnav.world.specs import MAX_STEPS, goal_leaves_bounds


def _arrived(pose: np.ndarray, goal: np.ndarray, tolerance: float) -> bool:
    """Whether the robot at ``pose`` is within ``tolerance`` of ``goal`` (2,): the stop
    rule on the robot-goal distance dRG of eq (3)."""
    x, y, _ = pose.tolist()
    gx, gy = goal.tolist()
    return math.hypot(x - gx, y - gy) <= tolerance


@jit
def stayed(trajectory: np.ndarray, start: int, stop: int, progress: float) -> bool:
    """The stuck rule: whether rows ``start .. stop - 1`` of ``trajectory`` (n, >= 2) all
    lie less than ``progress`` from row ``start`` (a NaN distance is not less)."""
    x0 = trajectory[start, 0]
    y0 = trajectory[start, 1]
    for i in range(start, stop):
        dx = trajectory[i, 0] - x0
        dy = trajectory[i, 1] - y0
        if not math.sqrt(dx * dx + dy * dy) < progress:
            return False
    return True


@jit
def move_and_check(
    pose: np.ndarray,
    speed: float,
    turn_rate: float,
    motion: tuple[float, float, float, float],
    trajectory: np.ndarray,
    steps: int,
    shapes: tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray, np.ndarray],
    stuck: tuple[int, float],
) -> tuple[np.ndarray, float, bool]:
    """One control step's motion and checks: the new pose (eqs (1)-(2),
    :func:`~wolfnav.robot.kinematics.unicycle_step` with ``motion`` = (max speed, max turn
    rate, dt, radius)), written to ``trajectory[steps]``; its gap to the static shapes and
    walls (:func:`~wolfnav.world.geometry.signed_distance_loops` to ``shapes``, as
    :meth:`~wolfnav.world.World.static_distance_inputs` gives them, minus the radius); and
    the stuck rule (:func:`stayed`) over the last ``stuck`` = (window, progress) rows,
    False before a full window."""
    max_speed, max_turn, dt, radius = motion
    x, y, heading = unicycle_step(
        pose[0], pose[1], pose[2], speed, turn_rate, max_speed, max_turn, dt
    )
    new = np.empty(3)
    new[0] = x
    new[1] = y
    new[2] = heading
    trajectory[steps, 0] = x
    trajectory[steps, 1] = y
    trajectory[steps, 2] = heading
    point = np.empty((1, 2))
    point[0, 0] = x
    point[0, 1] = y
    gap = np.empty(1)
    circles, segments, ring_starts, center, half = shapes
    signed_distance_loops(point, circles, segments, ring_starts, center, half, gap)
    window, progress = stuck
    still = steps >= window and stayed(trajectory, steps - window, steps + 1, progress)
    return new, gap[0] - radius, still


def planner_spec(scenario: Scenario) -> PlannerSpec:
    """What a planner is told of ``scenario`` at ``reset``: the robot, the sensor, the arena."""
    robot, sensor = scenario.robot, scenario.sensor
    return PlannerSpec(
        bounds=tuple(float(b) for b in scenario.world.bounds),
        radius=robot.radius,
        max_speed=robot.max_speed,
        max_turn_rate=robot.max_turn_rate,
        dt=scenario.sim.dt,
        sensor_range=sensor.range,
        sensor_fov=sensor.fov,
        sensor_beams=sensor.beams,
        goal_tolerance=scenario.goal.tolerance,
        grid_resolution=None if scenario.world.grid is None else scenario.world.grid.resolution,
        sensor_noise_std=sensor.noise_std,
        target_moves=not scenario.goal.motion.is_static,
        cells_only=scenario.world.grid is not None and not scenario.world.obstacles,
    )


def check_seed(seed: Any) -> int:
    """``seed`` as an int, or a ``ParameterError`` unless it is a non-negative integer."""
    if isinstance(seed, bool) or not isinstance(seed, int | np.integer) or seed < 0:
        raise ParameterError(f"seed must be a non-negative integer, got {seed!r}")
    return int(seed)


class Episode:
    """One episode of ``scenario`` under ``seed``, advanced one command at a time.

    After construction (and after every :meth:`step` that did not end it) ``observation``
    is what the robot perceives now, the :class:`~wolfnav.planners.base.Observation` a
    planner acts on; ``status`` is None while the episode runs and then how it ended.
    ``max_steps`` overrides the scenario's step limit; ``record_scans`` keeps every scan's
    ranges; ``driver`` names what chooses the actions, in error messages. A planner that
    drives the episode is reset with :attr:`spec` and :attr:`planner_rng`.
    """

    def __init__(
        self,
        scenario: Scenario,
        seed: int = 0,
        *,
        max_steps: int | None = None,
        record_scans: bool = False,
        driver: str = "the policy",
    ) -> None:
        sim = scenario.sim
        cap = sim.max_steps if max_steps is None else as_count(max_steps, "max_steps", MAX_STEPS)
        if cap != sim.max_steps:
            why = goal_leaves_bounds(scenario, cap)
            if why is not None:
                raise ScenarioError(f"{scenario.source or scenario.name}: goal.motion: {why}")
        self.scenario, self.seed, self.driver = scenario, check_seed(seed), driver
        self.max_steps = cap
        noise_seq, self.planner_seq = np.random.SeedSequence(self.seed).spawn(2)
        self.planner_rng = np.random.default_rng(self.planner_seq)
        self.spec = planner_spec(scenario)
        robot, sensor, world = scenario.robot, scenario.sensor, scenario.world
        self.lidar = Lidar(sensor.range, sensor.fov, sensor.beams, sensor.noise_std)
        self._noise = np.random.default_rng(noise_seq) if sensor.noise_std > 0 else None
        self.dt = sim.dt
        self.pose = np.array([robot.start[0], robot.start[1], robot.heading], dtype=float)
        self._trajectory = np.empty((cap + 1, 3))
        self._goals = np.empty((cap + 1, 2))
        self._clearances = np.empty(cap + 1)
        self._sense_seconds = np.empty(cap)
        self._scans = np.empty((cap, sensor.beams)) if record_scans else None
        self._trajectory[0] = self.pose
        self._goals[0] = scenario.goal.position_at(0.0)
        # A static target's position_at is the same sum at every time: computed once.
        self._fixed_goal = self._goals[0].copy() if scenario.goal.motion.is_static else None
        self._clearances[0] = world.clearance(self.pose[None, :2], 0.0)[0] - robot.radius
        self._shapes = world.static_distance_inputs()
        self._motion = (robot.max_speed, robot.max_turn_rate, sim.dt, robot.radius)
        self._stuck_rule = (max(1, round(sim.stuck_window / sim.dt)), sim.stuck_progress)
        self.steps = 0
        self.status: str | None = None
        self.collided_with: str | None = None
        self.observation: Observation | None = None
        self._observe()

    @property
    def goal(self) -> np.ndarray:
        """The target's position now (2,)."""
        return self._goals[self.steps]

    def sense(self) -> Scan:
        """The lidar's reading at the current pose and time (drawing its noise)."""
        prims = self.scenario.world.primitives(self.steps * self.dt)
        return self.lidar.read(
            self.pose, prims.circles, prims.segments, self._noise, self.scenario.world.grid
        )

    def _observe(self) -> None:
        """Arrival check, step limit, then the scan and the observation of this step."""
        k = self.steps
        goal = self._goals[k]
        if _arrived(self.pose, goal, self.scenario.goal.tolerance):
            self.status = "reached"
        elif k == self.max_steps:
            self.status = "timeout"
        if self.status is not None:
            self.observation = None
            return
        started = time.perf_counter()
        scan = self.sense()
        self._sense_seconds[k] = time.perf_counter() - started
        if self._scans is not None:
            self._scans[k] = scan.ranges
        self.observation = Observation(
            pose=self.pose.copy(), goal=goal.copy(), scan=scan, time=k * self.dt
        )

    def step(self, action: Any) -> str | None:
        """Apply ``action`` (with ``speed``, ``turn_rate`` and optionally ``unreachable``,
        as :class:`~wolfnav.planners.base.Action`) for one control step; the status after it
        (None: still running)."""
        if self.status is not None:
            raise WolfnavError(f"the episode has ended ({self.status}); start a new one")
        if getattr(action, "unreachable", False):
            self.status = "unreachable"
            self.observation = None
            return self.status
        speed, turn_rate = float(action.speed), float(action.turn_rate)
        if not (math.isfinite(speed) and math.isfinite(turn_rate)):
            raise WolfnavError(f"{self.driver} returned a non-finite action {action}")
        scenario, radius = self.scenario, self.scenario.robot.radius
        world = scenario.world
        steps = self.steps + 1
        t_next = steps * self.dt
        pose, static_gap, stuck = move_and_check(
            self.pose, speed, turn_rate, self._motion, self._trajectory, steps, self._shapes,
            self._stuck_rule,
        )  # fmt: skip
        if world.grid is not None:
            static_gap = min(static_gap, float(world.grid.distance(pose[None, :2])[0]) - radius)
        moving_gap = world.moving_gap(pose[:2], t_next)
        fixed = self._fixed_goal
        self._goals[steps] = scenario.goal.position_at(t_next) if fixed is None else fixed
        moving_gap -= radius
        self._clearances[steps] = min(static_gap, moving_gap)
        self.pose, self.steps = pose, steps
        if static_gap < 0 or moving_gap < 0:  # the first contact of any kind ends it
            self.status = "collision"
            self.collided_with = "static" if static_gap < 0 else "moving"
        elif stuck:
            self.status = "stuck"
        if self.status is not None:
            self.observation = None
        else:
            self._observe()
        return self.status

    @property
    def trajectory(self) -> np.ndarray:
        """The poses (x, y, heading) so far, (steps + 1, 3), a view."""
        return self._trajectory[: self.steps + 1]

    @property
    def goal_trajectory(self) -> np.ndarray:
        """The target's positions so far, (steps + 1, 2), a view."""
        return self._goals[: self.steps + 1]

    @property
    def sense_seconds(self) -> np.ndarray:
        """Wall time of each step's scan, (steps,), a view."""
        return self._sense_seconds[: self.steps]

    @property
    def scans(self) -> np.ndarray | None:
        """Every scan's ranges so far, when recorded: (steps, beams) once the episode
        ended, one more row (the current observation's) while it runs."""
        if self._scans is None:
            return None
        return self._scans[: self.steps + (self.observation is not None)]

    def metrics(self, best: OraclePath | None, plan_seconds: np.ndarray) -> Metrics:
        """The episode's metrics so far (status ``running`` before it ended), with ``best``
        the oracle's path to the target's last position (None: no yardstick) and
        ``plan_seconds`` each step's planning time."""
        trajectory, scenario, steps = self.trajectory, self.scenario, self.steps
        length = path_length(trajectory)
        optimal = math.nan
        if best is not None and best.reachable:
            optimal = max(best.length - scenario.goal.tolerance, 0.0)
        status = "running" if self.status is None else self.status
        ratio = length / optimal if status == "reached" and optimal > 0 else math.nan
        return Metrics(
            status=status,
            path_length=length,
            steps=steps,
            sim_time=steps * self.dt,
            collisions=int(status == "collision"),
            collided_with=self.collided_with,
            min_clearance=float(self._clearances[: steps + 1].min()),
            total_turn=total_turn(trajectory),
            plan_ms_median=percentile_ms(plan_seconds, 50),
            plan_ms_p99=percentile_ms(plan_seconds, 99),
            optimal_length=optimal,
            length_ratio=ratio,
            final_distance=float(np.linalg.norm(trajectory[-1, :2] - self.goal)),
            dithering=retrace_share(trajectory, scenario.robot.radius),
            scen_optimal_length=scenario.scen_optimal_length,
        )
