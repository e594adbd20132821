"""Running a sweep: every scenario x planner x seed, in this process, local processes or Dask.

The parent process owns ``results.jsonl``: workers return records and the parent appends
each one as it completes, so an interrupted sweep loses at most the episodes in flight.
Episodes whose key is already in the file are not run again.
"""

from __future__ import annotations

import math
import multiprocessing
import os
import signal
import sys
import threading
import time
from collections.abc import Iterator, Mapping, Sequence
from concurrent.futures import Future, ProcessPoolExecutor, as_completed
from contextlib import closing
from dataclasses import dataclass, field, replace
from pathlib import Path
from typing import Any

import numpy as np

from wolfnav import __version__
from wolfnav._jit import enabled as jit_enabled
from wolfnav.bench.config import (
    EpisodeTask,
    ScenarioSpec,
    check_max_steps,
    make_tasks,
    normalize_params,
    parse_seeds,
    resolve_planners,
    resolve_scenarios,
)
from wolfnav.bench.results import (
    METRIC_FIELDS,
    ResultsLog,
    latest,
    log_run,
    read_records,
    results_path,
)
from wolfnav.errors import ParameterError, WolfnavError
from wolfnav.sim import EpisodeResult, simulate
from wolfnav.world import Scenario, scenario_from_dict

Outcome = tuple[dict[str, Any], EpisodeResult | None]

_SCENARIOS: dict[str, Scenario] = {}
_SCENARIO_CACHE_SIZE = 64
# One folder's results file is read whole at every resume: keep it to a few hundred MB.
MAX_EPISODES = 1_000_000


def _scenario(task: EpisodeTask) -> Scenario:
    """The task's scenario, built once per process (so the oracle's cache is reused)."""
    scenario = _SCENARIOS.get(task.scenario_hash)
    if scenario is None:
        scenario = scenario_from_dict(task.scenario_data, source=task.scenario_name)
        if len(_SCENARIOS) >= _SCENARIO_CACHE_SIZE:
            _SCENARIOS.clear()
        _SCENARIOS[task.scenario_hash] = scenario
    return scenario


def config_record(task: EpisodeTask) -> dict[str, Any]:
    """The configuration part of a task's record."""
    return {
        "scenario": task.scenario_name,
        "scenario_hash": task.scenario_hash,
        "planner": task.planner,
        "params": dict(task.params),
        "seed": task.seed,
        "max_steps": task.max_steps,
        "wolfnav_version": __version__,
        "max_speed": task.max_speed,
    }


def run_task(task: EpisodeTask) -> Outcome:
    """Run one episode; an exception becomes a record with status ``error`` and its message."""
    record = config_record(task)
    started, cpu = time.perf_counter(), time.thread_time()
    try:
        result = simulate(
            _scenario(task), task.planner, task.seed, max_steps=task.max_steps, **task.params
        )
    except Exception as exc:
        record.update(dict.fromkeys(METRIC_FIELDS))
        record["status"] = "error"
        record["error"] = f"{type(exc).__name__}: {exc}"
        record["wall_s"] = time.perf_counter() - started
        record["cpu_s"] = time.thread_time() - cpu
        record["used_seed"] = record["same_as_seed"] = None
        return record, None
    record.update(result.metrics.to_dict())
    record["error"] = None
    record["wall_s"] = time.perf_counter() - started
    record["cpu_s"] = time.thread_time() - cpu
    record["used_seed"] = result.used_seed
    record["same_as_seed"] = None
    return record, result if task.keep else None


def _setting(key: tuple) -> tuple:
    """An episode key without its seed: the episodes that differ only in their seed."""
    return key[:3] + key[4:]


def repeated_record(record: Mapping[str, Any], task: EpisodeTask) -> dict[str, Any]:
    """The record of ``task`` from the ``record`` of another seed of its setting, an episode
    that drew nothing from its seed (``used_seed`` false): ``task``'s episode would be the
    same bit for bit, so it is not run. ``same_as_seed`` names the seed that was run; the
    metrics and timings are that episode's."""
    origin = record.get("same_as_seed")
    return {
        **record,
        "seed": task.seed,
        "same_as_seed": record["seed"] if origin is None else origin,
    }


