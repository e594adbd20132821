"""The swarm planner: the paper's online method (§3, Figure 5) with any optimizer of ours.

Every control step has two phases.

1. **Sensing.** The scan is split by :class:`~wolfnav.sensing.tracking.MotionTracker`
   into static hits, folded into the :class:`~wolfnav.sensing.memory.OccupancyMemory`, and
   moving points with estimated velocities.
2. **Path calculation.** A pack of ``n_agents`` searches the next heading ``phi`` (and,
   with ``decide_speed``, a speed factor ``s`` in [-1, 1]) minimising eq (5)::

       cost = alpha_goal * G(p') + alpha_obstacle / dRO(p') + alpha_turn * |turn(phi)|

   with ``p' = p + s * lookahead * (cos phi, sin phi)`` (eqs 1-2 over the look-ahead
   distance), ``dRO`` the clearance of ``p'`` (distance to the nearest sensed point minus
   the robot radius), and ``turn`` the heading change. The paper's ``alpha3 * theta``
   (eq 6) is read as this turning penalty, which is what its text says it is for. A move
   whose swept disc comes within ``safety_margin`` of a remembered static point, or of a
   moving point at its predicted position, is infeasible: it costs a penalty plus its cost
   and violation, so the pack is still pulled towards feasibility. The penalty is
   ``INFEASIBLE`` (1000), or twice the largest cost a feasible move can have when that is
   more (a cost-to-go over a thousand metres, on a large map). Eq (5) is
   :func:`wolfnav.planners.eq5.eq5_costs`.

   ``G`` is the straight-line distance to the target (``goal_metric="euclidean"``, eq 3,
   the paper as written: a potential field with local minima) or the cost-to-go over
   the memory (``"geodesic"``, default; see :mod:`wolfnav.planners.geodesic`).

The robot then turns towards ``phi`` within its turn-rate limit and drives at a speed
scaled by how well it is aligned. When no candidate is feasible it tries shorter moves,
then backs off ("negative velocity" in the paper) away from the nearest point, and
otherwise stops: it never drives into a sensed obstacle.

With one of wolfnav's optimizers the path calculation is one compiled call
(:mod:`wolfnav.planners.swarm_step`); any other object with the same ``minimize`` is called
with eq (5) wrapped as a Python function of the pack.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Mapping
from typing import Any

import numpy as np

from wolfnav import optim
from wolfnav.errors import ParameterError
from wolfnav.optim.base import CHUNK_DOUBLES
from wolfnav.planners.base import Action, Observation, Planner, PlannerSpec
from wolfnav.planners.eq5 import INFEASIBLE, Eq5Terms, eq5_costs_of, eq5_fields, moving_near
from wolfnav.planners.geodesic import CostToGo
from wolfnav.planners.params import non_negative, optional_non_negative, positive
from wolfnav.planners.reachability import Unreachability
from wolfnav.planners.sensed import (
    length_unit,
    make_tracker,
    memory_for,
    moves_clear_of,
    passage_margin,
    sensing_params,
)
from wolfnav.planners.swarm_step import (
    SETTINGS,
    command,
    plan_apso,
    plan_gwo,
    plan_pso,
    plan_wdo,
    search_box,
)

__all__ = ["GOAL_METRICS", "INFEASIBLE", "SwarmPlanner"]

GOAL_METRICS = ("geodesic", "euclidean")


def _schedule(opt: Any, T: int) -> Any:
    """A GWO variant's table of ``a`` and the leader weights over ``T`` updates."""
    return opt.schedule(T)


def _rates(opt: Any, T: int) -> Any:
    """A PSO, APSO or WDO optimizer's constant rates (``T`` is not needed)."""
    return opt.rates()


# wolfnav's optimizers (exactly these classes: a subclass may change anything and is called
# through its minimize): the compiled path calculation and what it needs of the optimizer.
_PLANS: dict[type, tuple[Callable[..., Any], Callable[[Any, int], Any]]] = {
    optim.GWO: (plan_gwo, _schedule),
    optim.MGWOA: (plan_gwo, _schedule),
    optim.MGWOW: (plan_gwo, _schedule),
    optim.MGWO: (plan_gwo, _schedule),
    optim.PSO: (plan_pso, _rates),
    optim.APSO: (plan_apso, _rates),
    optim.WDO: (plan_wdo, _rates),
}
_NO_BEST = np.empty(0)


