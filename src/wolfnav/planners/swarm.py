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
   more (a cost-to-go over a thousand metres, on a large map).

   ``G`` is the straight-line distance to the target (``goal_metric="euclidean"``, eq 3,
   the paper as written: a potential field with local minima) or the cost-to-go over
   the memory (``"geodesic"``, default; see :mod:`wolfnav.planners.geodesic`).

The robot then turns towards ``phi`` within its turn-rate limit and drives at a speed
scaled by how well it is aligned. When no candidate is feasible it tries shorter moves,
then backs off ("negative velocity" in the paper) away from the nearest point, and
otherwise stops: it never drives into a sensed obstacle.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Mapping
from typing import Any, NamedTuple

import numpy as np

from wolfnav import optim
from wolfnav._jit import LAZY, resolve
from wolfnav.errors import ParameterError
from wolfnav.optim.base import RunSpec
from wolfnav.planners import cost_kernel
from wolfnav.planners.base import Action, Observation, Planner, PlannerSpec
from wolfnav.planners.command_kernel import COMMAND
from wolfnav.planners.cost_kernel import EQ5, FUSED_MAX_PACK, FUSED_MAX_POINTS
from wolfnav.planners.geodesic import CostToGo
from wolfnav.planners.params import non_negative, optional_non_negative, positive
from wolfnav.planners.sensed import (
    default_margin,
    length_unit,
    make_tracker,
    memory_for,
    segment_min_distances,
)
from wolfnav.planners.step_kernel import (  # noqa: F401 (looked up by STEP_KERNELS' names)
    APSO_EQ5_STEP,
    GWO_EQ5_STEP,
    PSO_EQ5_STEP,
    WDO_EQ5_STEP,
)
from wolfnav.planners.swarm_kernel import (
    APSO_EQ5,
    APSO_EQ5_RUN,
    APSO_MAX_PACK,
    GWO_EQ5,
    GWO_EQ5_RUN,
    PSO_EQ5,
    PSO_EQ5_RUN,
    WDO_EQ5,
    WDO_EQ5_RUN,
)
from wolfnav.sensing.tracking import TrackedScan

INFEASIBLE = 1.0e3
_NO_BEST = np.empty(0)  # the compiled step's warm start when there is none


class Eq5Terms(NamedTuple):
    """What eq (5) needs of one control step, once for the whole pack
    (:meth:`SwarmPlanner._eq5_terms`)."""

    heading: float
    wx: float  # the carrot relative to the robot
    wy: float
    penalty: float  # the infeasibility penalty
    rel_t: np.ndarray  # the static points relative to the robot, (2, k)
    r2: np.ndarray  # their squared distances, (k,)
    mrel_t: np.ndarray | None  # the moving points at the predicted times, (2, 3m), or None
    m2: np.ndarray  # their squared distances
    frac: np.ndarray  # the move's fraction at each prediction
    static_limit2: float  # the squared clearance limits
    moving_limit2: float


# The names of the planner's compiled steps in this module, per optimizer run hook (each
# None where not compiled), looked up every step.
STEP_KERNELS = {
    "gwo_run": "GWO_EQ5_STEP",
    "pso_run": "PSO_EQ5_STEP",
    "apso_run": "APSO_EQ5_STEP",
    "wdo_run": "WDO_EQ5_STEP",
}
_RUNS_ITS_SPEC: dict[type, bool] = {}


def _limit2(limit: float, nearest: float) -> float:
    """The squared clearance a move must keep from points whose nearest is ``nearest`` away:
    ``limit``, or just under ``nearest`` when that is closer. Squared as ``s * s``, the
    correctly rounded square the compiled step computes (``** 2`` calls the C library's
    ``pow``, which is not always)."""
    s = min(limit, nearest - 1e-9)
    return s * s


def _definer(cls: type, name: str) -> type | None:
    """The class in ``cls``'s method order that defines ``name``."""
    return next((c for c in cls.__mro__ if name in vars(c)), None)