Completed = tuple[EpisodeTask, Outcome | None, BaseException | None]


class SequentialBackend:
    """Episodes one after another in this process."""

    name = "sequential"

    def run(self, tasks: Sequence[EpisodeTask]) -> Iterator[Completed]:
        """Yield ``(task, outcome, None)`` for each task in order."""
        for task in tasks:
            yield task, run_task(task), None

    def start(self) -> None:
        """Nothing to start."""

    def close(self, interrupted: bool = False) -> None:
        """Nothing to release."""


def _worker_start() -> None:
    """Set up a worker process: Ctrl-C is the parent's to handle, and the BLAS and OpenMP
    libraries run one thread each. A worker has a core of its own; the BLAS library's
    threads would spin on the others' cores after each call (two workers ran about 7 %
    faster a step on this 2-core machine with one BLAS thread each, the same results bit
    for bit: ``docs/design-notes.md``)."""
    from threadpoolctl import threadpool_limits

    signal.signal(signal.SIGINT, signal.SIG_IGN)
    for name in ("OPENBLAS_NUM_THREADS", "OMP_NUM_THREADS", "MKL_NUM_THREADS"):
        os.environ[name] = "1"  # for the libraries loaded later
    threadpool_limits(1)  # and those loaded already


class ProcessBackend:
    """A :class:`~concurrent.futures.ProcessPoolExecutor` of ``workers`` processes."""

    def __init__(self, workers: int) -> None:
        self.workers = workers
        self.name = f"{workers} local processes"
        self._pool: ProcessPoolExecutor | None = None

    def _executor(self) -> ProcessPoolExecutor:
        if self._pool is None:
            methods = multiprocessing.get_all_start_methods()
            method = "forkserver" if "forkserver" in methods else "spawn"
            self._pool = ProcessPoolExecutor(
                max_workers=self.workers,
                mp_context=multiprocessing.get_context(method),
                initializer=_worker_start,
            )
        return self._pool

    def start(self) -> None:
        """Start the worker processes."""
        self._executor()

    def run(self, tasks: Sequence[EpisodeTask]) -> Iterator[Completed]:
        """Submit every task; yield them as they complete."""
        if not tasks:
            return
        pool = self._executor()
        futures: dict[Future[Outcome], EpisodeTask] = {pool.submit(run_task, t): t for t in tasks}
        try:
            for future in as_completed(futures):
                task = futures.pop(future)
                try:
                    yield task, future.result(), None
                except Exception as exc:
                    yield task, None, exc
        finally:
            for future in futures:
                future.cancel()

    def close(self, interrupted: bool = False) -> None:
        """Shut the pool down (without waiting for running episodes when interrupted)."""
        if self._pool is not None:
            self._pool.shutdown(wait=not interrupted, cancel_futures=True)
            self._pool = None