def _advances(p: np.ndarray, carrot: np.ndarray, x: np.ndarray, lookahead: float) -> bool:
    """Whether the move ``x`` (heading, optional speed factor) over ``lookahead`` from ``p``
    ends closer to ``carrot`` than ``p`` is."""
    reach = lookahead * (float(x[1]) if x.shape[0] > 1 else 1.0)
    ex = p[0] + reach * math.cos(float(x[0]))
    ey = p[1] + reach * math.sin(float(x[0]))
    now = math.hypot(carrot[0] - p[0], carrot[1] - p[1])
    return math.hypot(carrot[0] - ex, carrot[1] - ey) < now


class SwarmPlanner(Planner):
    """Online planner that runs a population optimizer on eq (5) every control step.

    Parameters
    ----------
    optimizer:
        Name of a :mod:`wolfnav.optim` optimizer (``mgwo``, ``gwo``, ``mgwo-a``, ``mgwo-w``,
        ``pso``, ``apso``, ``wdo``) or an optimizer object with the same ``minimize``.
    goal_metric:
        ``"geodesic"`` (default) or ``"euclidean"`` (eq 3 as the paper writes it).
    n_agents, n_iter:
        The pack size and iterations per control step; Table 1's 10 and 10 by default.
    alpha_goal, alpha_obstacle, alpha_turn:
        The weights alpha1, alpha2, alpha3 of eq (5), per metre, metre and radian; by
        default 1, 0.05 u^2 and 0.05 u with u the length unit (1 m, or a map's resolution:
        then the minimiser of eq (5) is the same in cells at any resolution).
    lookahead:
        Distance (m) of the candidate point ``p'``; default twice the robot radius, at
        least five control steps of travel.
    safety_margin:
        Clearance (m) a move must keep from every sensed point;
        default 0.1 x radius + 0.05 x unit (1 m; on a map, its resolution).
    horizon:
        Seconds over which moving points are extrapolated for the feasibility test;
        default the time to drive ``lookahead`` at full speed.
    decide_speed:
        Also optimise a speed factor in [-1, 1] (second decision variable).
    cell_size:
        Memory grid cell (m); default half the radius, coarsened so the grid has at most
        40 000 cells.
    optimizer_params:
        Keyword arguments for the optimizer's constructor.
    """

    def __init__(
        self,
        optimizer: str | Any = "mgwo",
        *,
        goal_metric: str = "geodesic",
        n_agents: int = 10,
        n_iter: int = 10,
        alpha_goal: float = 1.0,
        alpha_obstacle: float | None = None,
        alpha_turn: float | None = None,
        lookahead: float | None = None,
        safety_margin: float | None = None,
        horizon: float | None = None,
        decide_speed: bool = False,
        cell_size: float | None = None,
        optimizer_params: dict[str, Any] | None = None,
    ) -> None:
        if goal_metric not in GOAL_METRICS:
            raise ParameterError(
                f"goal_metric must be one of {', '.join(GOAL_METRICS)}, got {goal_metric!r}"
            )
        if isinstance(optimizer, str):
            if optimizer_params is not None and not isinstance(optimizer_params, Mapping):
                raise ParameterError(
                    "optimizer_params must be a mapping of the optimizer's keyword arguments "
                    f"(e.g. {{k: 3}}), got {optimizer_params!r}"
                )
            self.optimizer = optim.make(optimizer, **(optimizer_params or {}))
            self.optimizer_name = optimizer
        else:
            if not callable(getattr(optimizer, "minimize", None)):
                raise ParameterError("optimizer must be a name or have a minimize() method")
            self.optimizer = optimizer
            self.optimizer_name = type(optimizer).__name__
        # What the optimizer was made with, its defaults included (an object of another
        # library: its own params() if it has one).
        resolved = getattr(self.optimizer, "params", None)
        self.optimizer_params = dict(resolved()) if callable(resolved) else {}
        # The optimizer's own lower bound (GWO's pack needs alpha, beta and delta), checked
        # here so that a bad value fails when the planner is made, not in every episode.
        least = max(1, int(getattr(self.optimizer, "min_agents", 1)))
        for name, value, low in (("n_agents", n_agents, least), ("n_iter", n_iter, 1)):
            if isinstance(value, bool) or not isinstance(value, int | np.integer) or value < low:
                why = getattr(self.optimizer, "_min_agents_why", "") if name == "n_agents" else ""
                raise ParameterError(f"{name} must be an integer >= {low}{why}, got {value!r}")
        self.goal_metric = goal_metric
        self.n_agents = int(n_agents)
        self.n_iter = int(n_iter)
        self.alpha_goal = non_negative("alpha_goal", alpha_goal)
        self.alpha_obstacle = optional_non_negative("alpha_obstacle", alpha_obstacle)
        self.alpha_turn = optional_non_negative("alpha_turn", alpha_turn)
        self.lookahead = None if lookahead is None else positive("lookahead", lookahead)
        self.safety_margin = (
            None if safety_margin is None else non_negative("safety_margin", safety_margin)
        )
        self.horizon = None if horizon is None else positive("horizon", horizon)
        if not isinstance(decide_speed, bool | np.bool_):
            raise ParameterError(f"decide_speed must be true or false, got {decide_speed!r}")
        self.decide_speed = bool(decide_speed)
        self.cell_size = None if cell_size is None else positive("cell_size", cell_size)
        self.name = f"swarm-{self.optimizer_name}"

    def params(self, spec: PlannerSpec | None = None) -> dict[str, Any]:
        """As :meth:`Planner.params`, with the optimizer by its name (the class name for an
        object) and ``optimizer_params`` its resolved hyper-parameters."""
        return {**super().params(spec), "optimizer": self.optimizer_name}

    def _resolve(self, spec: PlannerSpec) -> dict[str, Any]:
        """The look-ahead, margin, horizon, eq (5) weights and memory cell under ``spec``."""
        step = spec.max_speed * spec.dt
        lookahead = float(self.lookahead or max(2 * spec.radius, 5 * step))
        unit = length_unit(spec)
        return {
            **sensing_params(spec, self.safety_margin, self.cell_size),
            "lookahead": lookahead,
            "horizon": float(self.horizon or lookahead / spec.max_speed),
            "alpha_obstacle": float(
                0.05 * unit**2 if self.alpha_obstacle is None else self.alpha_obstacle
            ),
            "alpha_turn": float(0.05 * unit if self.alpha_turn is None else self.alpha_turn),
        }

    def reset(self, spec: PlannerSpec, rng: np.random.Generator) -> None:
        """Start an episode: empty memory, no tracks, no warm start."""
        self.spec = spec
        self.rng = rng
        used = self._resolve(spec)
        self._lookahead = used["lookahead"]
        self._shortest = max(spec.radius, spec.max_speed * spec.dt)  # the capped look-ahead's floor
        self._least = 2 * spec.max_speed * spec.dt
        self._margin = used["safety_margin"]
        self._passage_margin = passage_margin(spec, self._margin)
        self.memory = memory_for(spec, used["cell_size"], spec.radius + self._margin)
        self.last_carrot = None
        self._horizon = used["horizon"]
        self.tracker = make_tracker(spec)
        # The euclidean goal term has no search of its own: it asks for the proof each
        # period, on the memory's cells (the finer ones cost 16 times the pass).
        self.verdict = Unreachability(spec, refine=self.goal_metric == "geodesic")
        self._alpha_obstacle = used["alpha_obstacle"]
        self._alpha_turn = used["alpha_turn"]
        # The cost-to-go is the geodesic goal term's; the Euclidean one needs none.
        self.field = (
            CostToGo(
                self.memory,
                lookahead=spec.sensor_range,
                clearance=spec.radius + self._passage_margin,
            )
            if self.goal_metric == "geodesic"
            else None
        )
        self._best: np.ndarray | None = None
        self._reach = float(self._lookahead + spec.radius + self._margin)
        self._d = 2 if self.decide_speed else 1
        self._infeasible = INFEASIBLE
        settings = np.zeros(1, dtype=SETTINGS)
        for name, value in (
            ("lookahead", self._lookahead),
            ("alpha_goal", self.alpha_goal),
            ("alpha_obstacle", self._alpha_obstacle),
            ("alpha_turn", self._alpha_turn),
            ("radius", spec.radius),
            ("margin", self._margin),
            ("reach", self._reach),
            ("horizon", self._horizon),
            ("max_turn_rate", spec.max_turn_rate),
            ("dt", spec.dt),
            ("max_speed", spec.max_speed),
            ("n_dims", self._d),
        ):
            settings[name] = value
        self.settings = settings

    def sensed_points(self) -> np.ndarray:
        """Every obstacle point in the memory, (k, 2)."""
        return self.memory.occupied_points()

    def act(self, obs: Observation) -> Action:
        """One control step: sense, update memory, optimise eq (5), command the robot."""
        pose = np.asarray(obs.pose, dtype=float)
        p = pose[:2]
        goal = np.asarray(obs.goal, dtype=float)
        tracked = self.tracker.update_and_fold(obs.scan, self.memory, obs.time)
        carrot, carrot_cost = goal, 0.0
        detour = False
        if self.goal_metric == "geodesic":
            carrot, carrot_cost = self.field.carrot(p, goal)
            if not math.isfinite(carrot_cost):  # the proof, or the relaxed route
                seen = obs.scan.points()[tracked.static[obs.scan.hits]]
                if self.verdict.claim(self.memory, p, goal, obs.time, seen):
                    return Action(0.0, 0.0, unreachable=True)
                route = self.verdict.detour(self.memory, p, goal)
                carrot, carrot_cost = (goal, 0.0) if route is None else route
                detour = route is not None
        elif self.verdict.claim(
            self.memory, p, goal, obs.time, obs.scan.points()[tracked.static[obs.scan.hits]]
        ):
            return Action(0.0, 0.0, unreachable=True)
        self.last_carrot = carrot
        carrot = np.asarray(carrot, dtype=float)
        # A move longer than the way to the carrot runs, at a corner, into the wall beyond
        # it: the look-ahead is at most that far, but the robot's radius (shorter moves
        # stalled apso and mgwo-w at the paper's narrow passage, 1 of 30 seeds each).
        to_carrot = math.hypot(carrot[0] - p[0], carrot[1] - p[1])
        self.settings["lookahead"] = max(min(self._lookahead, to_carrot), self._shortest)
        # Through a passage that only the relaxed route opens, and on the way out of a
        # blocked cell (chosen to keep the passage's clearance), the margin is the passage's
        # (as D* Lite's): with the whole margin a passage narrower than the diameter plus
        # twice the margin could be neither passed nor proved closed.
        inside = self.field is not None and self.memory.cell_blocked(self.memory.flat_of(p))
        self.settings["margin"] = self._passage_margin if detour or inside else self._margin
        # The memory keeps one point per cell; the current scan is denser near the robot
        # (where corners matter), so both are used for the clearance test.
        reach = self._reach
        static_pts = self.memory.obstacles_near_scan(
            p, reach, reach**2, obs.scan, tracked.static, reach
        )
        sensed = (pose, carrot, float(carrot_cost), static_pts)
        sensed += (tracked.moving_points, tracked.moving_velocities)
        best = self._best if self._best is not None else _NO_BEST
        # In a tight spot every move of the whole look-ahead either collides or leads away
        # from the carrot (at a corridor's corner): the look-ahead is halved, down to two
        # steps, until the best move is feasible and gets closer to the carrot; when none
        # does, the first feasible move is taken.
        lookahead = float(self.settings["lookahead"][0])
        first = None
        while True:
            x, action, terms = self._solve(pose, sensed, best)
            if action is not None and _advances(p, carrot, x, lookahead):
                break
            if first is None and action is not None:
                first = (x, action)
            if lookahead * 0.5 < self._least:
                if first is not None:
                    x, action = first
                break
            lookahead *= 0.5
            self.settings["lookahead"] = lookahead
        if action is not None:
            self._best = x
            return action
        self._best = None
        if terms is None:  # the compiled run found no feasible move: its terms, for the fallback
            terms = Eq5Terms(*eq5_fields(*sensed, self.settings))
        moving_pts, _ = moving_near(
            tracked.moving_points, tracked.moving_velocities, pose, self._reach, self._horizon
        )
        return self._fallback(pose, self._cost_function(terms), self._near(sensed), moving_pts)

    def _solve(
        self, pose: np.ndarray, sensed: tuple, best: np.ndarray
    ) -> tuple[np.ndarray, Action | None, Eq5Terms | None]:
        """One path calculation on eq (5) at the current look-ahead: the best move, the
        command when it is feasible (else None) and, from ``minimize``, the terms. Sets
        ``_infeasible`` to this step's penalty."""
        plan = _PLANS.get(type(self.optimizer))
        # Anything the compiled run does not check (a non-finite heading, a pack set too
        # small after reset, another kind of generator, a warm start of another size) goes
        # to minimize, which says what is wrong; so does a run that minimize would draw in
        # chunks (more than CHUNK_DOUBLES uniforms), so that both draw the same numbers.
        usable = type(self.rng) is np.random.Generator and math.isfinite(pose[2])
        usable = usable and best.shape[0] in (0, self._d)
        usable = usable and plan is not None and self.n_agents >= self.optimizer.min_agents
        if usable:
            head, per_iter = self.optimizer.draws(self.n_agents, self._d)
            usable = self.n_iter <= CHUNK_DOUBLES // max(per_iter, 1)
        if usable:
            entry, params = plan
            u = self.rng.random(head + per_iter * self.n_iter)
            x, fun, penalty, speed, turn_rate = entry(
                sensed, best, u, head, params(self.optimizer, self.n_iter), self.settings
            )
            self._infeasible = penalty
            return x, Action(speed=speed, turn_rate=turn_rate) if fun < penalty else None, None
        terms = Eq5Terms(*eq5_fields(*sensed, self.settings))
        self._infeasible = terms.penalty
        lo, hi, x0 = search_box(pose[2], best, self.settings)
        res = self.optimizer.minimize(
            self._cost_function(terms),
            lo,
            hi,
            n_agents=self.n_agents,
            n_iter=self.n_iter,
            rng=self.rng,
            x0=x0 if x0.shape[0] else None,
        )
        x = np.asarray(res.x, dtype=float)
        if not res.fun < terms.penalty:
            return x, None, terms
        factor = float(x[1]) if self.decide_speed else 1.0
        return x, self._command(pose, float(x[0]), factor, self._near(sensed)), terms

    @staticmethod
    def _cost_function(terms: Eq5Terms) -> Callable[[np.ndarray], np.ndarray]:
        """Eq (5) for this control step's ``terms`` as a Python function of the pack."""

        fields = tuple(terms)

        def cost(X: np.ndarray) -> np.ndarray:
            X = np.ascontiguousarray(X, dtype=float)
            out = np.empty(X.shape[0])
            eq5_costs_of(X, fields, out)
            return out

        return cost

    @staticmethod
    def _near(sensed: tuple) -> np.ndarray:
        """Every point sensed now, static and moving (where it is): what a step is checked
        against (:func:`~wolfnav.planners.swarm_step.finish`)."""
        return np.concatenate([sensed[3], sensed[4]])

    def _command(self, pose: np.ndarray, phi: float, factor: float, near: np.ndarray) -> Action:
        """Turn towards ``phi`` and drive, slower when misaligned; stop if the step comes
        too close to a point of ``near``."""
        speed, turn_rate = command(pose, phi, factor, near, self.settings)
        return Action(speed=speed, turn_rate=turn_rate)

    def _fallback(
        self,
        pose: np.ndarray,
        f: Callable[[np.ndarray], np.ndarray],
        near: np.ndarray,
        moving_pts: np.ndarray,
    ) -> Action:
        """No feasible candidate: shorter moves, then backing off (checked against the
        points sensed now, ``near``), then stopping."""
        headings = pose[2] + np.linspace(-math.pi, math.pi, 32, endpoint=False)
        for factor in (0.5, 0.25):
            x = np.column_stack([headings, np.full(headings.size, factor)])
            costs = f(x)
            best = int(np.argmin(costs))
            if costs[best] < self._infeasible:
                return self._command(pose, float(headings[best]), factor, near)
        points = np.concatenate([near, moving_pts]) if moving_pts.size else near
        if points.shape[0]:
            nearest = points[np.argmin(np.linalg.norm(points - pose[:2], axis=1))]
            away = nearest - pose[:2]
            ahead = math.cos(math.atan2(away[1], away[0]) - pose[2]) > 0
            if ahead:
                back = pose[:2] - self.spec.max_speed * self.spec.dt * np.array(
                    [math.cos(pose[2]), math.sin(pose[2])]
                )
                limit = self.spec.radius + 0.5 * self._margin
                if moves_clear_of(pose[:2], back.reshape(1, 2), near, limit)[0]:
                    return Action(speed=-self.spec.max_speed, turn_rate=0.0)
        return Action(speed=0.0, turn_rate=0.0)
