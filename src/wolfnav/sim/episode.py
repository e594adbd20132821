"""The episode loop: sense, plan, move, check, until reached, collision, unreachable,
timeout or stuck.

An episode ends at the robot's first contact with anything, a static obstacle, a wall or a
moving obstacle (status ``collision``, as in BARN and CrowdNav): reaching the target counts
only without contact. It ends ``unreachable`` when the planner's memory proves that no path
to the target exists (``Action.unreachable``, :mod:`wolfnav.planners.reachability`).

Only this loop and the metrics see the world's obstacles; the robot's motion, its collision
check against the static shapes and walls, and the stuck rule of one step are one compiled
call (:func:`move_and_check`). The planner gets an
:class:`~wolfnav.planners.base.Observation`. Random draws come from two streams spawned
from the seed (sensor noise, planner), so the same scenario, planner and seed give the
same trajectory bit for bit, and turning sensor noise on does not change the planner's
draws.
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from wolfnav import __version__
from wolfnav._jit import jit
from wolfnav.errors import ParameterError, ScenarioError, WolfnavError
from wolfnav.planners import Observation, Planner, PlannerSpec, make
from wolfnav.planners.grid_oracle import grid_shortest_path
from wolfnav.planners.oracle import OraclePath, shortest_path
from wolfnav.robot.kinematics import Unicycle, unicycle_step
from wolfnav.sensing.lidar import Lidar
from wolfnav.sim.metrics import Metrics, path_length, percentile_ms, retrace_share, total_turn
from wolfnav.world import Scenario, load_scenario
from wolfnav.world._util import as_count
from wolfnav.world.geometry import signed_distance_loops
from wolfnav.world.specs import MAX_STEPS, goal_leaves_bounds


@dataclass(frozen=True)
class EpisodeResult:
    """Everything one episode produced: the trajectory, timings, metrics, what was sensed.

    ``params`` are the parameters given to the planner's constructor; ``planner_params``
    every parameter the planner ran with (:meth:`~wolfnav.planners.base.Planner.params`
    under this episode's spec: defaults included, those derived from the robot, sensor or
    map as derived), None for a planner that is not a :class:`Planner`.
    ``used_seed`` is False when the episode drew nothing from either of its random streams
    (no sensor noise, and the planner neither drew from its generator nor spawned one from
    it): the seed then reached nothing, and every other seed gives this episode bit for bit.
    """

    scenario: Scenario
    planner: str
    seed: int
    metrics: Metrics
    trajectory: np.ndarray
    times: np.ndarray
    goal_trajectory: np.ndarray
    plan_seconds: np.ndarray
    sense_seconds: np.ndarray
    sensed_points: np.ndarray
    oracle: OraclePath | None
    scans: np.ndarray | None = None
    params: dict[str, Any] = field(default_factory=dict)
    used_seed: bool = True
    planner_params: dict[str, Any] | None = None

    @property
    def status(self) -> str:
        """How the episode ended: reached, collision, unreachable, timeout or stuck."""
        return self.metrics.status

    def to_dict(self) -> dict[str, Any]:
        """The JSON contract: scenario, planner, the parameters it ran with, seed, wolfnav's
        version and every metric."""
        return {
            "scenario": self.scenario.name,
            "planner": self.planner,
            "planner_params": self.planner_params,
            "seed": self.seed,
            "wolfnav_version": __version__,
            **self.metrics.to_dict(),
        }


_ORACLE_CACHE: dict[tuple[int, float, float], tuple[Scenario, OraclePath | None]] = {}


def oracle_path(scenario: Scenario, goal: np.ndarray) -> OraclePath | None:
    """The full-knowledge shortest path from the start to ``goal`` (None if undefined).

    A world with an occupancy grid uses the grid oracle (its cells grown like the shapes;
    see :mod:`wolfnav.planners.grid_oracle`), with the static shapes if there are any.
    """
    key = (id(scenario), float(goal[0]), float(goal[1]))
    cached = _ORACLE_CACHE.get(key)
    if cached is not None and cached[0] is scenario:
        return cached[1]
    world = scenario.world
    try:
        result: OraclePath | None
        if world.grid is not None:
            result = grid_shortest_path(
                world.grid,
                scenario.robot.start,
                goal,
                radius=scenario.robot.radius,
                shapes=world.static_shapely(),
            )
        else:
            result = shortest_path(
                world.static_shapely(),
                scenario.robot.start,
                goal,
                radius=scenario.robot.radius,
                bounds=world.bounds,
            )
    except WolfnavError:
        result = None
    if len(_ORACLE_CACHE) > 256:
        _ORACLE_CACHE.clear()
    _ORACLE_CACHE[key] = (scenario, result)
    return result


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


def _params_of(agent: Any, spec: PlannerSpec) -> dict[str, Any] | None:
    """``agent.params(spec)``, every parameter a :class:`Planner` runs with; None for another
    object (any object with ``reset`` and ``act`` may drive an episode)."""
    return agent.params(spec) if isinstance(agent, Planner) else None


def simulate(
    scenario: Scenario | str,
    planner: str | Planner = "mgwo",
    seed: int = 0,
    *,
    max_steps: int | None = None,
    record_scans: bool = False,
    oracle: bool = True,
    **params: Any,
) -> EpisodeResult:
    """Run one episode and measure it.

    ``scenario`` is a :class:`Scenario`, a built-in name or a path; ``planner`` a name
    from :func:`wolfnav.planners.available` (``params`` go to its constructor) or a
    :class:`Planner`. ``max_steps`` overrides the scenario's; ``record_scans`` keeps every
    scan's ranges for animations; ``oracle=False`` skips the shortest-path yardstick.
    """
    if not isinstance(scenario, Scenario):
        scenario = load_scenario(scenario)
    if isinstance(seed, bool) or not isinstance(seed, int | np.integer) or seed < 0:
        raise ParameterError(f"seed must be a non-negative integer, got {seed!r}")
    if isinstance(planner, str):
        name = planner
        agent = make(planner, **params)
    elif not (
        callable(getattr(planner, "reset", None)) and callable(getattr(planner, "act", None))
    ):
        raise ParameterError(
            f"planner must be a name from wolfnav.planners.available() or a Planner, "
            f"got {type(planner).__name__}"
        )
    else:
        if params:
            raise ParameterError("planner parameters go to make(); pass a name to use them")
        agent = planner
        name = getattr(planner, "name", type(planner).__name__)
    sim = scenario.sim
    steps_cap = sim.max_steps if max_steps is None else as_count(max_steps, "max_steps", MAX_STEPS)
    if steps_cap != sim.max_steps:
        why = goal_leaves_bounds(scenario, steps_cap)
        if why is not None:
            raise ScenarioError(f"{scenario.source or scenario.name}: goal.motion: {why}")

    noise_seq, planner_seq = np.random.SeedSequence(int(seed)).spawn(2)
    noise_rng = np.random.default_rng(noise_seq)
    robot = scenario.robot
    body = Unicycle(robot.radius, robot.max_speed, robot.max_turn_rate)
    sensor = scenario.sensor
    lidar = Lidar(sensor.range, sensor.fov, sensor.beams, sensor.noise_std)
    world = scenario.world
    planner_rng = np.random.default_rng(planner_seq)
    planner_state = planner_rng.bit_generator.state
    spec = planner_spec(scenario)
    planner_params = _params_of(agent, spec)
    agent.reset(spec, planner_rng)

    dt = sim.dt
    pose = np.array([robot.start[0], robot.start[1], robot.heading], dtype=float)
    trajectory = np.empty((steps_cap + 1, 3))
    goals = np.empty((steps_cap + 1, 2))
    clearances = np.empty(steps_cap + 1)
    plan_seconds = np.empty(steps_cap)
    sense_seconds = np.empty(steps_cap)
    scans = np.empty((steps_cap, sensor.beams)) if record_scans else None
    trajectory[0] = pose
    goals[0] = scenario.goal.position_at(0.0)
    # A static target's position_at is the same sum at every time: computed once.
    fixed_goal = goals[0].copy() if scenario.goal.motion.is_static else None
    tolerance = scenario.goal.tolerance
    clearances[0] = world.clearance(pose[None, :2], 0.0)[0] - robot.radius
    window = max(1, round(sim.stuck_window / dt))
    status = "timeout"
    collided_with: str | None = None
    steps = 0
    noise = noise_rng if sensor.noise_std > 0 else None
    shapes = world.static_distance_inputs()
    grid = world.grid
    motion = (body.max_speed, body.max_turn_rate, dt, robot.radius)
    stuck_rule = (window, sim.stuck_progress)
    for k in range(steps_cap):
        t = k * dt
        goal = goals[k]
        if _arrived(pose, goal, tolerance):
            status = "reached"
            break
        prims = world.primitives(t)
        started = time.perf_counter()
        scan = lidar.read(pose, prims.circles, prims.segments, noise, world.grid)
        sense_seconds[k] = time.perf_counter() - started
        if scans is not None:
            scans[k] = scan.ranges
        obs = Observation(pose=pose.copy(), goal=goal.copy(), scan=scan, time=t)
        started = time.perf_counter()
        action = agent.act(obs)
        plan_seconds[k] = time.perf_counter() - started
        if getattr(action, "unreachable", False):
            status = "unreachable"
            break
        speed, turn_rate = float(action.speed), float(action.turn_rate)
        if not (math.isfinite(speed) and math.isfinite(turn_rate)):
            raise WolfnavError(f"planner {name!r} returned a non-finite action {action}")
        steps = k + 1
        t_next = steps * dt
        pose, static_gap, stuck = move_and_check(
            pose, speed, turn_rate, motion, trajectory, steps, shapes, stuck_rule
        )
        if grid is not None:
            static_gap = min(static_gap, float(grid.distance(pose[None, :2])[0]) - robot.radius)
        moving_gap = world.moving_gap(pose[:2], t_next)
        goals[steps] = scenario.goal.position_at(t_next) if fixed_goal is None else fixed_goal
        moving_gap -= robot.radius
        clearances[steps] = min(static_gap, moving_gap)
        if static_gap < 0 or moving_gap < 0:  # the first contact of any kind ends it
            status = "collision"
            collided_with = "static" if static_gap < 0 else "moving"
            break
        if stuck:
            status = "stuck"
            break
    else:
        if _arrived(pose, goals[steps], tolerance):
            status = "reached"

    trajectory = trajectory[: steps + 1]
    goals = goals[: steps + 1]
    plan_seconds = plan_seconds[:steps]
    sense_seconds = sense_seconds[:steps]
    final_goal = goals[-1]
    best = oracle_path(scenario, final_goal) if oracle else None
    length = path_length(trajectory)
    optimal = math.nan
    if best is not None and best.reachable:
        optimal = max(best.length - scenario.goal.tolerance, 0.0)
    ratio = length / optimal if status == "reached" and optimal > 0 else math.nan
    metrics = Metrics(
        status=status,
        path_length=length,
        steps=steps,
        sim_time=steps * dt,
        collisions=int(status == "collision"),
        collided_with=collided_with,
        min_clearance=float(clearances[: steps + 1].min()),
        total_turn=total_turn(trajectory),
        plan_ms_median=percentile_ms(plan_seconds, 50),
        plan_ms_p99=percentile_ms(plan_seconds, 99),
        optimal_length=optimal,
        length_ratio=ratio,
        final_distance=float(np.linalg.norm(trajectory[-1, :2] - final_goal)),
        dithering=retrace_share(trajectory, scenario.robot.radius),
        scen_optimal_length=scenario.scen_optimal_length,
    )
    return EpisodeResult(
        scenario=scenario,
        planner=name,
        seed=int(seed),
        metrics=metrics,
        trajectory=trajectory,
        times=np.arange(steps + 1) * dt,
        goal_trajectory=goals,
        plan_seconds=plan_seconds,
        sense_seconds=sense_seconds,
        sensed_points=agent.sensed_points(),
        oracle=best,
        scans=None if scans is None else scans[:steps],
        params=dict(params),
        planner_params=planner_params,
        used_seed=sensor.noise_std > 0
        or planner_seq.n_children_spawned > 0
        or planner_rng.bit_generator.state != planner_state,
    )