class DaskBackend:
    """Episodes as tasks of a Dask distributed cluster (``client.submit``, ``as_completed``).

    ``scheduler`` is an address (``tcp://host:8786``) or an existing ``distributed.Client``.
    The workers need wolfnav installed in the same version.
    """

    def __init__(self, scheduler: Any) -> None:
        self.scheduler = scheduler
        self._client: Any = None
        self._owned = False
        self.name = f"Dask scheduler {getattr(scheduler, 'scheduler', None) or scheduler}"

    def _connect(self) -> Any:
        if self._client is not None:
            return self._client
        try:
            import distributed
        except ImportError:
            raise ParameterError(
                "--scheduler needs dask.distributed: pip install 'wolfnav[dask]'"
            ) from None
        if isinstance(self.scheduler, distributed.Client):
            self._client = self.scheduler
            return self._client
        if not isinstance(self.scheduler, str) or not self.scheduler.strip():
            raise ParameterError(
                f"scheduler must be an address like tcp://host:8786, got {self.scheduler!r}"
            )
        try:
            self._client = distributed.Client(self.scheduler, timeout="20s")
        except (OSError, TimeoutError, ValueError) as exc:
            raise ParameterError(
                f"cannot connect to the Dask scheduler at {self.scheduler!r}: {exc}"
            ) from None
        self._owned = True
        return self._client

    def start(self) -> None:
        """Connect to the scheduler; say so when it has no workers yet."""
        client = self._connect()
        try:
            workers = client.scheduler_info().get("workers", {})
        except Exception:
            return
        if not workers:
            print(
                f"wolfnav bench: the Dask scheduler {self.scheduler} has no workers yet; waiting",
                file=sys.stderr,
                flush=True,
            )

    def run(self, tasks: Sequence[EpisodeTask]) -> Iterator[Completed]:
        """Submit every task to the cluster; yield them as they complete."""
        if not tasks:
            return
        from distributed import as_completed as dask_completed

        client = self._connect()
        pending: dict[str, tuple[Any, EpisodeTask]] = {}
        for task in tasks:
            future = client.submit(run_task, task, pure=False)
            pending[future.key] = (future, task)
        try:
            for future in dask_completed([f for f, _ in pending.values()]):
                _, task = pending.pop(future.key)
                if future.status == "finished":
                    yield task, future.result(), None
                else:
                    try:
                        exc = future.exception()
                    except Exception as err:
                        exc = err
                    yield task, None, exc or RuntimeError(f"task {future.status}")
                future.release()
        finally:
            if pending:
                client.cancel([f for f, _ in pending.values()])

    def close(self, interrupted: bool = False) -> None:
        """Close the client if this backend opened it."""
        if self._client is not None and self._owned:
            self._client.close()
        self._client = None


Backend = SequentialBackend | ProcessBackend | DaskBackend


def make_backend(workers: int = 1, scheduler: Any = None) -> Backend:
    """The backend for ``workers`` local processes or a Dask ``scheduler``."""
    if isinstance(workers, bool) or not isinstance(workers, int) or workers < 1:
        raise ParameterError(f"workers must be a positive integer, got {workers!r}")
    if scheduler is not None:
        if workers != 1:
            raise ParameterError("give either workers (local processes) or a Dask scheduler")
        return DaskBackend(scheduler)
    return ProcessBackend(workers) if workers > 1 else SequentialBackend()


class _SeedPlan:
    """Which of a sweep's episodes to run and which to repeat from another seed.

    An episode whose seed reached nothing (``used_seed`` false in its record) stands for
    every seed of its setting (:func:`repeated_record`). :meth:`first` gives the tasks to run
    at once: the first seed of each setting not known yet, and every seed of the settings
    known to use theirs. :attr:`rest` holds the other seeds of the settings whose first one
    is still running, to run or repeat once it is known (after all of :meth:`first`'s: a
    sweep's workers may idle for the longest first episode). With ``every_seed`` every
    episode runs.
    """

    def __init__(self, done: Mapping[tuple, Mapping[str, Any]], every_seed: bool) -> None:
        self.every_seed = every_seed
        self.sources: dict[tuple, Mapping[str, Any]] = {}
        self.seeded: set[tuple] = set()
        if not every_seed:
            for key, record in done.items():
                if record.get("used_seed") is False:
                    self.sources.setdefault(_setting(key), record)
                elif record.get("used_seed"):
                    self.seeded.add(_setting(key))
        self.rest: list[EpisodeTask] = []

    def first(self, todo: Sequence[EpisodeTask]) -> list[EpisodeTask]:
        """The tasks to run or repeat now (the others go to :attr:`rest`)."""
        if self.every_seed:
            return list(todo)
        now, probing = [], set()
        for task in todo:
            setting = _setting(task.key)
            if setting in probing:
                self.rest.append(task)
                continue
            if setting not in self.sources and setting not in self.seeded:
                probing.add(setting)
            now.append(task)
        return now

    def repeats(self, batch: Sequence[EpisodeTask]) -> Iterator[tuple[EpisodeTask, dict]]:
        """The tasks of ``batch`` whose setting has a seedless episode, with their records."""
        for task in batch:  # (no sources with every_seed: see __init__ and learn)
            source = self.sources.get(_setting(task.key))
            if source is not None:
                yield task, repeated_record(source, task)

    def learn(self, task: EpisodeTask, record: Mapping[str, Any]) -> None:
        """Note a finished episode: when it drew nothing from its seed, it stands for the
        other seeds of its setting."""
        if not self.every_seed and record.get("used_seed") is False:
            self.sources.setdefault(_setting(task.key), record)


