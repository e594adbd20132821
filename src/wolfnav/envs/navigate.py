"""``wolfnav/Navigate-v0``: a wolfnav episode as a Gymnasium environment.

The environment drives :class:`wolfnav.sim.step.Episode`, the one implementation of the
episode's step that :func:`wolfnav.simulate` drives too: sensing, motion, the collision
and stuck checks and the world's motion are the simulator's, bit for bit. What it adds is
the agent's view: a flat observation vector, a clipped velocity action, a reward, and the
``terminated`` / ``truncated`` split. ``docs/envs.md`` describes the spaces and the reward.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any, ClassVar

import gymnasium as gym
import numpy as np
from gymnasium import spaces

from wolfnav.errors import ParameterError, ScenarioError
from wolfnav.planners import Action
from wolfnav.sensing.lidar import Lidar, Scan
from wolfnav.sim import Episode, episode_result
from wolfnav.sim.step import check_seed
from wolfnav.viz.animate import Frames
from wolfnav.world import Scenario, load_scenario
from wolfnav.world.generate import generate

DEFAULT_SCENARIO = "paper-map3-local-minima"
TERMINAL = frozenset({"reached", "collision", "unreachable"})
"""Statuses that end the task (``terminated``); ``timeout`` and ``stuck`` truncate it."""
_SEED_LIMIT = 2**31 - 1


@dataclass(frozen=True)
class Reward:
    """The reward's weights: ``progress`` per metre the robot-target distance shrank in the
    step, minus ``time`` per step, plus ``arrival`` on reaching the target, minus ``contact``
    on the contact that ends the episode."""

    progress: float = 1.0
    time: float = 0.01
    arrival: float = 10.0
    contact: float = 10.0

    def __post_init__(self) -> None:
        for name in ("progress", "time", "arrival", "contact"):
            value = getattr(self, name)
            if (
                isinstance(value, bool)
                or not isinstance(value, int | float)
                or not (math.isfinite(value) and value >= 0)
            ):
                raise ParameterError(f"reward {name} must be a non-negative number, got {value!r}")

    def __call__(self, before: float, after: float, status: str | None) -> float:
        """The reward of a step that took the distance to the target from ``before`` to
        ``after`` and ended with ``status`` (None: running)."""
        if status == "unreachable":  # the claim ends the episode before any motion
            return 0.0
        reward = self.progress * (before - after) - self.time
        if status == "reached":
            reward += self.arrival
        elif status == "collision":
            reward -= self.contact
        return float(reward)


def _limits(scenario: Scenario) -> tuple[int, float, float, float]:
    """What fixes the spaces: beams, sensor range, max speed, max turn rate."""
    sensor, robot = scenario.sensor, scenario.robot
    return sensor.beams, sensor.range, robot.max_speed, robot.max_turn_rate


class NavigateEnv(gym.Env[np.ndarray, np.ndarray]):
    """Drive a unicycle robot with a lidar to the target of a wolfnav scenario.

    ``scenario`` is a built-in name, a path or a :class:`~wolfnav.world.Scenario`; with
    ``family`` (one of ``wolfnav.world.generate.FAMILIES``, ``family_options`` going to
    :func:`~wolfnav.world.generate.generate`) every reset draws a fresh generated world
    instead. ``max_steps`` overrides the step limit, ``reward`` the reward's weights.

    Observation, float32, ``beams + 4`` values: the lidar ranges (clipped to [0, range]),
    the target's distance and bearing in the robot's frame (rad, in [-π, π]) and the
    robot's speed and turn rate (the last command as applied, 0 at reset). Action, float64:
    (speed, turn rate) within the robot's limits; values outside are clipped to them.
    """

    metadata: ClassVar[dict[str, Any]] = {"render_modes": ["human", "rgb_array"], "render_fps": 10}

    def __init__(
        self,
        scenario: str | Scenario | None = None,
        family: str | None = None,
        *,
        family_options: dict[str, Any] | None = None,
        max_steps: int | None = None,
        reward: Reward | None = None,
        render_mode: str | None = None,
        dpi: float = 80,
    ) -> None:
        if scenario is not None and family is not None:
            raise ParameterError("give a scenario or a family of generated worlds, not both")
        if render_mode not in (None, *self.metadata["render_modes"]):
            raise ParameterError(
                f"render_mode must be None, 'human' or 'rgb_array', got {render_mode!r}"
            )
        if family_options and family is None:
            raise ParameterError("family_options need a family")
        if family_options and "seed" in family_options:
            raise ParameterError("family_options take no seed: reset(seed=...) draws the world")
        self.family = family
        self.family_options = dict(family_options or {})
        if family is not None:
            template = generate(family, 0, **self.family_options).scenario
        elif isinstance(scenario, Scenario):
            template = scenario
        else:
            template = load_scenario(DEFAULT_SCENARIO if scenario is None else scenario)
        self.scenario = template
        self.max_steps = max_steps
        Episode(template, 0, max_steps=max_steps)  # checks max_steps against this world
        self.reward = Reward() if reward is None else reward
        if not isinstance(self.reward, Reward):
            raise ParameterError(f"reward must be a wolfnav.envs.Reward, got {reward!r}")
        self.render_mode = render_mode
        self.dpi = dpi
        self.metadata = {**self.metadata, "render_fps": round(1.0 / template.sim.dt)}
        self._limits = _limits(template)
        beams, reach, speed, turn = self._limits
        low = np.concatenate((np.zeros(beams), [0.0, -math.pi, -speed, -turn]))
        high = np.concatenate((np.full(beams, reach), [np.inf, math.pi, speed, turn]))
        self.observation_space = spaces.Box(low.astype(np.float32), high.astype(np.float32))
        self.action_space = spaces.Box(
            np.array([-speed, -turn]), np.array([speed, turn]), dtype=np.float64
        )
        self._bounds = ((-speed, -turn), (speed, turn))
        self._episode: Episode | None = None
        self._distance = math.nan
        self._claim = False
        self._command = (0.0, 0.0)
        self._window: Any = None
        self._frames: tuple[Episode, Frames] | None = None

    @property
    def episode(self) -> Episode | None:
        """The running :class:`~wolfnav.sim.step.Episode` (None before the first reset):
        its ``observation`` is what a wolfnav planner acts on (:class:`PlannerPolicy`)."""
        return self._episode

    @property
    def beam_angles(self) -> np.ndarray:
        """The lidar's beam angles relative to the heading (rad, ascending): the order of the
        ranges in the observation."""
        sensor = self.scenario.sensor
        return Lidar(sensor.range, sensor.fov, sensor.beams).relative_angles

    def claim_unreachable(self) -> None:
        """Claim that the target cannot be reached: the next :meth:`step` ends the episode
        with status ``unreachable`` (terminated, reward 0) without moving. The action space
        cannot say it; a planner's proof (:class:`PlannerPolicy`) says it through here."""
        self._claim = True

    def reset(
        self, *, seed: int | None = None, options: dict[str, Any] | None = None
    ) -> tuple[np.ndarray, dict[str, Any]]:
        """Start an episode. With ``seed`` it is the episode ``wolfnav run --seed`` runs
        (and, with a family, in the world ``generate(family, seed)``); without, its seed is
        drawn from the environment's generator (seeded by the last seed given)."""
        if options:
            raise ParameterError(f"reset takes no options, got {sorted(options)}")
        if seed is not None:
            seed = check_seed(seed)
        super().reset(seed=seed)
        episode_seed = seed if seed is not None else int(self.np_random.integers(_SEED_LIMIT))
        scenario = self.scenario
        if self.family is not None:
            scenario = generate(self.family, episode_seed, **self.family_options).scenario
            if _limits(scenario) != self._limits:
                raise ScenarioError(
                    f"{scenario.name}: its sensor or robot limits differ from the family's "
                    "first world, so the spaces would change"
                )
            self.scenario = scenario
        self._episode = Episode(
            scenario,
            episode_seed,
            max_steps=self.max_steps,
            record_scans=self.render_mode is not None,
            driver="the action",
        )
        self._claim = False
        self._command = (0.0, 0.0)
        self._distance = self._target_distance()
        if self.render_mode == "human":
            self.render()
        return self._vector(), {**self._info(), "seed": episode_seed}

    def step(self, action: Any) -> tuple[np.ndarray, float, bool, bool, dict[str, Any]]:
        """Apply ``action`` (clipped to the action space) for one control step."""
        episode = self._episode
        if episode is None:
            raise ParameterError("call reset() before step()")
        command = np.asarray(action, dtype=np.float64)
        if command.shape != (2,):
            raise ParameterError(f"action must be (speed, turn rate), got shape {command.shape}")
        if episode.status is None:
            (low_v, low_w), (high_v, high_w) = self._bounds
            speed = min(max(float(command[0]), low_v), high_v)
            turn = min(max(float(command[1]), low_w), high_w)
            before = self._distance
            status = episode.step(Action(speed, turn, self._claim))
            if status != "unreachable":
                self._command = (speed, turn)
            self._distance = self._target_distance()
            reward = self.reward(before, self._distance, status)
        else:  # ended at reset (the start within the tolerance) or stepped past the end
            status, reward = episode.status, 0.0
        self._claim = False
        if self.render_mode == "human":
            self.render()
        return (
            self._vector(),
            reward,
            status in TERMINAL,
            status is not None and status not in TERMINAL,
            self._info(),
        )

    def _target_distance(self) -> float:
        episode = self._episode
        assert episode is not None
        return math.dist(episode.pose[:2].tolist(), episode.goal.tolist())

    def _vector(self) -> np.ndarray:
        """The observation vector now; after the end, of a scan read at the final pose.
        (Every part lies in the space already: the lidar reports ranges in [0, range], a
        miss as the range; the command was clipped; the bearing is wrapped.)"""
        episode = self._episode
        assert episode is not None
        scan: Scan = episode.sense() if episode.observation is None else episode.observation.scan
        beams = self._limits[0]
        x, y, heading = episode.pose.tolist()
        gx, gy = episode.goal.tolist()
        out = np.empty(beams + 4, dtype=np.float32)
        out[:beams] = scan.ranges
        out[beams] = self._distance
        out[beams + 1] = math.remainder(math.atan2(gy - y, gx - x) - heading, 2 * math.pi)
        out[beams + 2 :] = self._command
        return out

    def _info(self) -> dict[str, Any]:
        """The status every step (few keys: vector envs merge every key every step); the
        episode's metrics once it ended."""
        episode = self._episode
        assert episode is not None
        info: dict[str, Any] = {"status": episode.status or "running"}
        if episode.status is not None:
            info["metrics"] = episode.metrics(None, np.empty(0)).to_dict()
        return info

    def render(self) -> np.ndarray | None:
        """The current frame as an RGB array (``rgb_array``), or shown in a Matplotlib
        window (``human``; with a non-interactive backend such as Agg nothing is shown)."""
        if self.render_mode is None:
            gym.logger.warn("render() without a render_mode: give render_mode='rgb_array'")
            return None
        if self._episode is None:
            raise ParameterError("call reset() before render()")
        record = episode_result(self._episode, "Navigate-v0")
        if self._frames is None or self._frames[0] is not self._episode:
            self._frames = (self._episode, Frames(record, self.dpi))  # the map drawn once
        else:
            self._frames[1].follow(record)
        frame = self._frames[1].frame()
        if self.render_mode == "rgb_array":
            return frame
        self._show(frame)
        return None

    def _show(self, frame: np.ndarray) -> None:
        import matplotlib
        import matplotlib.pyplot as plt

        if self._window is None:
            height, width = frame.shape[:2]  # a window of its own, the frame's size
            fig = plt.figure(figsize=(width / self.dpi, height / self.dpi), dpi=self.dpi)
            if fig.canvas.manager is not None:
                fig.canvas.manager.set_window_title("wolfnav/Navigate-v0")
            ax = fig.add_axes((0, 0, 1, 1))
            ax.set_axis_off()
            self._window = (fig, ax.imshow(frame))
        fig, image = self._window
        image.set_data(frame)
        if matplotlib.get_backend().lower() != "agg" and plt.fignum_exists(fig.number):
            plt.pause(1.0 / self.metadata["render_fps"])
        else:
            fig.canvas.draw()

    def close(self) -> None:
        """Close the window of ``human`` rendering and drop the figure of the frames."""
        self._frames = None
        if self._window is not None:
            import matplotlib.pyplot as plt

            plt.close(self._window[0])
            self._window = None