def _runs_its_spec(cls: type) -> bool:
    """Whether optimizers of class ``cls`` run what their ``run_spec`` describes: the class
    that defines ``run_spec`` defines the ``_minimize`` in use too, and ``minimize`` is the
    base class's (cached per class)."""
    known = _RUNS_ITS_SPEC.get(cls)
    if known is None:
        owner = _definer(cls, "run_spec")
        known = (
            owner is not None
            and owner is not optim.Optimizer
            and _definer(cls, "_minimize") is owner
            and _definer(cls, "minimize") is optim.Optimizer
        )
        _RUNS_ITS_SPEC[cls] = known
    return known


# The planner's methods the compiled step stands for: a subclass that overrides one of them
# has its steps go through them (checked once per class).
_STEP_METHODS = ("_cost_function", "_eq5_terms", "_eq5_prm", "_penalty", "_command", "_step_safe")
_STEPS_COMPILED: dict[type, bool] = {}


def _steps_compiled(cls: type) -> bool:
    """Whether planners of class ``cls`` may take the compiled step: ``cls`` overrides none
    of the methods it stands for (cached per class)."""
    known = _STEPS_COMPILED.get(cls)
    if known is None:
        known = _STEPS_COMPILED[cls] = all(
            _definer(cls, name) is SwarmPlanner for name in _STEP_METHODS
        )
    return known