def _drawn_now(
    tasks: Sequence[EpisodeTask],
    done: Mapping[tuple, Mapping[str, Any]],
    kept: Mapping[tuple, EpisodeResult],
    seed: int,
    backend: Backend,
) -> bool:
    """Whether the path figures can be drawn while workers run the other seeds: episodes
    run elsewhere than in this process, and this sweep has every episode the figures draw
    (``seed``'s, each run now), so drawing them reruns nothing."""
    if isinstance(backend, SequentialBackend):
        return False
    return all(
        t.key in kept
        for t in tasks
        if t.seed == seed and done.get(t.key, {}).get("status") not in (None, "error")
    )


class _Background(threading.Thread):
    """``fn(*args)`` in a thread of its own; :meth:`result` waits for it and returns its
    value or raises its exception. A daemon: a sweep stopped by Ctrl-C does not wait for
    it (the figures are written whole or not at all)."""

    def __init__(self, fn: Any, *args: Any) -> None:
        super().__init__(daemon=True)
        self._call = (fn, args)
        self._value: Any = None
        self._error: BaseException | None = None
        self.start()

    def run(self) -> None:
        fn, args = self._call
        try:
            self._value = fn(*args, progress=False)
        except BaseException as exc:  # handed to the caller of result()
            self._error = exc

    def result(self) -> Any:
        self.join()
        if self._error is not None:
            raise self._error
        return self._value


@dataclass
class SweepOutcome:
    """What :func:`sweep` did: the sweep's records and how many were run, repeated from
    another seed (:func:`repeated_record`), skipped, failed."""

    records: list[dict[str, Any]]
    total: int
    already_done: int
    ran: int
    errors: int
    repeated: int = 0
    failed: list[tuple[EpisodeTask, str]] = field(default_factory=list)
    figures: list[Path] = field(default_factory=list)
    out: Path = Path()
    seconds: float = 0.0


def progress_bar(total: int, enabled: bool, desc: str) -> Any:
    """A tqdm bar with ETA on stderr (disabled when not ``enabled`` or nothing to do)."""
    from tqdm.auto import tqdm

    return tqdm(
        total=total,
        desc=desc,
        unit="ep",
        file=sys.stderr,
        disable=not enabled or total == 0,
        dynamic_ncols=True,
        smoothing=0.05,
    )


def _check_params(planners: Sequence[str], params: Mapping[str, Any]) -> None:
    """Build each planner once so bad parameters fail before the sweep starts."""
    from wolfnav.planners import make

    for name in planners:
        make(name, **params)


def _out_dir(out: str | os.PathLike[str]) -> Path:
    path = Path(out)
    if path.exists() and not path.is_dir():
        raise ParameterError(f"{path}: exists and is not a folder")
    try:
        path.mkdir(parents=True, exist_ok=True)
    except OSError as exc:
        raise ParameterError(f"{path}: cannot create the folder ({exc.strerror})") from None
    return path


def numpy_call_ns() -> float:
    """The time (ns) of one small NumPy call, adding two 10-element arrays (best of 5 x 2000).

    A control step is mostly such calls, so this is the machine's speed for it; logged with
    every run, it lets the wall times of runs on a machine whose speed drifts be compared.
    """
    a = np.ones(10)
    best = math.inf
    for _ in range(5):
        started = time.perf_counter()
        for _ in range(2000):
            a + a
        best = min(best, time.perf_counter() - started)
    return round(best / 2000 * 1e9, 1)


def _run_entry(
    backend: str,
    counts: tuple[int, int, int],
    started: float,
    complete: bool,
    speed_before: float,
) -> dict[str, Any]:
    """The ``runs.jsonl`` line of one invocation (``docs/bench.md``); ``counts`` are the
    episodes run, repeated from another seed and found already done."""
    ran, repeated, already = counts
    return {
        "finished": time.strftime("%Y-%m-%dT%H:%M:%S%z"),
        "wolfnav_version": __version__,
        "backend": backend,
        "compiled_kernels": jit_enabled(),
        "episodes_run": ran,
        "episodes_repeated": repeated,
        "already_done": already,
        "episodes_wall_s": round(time.perf_counter() - started, 3),
        "interrupted": not complete,
        "numpy_add_ns": [speed_before, numpy_call_ns()],
    }


