"""One episode job of a sweep: its record, run in whichever process a backend chose.

A task (:class:`~wolfnav.bench.config.EpisodeTask`) is self-contained so that it can travel
to another process; :func:`run_task` runs it there and returns its ``results.jsonl`` record
(and, when asked, the full result for the path figures). An episode that raises becomes a
record with status ``error``, so one bad episode never stops a sweep.
"""

from __future__ import annotations

import time
from typing import Any

from wolfnav import __version__
from wolfnav._jit import interrupted_in_kernel
from wolfnav.bench.config import EpisodeTask
from wolfnav.bench.results import METRIC_FIELDS
from wolfnav.errors import WolfnavError
from wolfnav.planners import make
from wolfnav.sim import EpisodeResult, planner_spec, simulate
from wolfnav.world import Scenario, scenario_from_dict

Outcome = tuple[dict[str, Any], EpisodeResult | None]
# What a backend yields per task: the outcome, or the exception that kept it from running.
Completed = tuple[EpisodeTask, Outcome | None, BaseException | None]

_SCENARIOS: dict[str, Scenario] = {}
_SCENARIO_CACHE_SIZE = 64


def _scenario(task: EpisodeTask) -> Scenario:
    """The task's scenario, built once per process (so the oracle's cache is reused)."""
    scenario = _SCENARIOS.get(task.scenario_hash)
    if scenario is None:
        scenario = scenario_from_dict(task.scenario_data, source=task.scenario_name)
        if len(_SCENARIOS) >= _SCENARIO_CACHE_SIZE:
            _SCENARIOS.clear()
        _SCENARIOS[task.scenario_hash] = scenario
    return scenario


def _planner_params(task: EpisodeTask) -> dict[str, Any] | None:
    """Every parameter the task's planner runs with on its scenario (defaults included, those
    derived from the robot, sensor or map as derived); None when it cannot be made (the
    episode then records the error)."""
    try:
        return make(task.planner, **task.params).params(planner_spec(_scenario(task)))
    except WolfnavError:
        return None


def config_record(task: EpisodeTask) -> dict[str, Any]:
    """The configuration part of a task's record: ``params`` as given (part of the episode's
    key), ``planner_params`` as resolved, and wolfnav's version."""
    return {
        "scenario": task.scenario_name,
        "scenario_hash": task.scenario_hash,
        "planner": task.planner,
        "params": dict(task.params),
        "planner_params": _planner_params(task),
        "seed": task.seed,
        "max_steps": task.max_steps,
        "wolfnav_version": __version__,
        "max_speed": task.max_speed,
    }


def error_record(
    task: EpisodeTask, message: str, wall_s: float | None = None, cpu_s: float | None = None
) -> dict[str, Any]:
    """The record of an episode that could not finish: status ``error``, null metrics, the
    ``message``."""
    record = config_record(task)
    record.update(dict.fromkeys(METRIC_FIELDS))
    record["status"] = "error"
    record["error"] = message
    record["wall_s"] = wall_s
    record["cpu_s"] = cpu_s
    record["used_seed"] = record["same_as_seed"] = None
    return record


def run_task(task: EpisodeTask) -> Outcome:
    """Run one episode; an exception becomes a record with status ``error`` and its message."""
    record = config_record(task)
    started, cpu = time.perf_counter(), time.thread_time()
    try:
        result = simulate(
            _scenario(task), task.planner, task.seed, max_steps=task.max_steps, **task.params
        )
    except Exception as exc:
        if interrupted_in_kernel(exc):  # Ctrl-C inside a kernel: stop, not an episode error
            raise KeyboardInterrupt from exc
        wall, cpu = time.perf_counter() - started, time.thread_time() - cpu
        return error_record(task, f"{type(exc).__name__}: {exc}", wall, cpu), None
    record.update(result.metrics.to_dict())
    record["error"] = None
    record["wall_s"] = time.perf_counter() - started
    record["cpu_s"] = time.thread_time() - cpu
    record["used_seed"] = result.used_seed
    record["same_as_seed"] = None
    return record, result if task.keep else None