# The fused eq (5) kernel and its points' set-up, taken from cost_kernel at their first use
# (or set to None).
EQ5_FUSED = LAZY
EQ5_POINTS = LAZY
GOAL_METRICS = ("geodesic", "euclidean")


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

    def reset(self, spec: PlannerSpec, rng: np.random.Generator) -> None:
        """Start an episode: empty memory, no tracks, no warm start."""
        self.spec = spec
        self.rng = rng
        step = spec.max_speed * spec.dt
        # Floats (a spec's fields may be ints): the compiled step's parameter row is a
        # tuple of floats.
        self._lookahead = float(self.lookahead or max(2 * spec.radius, 5 * step))
        self._margin = float(
            self.safety_margin if self.safety_margin is not None else default_margin(spec)
        )
        self.memory = memory_for(spec, self.cell_size, spec.radius + self._margin)
        self.last_carrot = None
        self._horizon = float(self.horizon or self._lookahead / spec.max_speed)
        self.tracker = make_tracker(spec)
        unit = length_unit(spec)
        self._alpha_obstacle = float(
            0.05 * unit**2 if self.alpha_obstacle is None else self.alpha_obstacle
        )
        self._alpha_turn = float(0.05 * unit if self.alpha_turn is None else self.alpha_turn)
        # The cost-to-go is the geodesic goal term's; the Euclidean one needs none.
        self.field = (
            CostToGo(self.memory, lookahead=spec.sensor_range)
            if self.goal_metric == "geodesic"
            else None
        )
        self._best: np.ndarray | None = None
        self._stepped: np.ndarray | None = None  # the compiled step's last best point
        reach = self._lookahead + spec.radius + self._margin
        self._reach = float(reach)
        self._taus = self._horizon * np.array([1 / 3, 2 / 3, 1.0])
        # Whether the fused eq (5) kernel and its points' set-up are compiled and checked
        # here (found once per episode, the probes' answers cached).
        self._fused_ready = EQ5 is not None and all(
            resolve(value, cost_kernel, name) is not None
            for value, name in ((EQ5_FUSED, "EQ5_FUSED"), (EQ5_POINTS, "EQ5_POINTS"))
        )
        self._command_prm = np.array(
            (spec.max_turn_rate, spec.dt, spec.max_speed, spec.radius, self._margin)
        )
        self._compiled_key: tuple | None = None
        self._compiled = None

    def _compiled_for_now(self) -> tuple[RunSpec, Callable[..., Any]] | None:
        """:meth:`_compiled_run`, found again only when a setting it depends on has changed
        (the optimizer or its ``settings_version``, the pack, the iterations, the decision
        variables, the generator's type): a step does not describe the same run anew."""
        opt = self.optimizer
        key = (opt, getattr(opt, "settings_version", None), self.n_agents, self.n_iter)
        key += (self.decide_speed, type(self.rng))
        if key != self._compiled_key:
            self._compiled = self._compiled_run()
            self._compiled_key = key
        return self._compiled

    def _compiled_run(self) -> tuple[RunSpec, Callable[..., Any]] | None:
        """The optimizer's :class:`~wolfnav.optim.base.RunSpec` for the planner's settings
        as they are now and the compiled step that runs it
        (:mod:`~wolfnav.planners.step_kernel`), when :meth:`_step_compiled` can run it: the
        compiled kernels are there, the
        optimizer's class runs what its ``run_spec`` describes (a subclass that overrides
        ``minimize`` or ``_minimize`` is called as it is), the planner's class overrides
        none of the methods the compiled step stands for, the generator is a NumPy
        ``Generator`` and the pack is one the fused cost takes. Else None, and ``minimize``
        runs (and says what is wrong)."""
        if not self._fused_ready or not _runs_its_spec(type(self.optimizer)):
            return None
        if not _steps_compiled(type(self)):
            return None
        if type(self.rng) is not np.random.Generator:
            return None
        d = 2 if self.decide_speed else 1
        spec = self.optimizer.run_spec(self.n_agents, self.n_iter, d)
        if not isinstance(spec, RunSpec):
            return None
        step = globals().get(STEP_KERNELS.get(spec.hook, ""))
        most = APSO_MAX_PACK if spec.hook == "apso_run" else FUSED_MAX_PACK
        if step is None or not 2 <= self.n_agents <= most:
            return None
        return spec, step

    def sensed_points(self) -> np.ndarray:
        """Every obstacle point in the memory, (k, 2)."""
        return self.memory.occupied_points()

    def _eq5_terms(
        self,
        pose: np.ndarray,
        carrot: np.ndarray,
        carrot_cost: float,
        static_pts: np.ndarray,
        moving_pts: np.ndarray,
        moving_vel: np.ndarray,
    ) -> Eq5Terms:
        """What eq (5) needs of this control step, once for the whole pack (:class:`Eq5Terms`;
        the penalty is also kept as ``_infeasible``)."""
        px, py, heading = float(pose[0]), float(pose[1]), float(pose[2])
        radius = self.spec.radius
        limit = radius + self._margin
        wx, wy = float(carrot[0]) - px, float(carrot[1]) - py
        penalty = self._penalty(wx, wy, carrot_cost)

        # Static points: a move may not bring the disc closer than ``limit``; when the
        # robot is already closer (a wall seen late), it may not get any closer.
        # Moving points at the predicted times tau_k, the robot at fraction tau_k / horizon
        # of its move: relative positions stacked over k.
        points = resolve(EQ5_POINTS, cost_kernel, "EQ5_POINTS") if EQ5 is not None else None
        if points is not None:  # the same in one compiled call
            rel_t, r2, r2_min, mrel_t, m2, frac, now_min = points(
                static_pts, moving_pts, moving_vel, px, py, self._taus, self._horizon
            )
            static_limit2 = _limit2(limit, math.sqrt(r2_min)) if r2.size else 0.0
            moving_limit2 = _limit2(limit, math.sqrt(now_min)) if m2.size else 0.0
            if not m2.size:
                mrel_t = None
        else:
            rel = static_pts - (px, py)
            r2 = np.einsum("ij,ij->i", rel, rel)
            static_limit2 = _limit2(limit, math.sqrt(r2.min())) if r2.size else 0.0
            if moving_pts.shape[0]:
                taus = self._taus
                now = moving_pts - (px, py)
                fut = now[None, :, :] + moving_vel[None, :, :] * taus[:, None, None]
                frac = np.repeat(taus / self._horizon, moving_pts.shape[0])
                mrel = fut.reshape(-1, 2)
                m2 = np.einsum("ij,ij->i", mrel, mrel)
                here = math.sqrt(float(np.einsum("ij,ij->i", now, now).min()))
                moving_limit2 = _limit2(limit, here)
            else:
                mrel = None
                m2 = frac = np.empty(0)
                moving_limit2 = 0.0
            rel_t = rel.T.copy()
            mrel_t = None if mrel is None else mrel.T.copy()
        return Eq5Terms(
            heading, wx, wy, penalty, rel_t, r2, mrel_t, m2, frac, static_limit2, moving_limit2
        )

    def _penalty(self, wx: float, wy: float, carrot_cost: float) -> float:
        """Eq (5)'s infeasibility penalty for the carrot at ``(wx, wy)`` from the robot (kept
        as ``_infeasible``): no feasible move costs more than the goal term at the
        look-ahead's far end, a half-turn and the clearance floor; infeasible ones cost
        more than that."""
        a1, a2, a3 = self.alpha_goal, self._alpha_obstacle, self._alpha_turn
        reach = math.hypot(wx, wy) + self._lookahead + carrot_cost
        bound = a1 * reach + a3 * math.pi + a2 * 1e3
        penalty = INFEASIBLE if bound < INFEASIBLE else 2.0 * bound
        self._infeasible = penalty
        return penalty

    def _eq5_prm(self, terms: Eq5Terms, carrot_cost: float) -> np.ndarray:
        """The compiled eq (5) kernels' parameter row for this step's ``terms``."""
        radius = self.spec.radius
        a1, a2, a3 = self.alpha_goal, self._alpha_obstacle, self._alpha_turn
        floor = 1e-3 + radius
        lookahead, wx, wy, heading = self._lookahead, terms.wx, terms.wy, terms.heading
        constants = (lookahead, wx, wy, carrot_cost, heading, a1, a2, a3, radius, floor)
        return np.array((*constants, terms.penalty, terms.static_limit2, terms.moving_limit2))

    def _cost_function(
        self,
        pose: np.ndarray,
        carrot: np.ndarray,
        carrot_cost: float,
        static_pts: np.ndarray,
        moving_pts: np.ndarray,
        moving_vel: np.ndarray,
    ) -> Callable[[np.ndarray], np.ndarray]:
        """Eq (5) for this control step, vectorised over the pack.

        Everything that does not depend on the candidate heading is computed once here;
        the returned closure costs a handful of NumPy operations per pack evaluation.
        Distances are handled squared: a point ``r`` (relative to the robot) is at
        squared distance ``|r|^2 - 2 t (r.u) + t^2`` from the point ``t`` along the unit
        direction ``u``.
        """
        terms = self._eq5_terms(pose, carrot, carrot_cost, static_pts, moving_pts, moving_vel)
        heading, wx, wy, penalty, rel_t, r2, mrel_t, m2, frac, static_limit2, moving_limit2 = terms
        radius = self.spec.radius
        lookahead = self._lookahead
        a1, a2, a3 = self.alpha_goal, self._alpha_obstacle, self._alpha_turn
        has_static = r2.size > 0
        floor = 1e-3 + radius
        # Scratch arrays for the (pack, points) products, reused across the evaluations of
        # this step (the optimizer's pack size is fixed within a run).
        # (The compiled kernel needs one of them, the NumPy code four.)
        scratch: dict[int, tuple[np.ndarray, ...]] = {}
        eq5 = EQ5
        n_products = 1 if eq5 is not None else 4

        def buffers(n: int) -> tuple[np.ndarray, ...]:
            bufs = scratch.get(n)
            if bufs is None:
                shape = (n, rel_t.shape[1])
                products = tuple(np.empty(shape) for _ in range(n_products))
                bufs = scratch[n] = (np.empty((n, 2)), *products)
            return bufs

        if eq5 is not None:
            prm = self._eq5_prm(terms, carrot_cost)
            no_points = np.empty((0, 0))
            # The fused kernel reproduces NumPy's products of two or more rows and columns,
            # up to the sizes checked against BLAS.
            m_t = np.empty((2, 0)) if mrel_t is None else mrel_t
            sizes = (rel_t.shape[1], m_t.shape[1])
            fits = (
                sizes[0] != 1
                and sizes[1] != 1
                and sizes[0] <= FUSED_MAX_POINTS
                and sizes[1] <= FUSED_MAX_POINTS
            )
            fused = resolve(EQ5_FUSED, cost_kernel, "EQ5_FUSED") if fits else None
            mscratch: dict[int, np.ndarray] = {}

            def fused_args(n: int) -> tuple[np.ndarray, ...] | None:
                """The fused cost's arguments between a pack of ``n`` and its costs, or None
                for a pack it does not take."""
                if n < 2 or n > FUSED_MAX_PACK:
                    return None
                mproj = mscratch.get(n)
                if mproj is None:
                    mproj = mscratch[n] = np.empty((n, m_t.shape[1]))
                return (rel_t, r2, m_t, m2, frac, prm, *buffers(n), mproj)

            def fused_cost(x: np.ndarray) -> np.ndarray:
                args = fused_args(x.shape[0])
                if args is None:
                    return compiled_cost(x)
                out = np.empty(x.shape[0])
                fused(x, *args, out)
                return out

            # GWO's, PSO's, APSO's and WDO's iterations with this cost inlined
            # (:mod:`.swarm_kernel`); each returns None for a pack the fused cost does not
            # take (and APSO's for more than two dimensions, whose distances NumPy sums
            # otherwise), and the optimiser then runs its own loop.
            def gwo_iterations(H, C, W, B, XX, LO, HI, Q, cb, top3, hist, best):
                args = fused_args(XX.shape[1])
                if args is None:
                    return None
                out = np.empty(XX.shape[1])
                return GWO_EQ5(H, C, W, B, XX, LO, HI, Q, cb, top3, hist, best, args, out)

            def warm_start(x0: np.ndarray | None, d: int) -> np.ndarray:
                return np.empty((0, d)) if x0 is None else x0

            def gwo_run(u0, R, lo, hi, x0, W):
                n = u0.shape[0] // lo.shape[0]
                args = fused_args(n)
                if args is None:
                    return None
                rows = warm_start(x0, lo.shape[0])
                return GWO_EQ5_RUN(u0, R, lo, hi, rows, W, args, np.empty(n))

            def pso_run(u, R, lo, hi, x0, rates):
                n = u.shape[0] // (2 * lo.shape[0])
                args = fused_args(n)
                if args is None:
                    return None
                rows = warm_start(x0, lo.shape[0])
                return PSO_EQ5_RUN(u, R, lo, hi, rows, rates, args, np.empty(n))

            def apso_run(u, R, R1, R2, lo, hi, x0, rates):
                n, d = R1.shape[1], R1.shape[2]
                args = fused_args(n)
                if args is None or n > APSO_MAX_PACK or d > 2:
                    return None
                return APSO_EQ5_RUN(u, R, R1, R2, lo, hi, warm_start(x0, d), rates, args)

            def wdo_run(u, R, lo, hi, x0, rates):
                n, d = u.shape[0] // (2 * lo.shape[0]), lo.shape[0]
                args = fused_args(n)
                if args is None or d > 2:
                    return None
                return WDO_EQ5_RUN(u, R, lo, hi, warm_start(x0, d), rates, args, np.empty(n))

            def pso_iterations(R, w, X, V, P, GG, G, pc, VMIN, VMAX, LO, HI, hist, gf):
                args = fused_args(X.shape[0])
                if args is None:
                    return None
                out = np.empty(X.shape[0])
                return PSO_EQ5(R, w, X, V, P, GG, G, pc, VMIN, VMAX, LO, HI, hist, gf, args, out)

            def apso_iterations(R, R1, R2, sigma, rates, box, arrays, hist, carried):
                args = fused_args(arrays[0].shape[0])
                n, d = arrays[0].shape
                if args is None or n > APSO_MAX_PACK or d > 2:
                    return None
                return APSO_EQ5(R, R1, R2, sigma, rates, box, arrays, hist, carried, args)

            def wdo_iterations(perms, U, V, UB, p, coefficients, half, mid, LO, HI, xb, hist, fb):
                args = fused_args(U.shape[0])
                if args is None:
                    return None
                steps = (perms, U, V, UB, p, coefficients, half, mid, LO, HI, xb, hist, fb)
                return WDO_EQ5(*steps, args, np.empty(U.shape))

            if fused is not None:
                hooks = (
                    ("gwo_iterations", GWO_EQ5, gwo_iterations),
                    ("gwo_run", GWO_EQ5_RUN, gwo_run),
                    ("pso_iterations", PSO_EQ5, pso_iterations),
                    ("pso_run", PSO_EQ5_RUN, pso_run),
                    ("apso_iterations", APSO_EQ5, apso_iterations),
                    ("apso_run", APSO_EQ5_RUN, apso_run),
                    ("wdo_iterations", WDO_EQ5, wdo_iterations),
                    ("wdo_run", WDO_EQ5_RUN, wdo_run),
                )
                for name, loop, hook in hooks:
                    if loop is not None:
                        setattr(fused_cost, name, hook)

            def compiled_cost(x: np.ndarray) -> np.ndarray:
                dirs, proj = buffers(x.shape[0])
                np.cos(x[:, 0], out=dirs[:, 0])
                np.sin(x[:, 0], out=dirs[:, 1])
                if has_static:
                    np.matmul(dirs, rel_t, out=proj)
                mproj = dirs @ mrel_t if mrel_t is not None else no_points
                out = np.empty(x.shape[0])
                eq5(x, dirs, proj, r2, mproj, m2, frac, prm, out)
                return out

            return compiled_cost if fused is None else fused_cost

        def cost(x: np.ndarray) -> np.ndarray:
            phi = x[:, 0]
            dirs, proj, t, twice, work = buffers(phi.shape[0])
            np.cos(phi, out=dirs[:, 0])
            np.sin(phi, out=dirs[:, 1])
            scaled = x.shape[1] > 1
            reach = (lookahead * x[:, 1])[:, None] if scaled else lookahead
            ends = dirs * reach
            total = a1 * (np.hypot(ends[:, 0] - wx, ends[:, 1] - wy) + carrot_cost)
            total += a3 * np.abs(phi - heading)
            clear2 = np.inf
            violation = 0.0
            if has_static:
                np.matmul(dirs, rel_t, out=proj)
                if scaled:
                    proj *= np.sign(reach)
                    span = np.abs(reach)
                    np.minimum(np.maximum(proj, 0.0, out=t), span, out=t)
                else:
                    span = lookahead
                    np.minimum(np.maximum(proj, 0.0, out=t), lookahead, out=t)
                np.multiply(proj, 2.0, out=twice)
                # |r|^2 - t (2 r.u - t): the squared distance of each point from the swept
                # segment (t clipped to it), then from the segment's far end (t = span).
                np.subtract(twice, t, out=work)
                work *= t
                seg2 = np.subtract(r2, work, out=work).min(axis=1)
                violation = np.maximum(static_limit2 - seg2, 0.0)
                np.subtract(twice, span, out=work)
                work *= span
                clear2 = np.subtract(r2, work, out=work).min(axis=1)
            if mrel_t is not None:
                f = frac * reach
                d2 = (m2 - f * (2.0 * (dirs @ mrel_t) - f)).min(axis=1)
                violation = violation + np.maximum(moving_limit2 - d2, 0.0)
                clear2 = np.minimum(clear2, d2)
            if has_static or mrel_t is not None:
                total += a2 / (np.maximum(np.sqrt(clear2), floor) - radius)
                bad = violation > 0
                if bad.any():
                    total = np.where(bad, penalty + total + 100.0 * violation, total)
            return total

        return cost

    def act(self, obs: Observation) -> Action:
        """One control step: sense, update memory, optimise eq (5), command the robot."""
        pose = np.asarray(obs.pose, dtype=float)
        p = pose[:2]
        goal = np.asarray(obs.goal, dtype=float)
        tracked = self.tracker.update_and_fold(obs.scan, self.memory, obs.time)
        if self.goal_metric == "geodesic":
            carrot, carrot_cost = self.field.carrot(p, goal)
            if not math.isfinite(carrot_cost):
                carrot, carrot_cost = goal, 0.0
        else:
            carrot, carrot_cost = goal, 0.0
        self.last_carrot = carrot
        # The memory keeps one point per cell; the current scan is denser near the robot
        # (where corners matter), so both are used for the clearance test.
        reach = self._reach
        static_pts = self.memory.obstacles_near_scan(
            p, reach, reach**2, obs.scan, tracked.static, reach
        )
        compiled = self._compiled_for_now()
        done = None
        if compiled is not None:
            done = self._step_compiled(compiled, pose, carrot, carrot_cost, static_pts, tracked)
        if done is not None:
            x, fun, action = done
            if fun < self._infeasible:
                self._best = self._stepped = x  # a point of the box: finite
                return action
        moving_pts, moving_vel = tracked.moving_points, tracked.moving_velocities
        if moving_pts.shape[0]:
            keep = np.linalg.norm(moving_pts - p, axis=1) <= (
                self._reach + np.linalg.norm(moving_vel, axis=1) * self._horizon
            )
            moving_pts, moving_vel = moving_pts[keep], moving_vel[keep]
        f = self._cost_function(pose, carrot, carrot_cost, static_pts, moving_pts, moving_vel)
        if done is None:
            heading = pose[2]
            lower = [heading - math.pi]
            upper = [heading + math.pi]
            if self.decide_speed:
                lower.append(-1.0)
                upper.append(1.0)
            x0 = None
            if self._best is not None:
                x0 = self._best.copy()
                x0[0] = heading + math.remainder(x0[0] - heading, 2 * math.pi)
            res = self.optimizer.minimize(
                f,
                np.array(lower),
                np.array(upper),
                n_agents=self.n_agents,
                n_iter=self.n_iter,
                rng=self.rng,
                x0=x0,
            )
            if res.fun < self._infeasible:
                self._best = np.asarray(res.x, dtype=float)
                phi = float(res.x[0])
                factor = float(res.x[1]) if self.decide_speed else 1.0
                return self._command(pose, phi, factor, static_pts)
        self._best = None
        return self._fallback(pose, f, static_pts, moving_pts)

    def _step_compiled(
        self,
        compiled: tuple[RunSpec, Callable[..., Any]],
        pose: np.ndarray,
        carrot: np.ndarray,
        carrot_cost: float,
        static_pts: np.ndarray,
        tracked: TrackedScan,
    ) -> tuple[np.ndarray, float, Action] | None:
        """The path calculation after the sensing, as one call of the optimizer's compiled
        step (:mod:`~wolfnav.planners.step_kernel`): the moving points kept, eq (5) set up,
        the warm start, the optimizer's run (its :class:`~wolfnav.optim.base.RunSpec`: the
        same draws and costs as ``minimize`` with :meth:`_cost_function`'s hooks) and the
        command, without the Python around them. ``compiled`` is :meth:`_compiled_run`'s
        answer. The best point, its cost and the command for it; or None, nothing drawn,
        for points' counts the fused cost may not take (the moving points counted before
        the filter), and for bounds or a warm start that ``minimize`` refuses."""
        spec, kernel = compiled
        moving_pts = tracked.moving_points
        k = static_pts.shape[0]
        m = self._taus.shape[0] * moving_pts.shape[0]
        if k == 1 or k > FUSED_MAX_POINTS or m > FUSED_MAX_POINTS:
            return None
        px, py, heading = pose.tolist()
        lower, upper = heading - math.pi, heading + math.pi
        if not (lower < upper and upper - lower < math.inf):
            return None  # minimize says what is wrong
        d = 2 if self.decide_speed else 1
        best = self._best
        if best is None:
            best = _NO_BEST
        elif best.shape != (d,) or (best is not self._stepped and not math.isfinite(best @ best)):
            return None  # (or just too large to square: then minimize's check passes it)
        wx, wy = float(carrot[0]) - px, float(carrot[1]) - py
        penalty = self._penalty(wx, wy, carrot_cost)
        radius = float(self.spec.radius)
        limit = radius + self._margin
        terms = (wx, wy, float(carrot_cost), penalty, self._reach, self._horizon, limit)
        alphas = (float(self.alpha_goal), self._alpha_obstacle, self._alpha_turn)
        prm = (*terms, self._lookahead, *alphas, radius)
        u = self.rng.random(spec.head + spec.per_iter * self.n_iter)
        step = (pose, static_pts, moving_pts, tracked.moving_velocities, best, prm)
        step += (self._taus, self._command_prm, self.n_agents, d)
        x, fun, speed, turn_rate = kernel(u, spec.head, spec.params, step)
        return x, fun, Action(speed=speed, turn_rate=turn_rate)

    def _command(
        self, pose: np.ndarray, phi: float, factor: float, static_pts: np.ndarray
    ) -> Action:
        """Turn towards ``phi`` and drive, slower when misaligned; stop if the step is unsafe."""
        if COMMAND is not None:  # the same in one compiled call
            speed, turn_rate = COMMAND(pose, phi, factor, static_pts, self._command_prm)
            return Action(speed=speed, turn_rate=turn_rate)
        spec = self.spec
        error = math.remainder(phi - pose[2], 2 * math.pi)
        turn_rate = max(-spec.max_turn_rate, min(spec.max_turn_rate, error / spec.dt))
        new_heading = pose[2] + turn_rate * spec.dt
        residual = math.remainder(phi - new_heading, 2 * math.pi)
        speed = spec.max_speed * factor * max(0.0, math.cos(residual))
        if speed != 0.0:
            direction = np.array([math.cos(new_heading), math.sin(new_heading)])
            if not self._step_safe(pose[:2], pose[:2] + speed * spec.dt * direction, static_pts):
                speed = 0.0
        return Action(speed=speed, turn_rate=turn_rate)

    def _step_safe(self, start: np.ndarray, end: np.ndarray, static_pts: np.ndarray) -> bool:
        """Whether one control step keeps the disc off every remembered static point.

        The step may not come closer than half the safety margin, nor closer than the
        robot already is when it is nearer than that.
        """
        if static_pts.shape[0] == 0:
            return True
        rel = static_pts - start
        here = math.sqrt(float((rel[:, 0] * rel[:, 0] + rel[:, 1] * rel[:, 1]).min()))
        need = min(self.spec.radius + 0.5 * self._margin, here - 1e-9)
        return float(segment_min_distances(start, end[None, :], static_pts)[0]) >= need

    def _fallback(
        self, pose: np.ndarray, f, static_pts: np.ndarray, moving_pts: np.ndarray
    ) -> Action:
        """No feasible candidate: shorter moves, then backing off, then stopping."""
        headings = pose[2] + np.linspace(-math.pi, math.pi, 32, endpoint=False)
        for factor in (0.5, 0.25):
            x = np.column_stack([headings, np.full(headings.size, factor)])
            costs = f(x)
            best = int(np.argmin(costs))
            if costs[best] < self._infeasible:
                return self._command(pose, float(headings[best]), factor, static_pts)
        points = np.concatenate([static_pts, moving_pts]) if moving_pts.size else static_pts
        if points.shape[0]:
            nearest = points[np.argmin(np.linalg.norm(points - pose[:2], axis=1))]
            away = nearest - pose[:2]
            ahead = math.cos(math.atan2(away[1], away[0]) - pose[2]) > 0
            if ahead:
                back = pose[:2] - self.spec.max_speed * self.spec.dt * np.array(
                    [math.cos(pose[2]), math.sin(pose[2])]
                )
                if self._step_safe(pose[:2], back, static_pts):
                    return Action(speed=-self.spec.max_speed, turn_rate=0.0)
        return Action(speed=0.0, turn_rate=0.0)