def sweep(
    scenarios: ScenarioSpec | Sequence[ScenarioSpec],
    planners: str | Sequence[str],
    seeds: int | str | Sequence[int],
    *,
    out: str | os.PathLike[str],
    workers: int = 1,
    scheduler: Any = None,
    params: Mapping[str, Any] | None = None,
    max_steps: int | None = None,
    progress: bool = True,
    figures: bool = True,
    retry_errors: bool = False,
    every_seed: bool = False,
) -> SweepOutcome:
    """Run a sweep (see :func:`run_sweep`) and report what was run and what was skipped."""
    from wolfnav.bench.figures import FIGURES_DIR, figure_seed, path_figures
    from wolfnav.bench.report import summarize

    started = time.perf_counter()
    scenario_list = resolve_scenarios(scenarios)
    planner_list = resolve_planners(planners)
    seed_list = parse_seeds(seeds)
    count = len(scenario_list) * len(planner_list) * len(seed_list)
    if count > MAX_EPISODES:
        raise ParameterError(
            f"a sweep of {len(scenario_list)} scenario(s) x {len(planner_list)} planner(s) x "
            f"{len(seed_list)} seed(s) is {count} episodes, more than the {MAX_EPISODES} "
            "allowed in one folder; split it"
        )
    plain_params = normalize_params(params)
    steps = check_max_steps(max_steps)
    backend = make_backend(workers, scheduler)
    _check_params(planner_list, plain_params)
    folder = _out_dir(out)

    tasks = make_tasks(scenario_list, planner_list, seed_list, plain_params, steps)
    previous, _ = read_records(results_path(folder))
    done = latest(previous)
    if retry_errors:
        done = {k: r for k, r in done.items() if r.get("status") != "error"}
    if every_seed:  # the repeated records are run now
        done = {k: r for k, r in done.items() if r.get("same_as_seed") is None}
    fig_seed = figure_seed(seed_list)
    todo = [replace(t, keep=figures and t.seed == fig_seed) for t in tasks if t.key not in done]
    todo.sort(key=lambda t: t.seed)
    already = len(tasks) - len(todo)
    if progress:
        print(
            f"wolfnav bench: {len(tasks)} episodes ({len(scenario_list)} scenario(s) x "
            f"{len(planner_list)} planner(s) x {len(seed_list)} seed(s)): {already} already done "
            f"in {results_path(folder)}, {len(todo)} to run ({backend.name})",
            file=sys.stderr,
            flush=True,
        )

    kept: dict[tuple, EpisodeResult] = {}
    speed_before = numpy_call_ns() if todo else math.nan
    loop_started = time.perf_counter()
    failed: list[tuple[EpisodeTask, str]] = []
    counts = {"ran": 0, "errors": 0, "repeated": 0}
    interrupted = True
    entry: dict[str, Any] | None = None
    drawing: _Background | None = None

    def run_counts() -> tuple[int, int, int]:
        return counts["ran"], counts["repeated"], already

    try:
        with ResultsLog(folder) as log:
            if todo:
                backend.start()
            with progress_bar(len(todo), progress, "episodes") as bar:
                plan = _SeedPlan(done, every_seed)
                first = plan.first(todo)

                def record(task: EpisodeTask, rec: dict[str, Any]) -> None:
                    log.append(rec)
                    done[task.key] = rec
                    bar.update(1)

                def run(batch: list[EpisodeTask]) -> None:
                    for task, repeat in plan.repeats(batch):
                        record(task, repeat)
                        counts["repeated"] += 1
                    runnable = [t for t in batch if t.key not in done]
                    with closing(backend.run(runnable)) as stream:
                        for task, outcome, exc in stream:
                            if outcome is None:
                                failed.append((task, f"{type(exc).__name__}: {exc}"))
                                bar.update(1)
                                continue
                            rec, result = outcome
                            record(task, rec)
                            plan.learn(task, rec)
                            counts["ran"] += 1
                            counts["errors"] += rec["status"] == "error"
                            if result is not None:
                                kept[task.key] = result
                            bar.set_postfix(errors=counts["errors"], refresh=False)

                run(first)
                if figures and plan.rest and _drawn_now(tasks, done, kept, fig_seed, backend):
                    drawing = _Background(
                        path_figures, folder / FIGURES_DIR, tasks, done, kept, fig_seed, backend
                    )
                run(plan.rest)
        if counts["ran"] or counts["repeated"]:
            entry = _run_entry(backend.name, run_counts(), loop_started, True, speed_before)
        # (Matplotlib in one thread at a time: the path figures are finished first; an
        # error of theirs is raised once the summary is written.)
        if drawing is not None:
            drawing.join()
        summary = summarize(folder, figures=figures)
        written = list(summary.figures)
        paths = drawing.result() if drawing is not None else None
        if figures and paths is None:
            paths = path_figures(
                folder / FIGURES_DIR, tasks, done, kept, fig_seed, backend, progress=progress
            )
        written += paths or []
        interrupted = False
    except KeyboardInterrupt:
        drawing = None  # not waited for: it writes each figure whole or not at all
        raise
    finally:
        if drawing is not None:
            drawing.join()  # an error stopped the sweep: no drawing outlives it
        # Logged also when interrupted: its episodes are in the results file.
        if counts["ran"] or counts["repeated"]:
            if entry is None:
                entry = _run_entry(backend.name, run_counts(), loop_started, False, speed_before)
            log_run(folder, entry)
        backend.close(interrupted=interrupted)

    records = [done[t.key] for t in tasks if t.key in done]
    report = SweepOutcome(
        records=records,
        total=len(tasks),
        already_done=already,
        ran=counts["ran"],
        errors=counts["errors"],
        repeated=counts["repeated"],
        failed=failed,
        figures=written,
        out=folder,
        seconds=time.perf_counter() - started,
    )
    if failed:
        task, message = failed[0]
        raise WolfnavError(
            f"{len(failed)} episode(s) could not run on {backend.name} (first: {task.planner} "
            f"on {task.scenario_name}, seed {task.seed}: {message}); the {len(records)} "
            f"finished ones are in {results_path(folder)}; run again to resume"
        )
    return report


def run_sweep(
    scenarios: ScenarioSpec | Sequence[ScenarioSpec],
    planners: str | Sequence[str],
    seeds: int | str | Sequence[int],
    *,
    out: str | os.PathLike[str],
    workers: int = 1,
    scheduler: Any = None,
    params: Mapping[str, Any] | None = None,
    max_steps: int | None = None,
    progress: bool = True,
    figures: bool = True,
    retry_errors: bool = False,
    every_seed: bool = False,
) -> list[dict[str, Any]]:
    """Run every scenario x planner x seed episode not yet in ``out/results.jsonl``.

    ``scenarios``: ``"paper"``, built-in names, YAML paths or folders (a comma-separated
    string or a sequence; ``Scenario`` objects and mappings too). ``planners``: ``"all"``
    or names. ``seeds``: a count N (0..N-1), ``"A-B"``, ``"1,4,9"`` or a sequence.
    ``workers`` > 1 runs local processes; ``scheduler`` (an address or a
    ``distributed.Client``) runs on a Dask cluster. ``params`` go to every planner.
    Writes ``summary.md``, ``summary.csv``, ``enhancement.csv`` and, with ``figures``, the
    figures. ``retry_errors`` runs episodes recorded as ``error`` again. An episode that
    drew nothing from its seed (deterministic planner, no sensor noise) is recorded for the
    other seeds of its setting without running them, marked ``same_as_seed``
    (:func:`repeated_record`); ``every_seed`` runs them all. Returns the
    sweep's records (scenario, planner, seed order), including those found already done.
    """
    return sweep(
        scenarios,
        planners,
        seeds,
        out=out,
        workers=workers,
        scheduler=scheduler,
        params=params,
        max_steps=max_steps,
        progress=progress,
        figures=figures,
        retry_errors=retry_errors,
        every_seed=every_seed,
    ).records
