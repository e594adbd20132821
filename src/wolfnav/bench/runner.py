"""Running a sweep: every scenario x planner x seed, resumable, with its summary and figures.

The parent process owns ``results.jsonl``: a backend (:mod:`wolfnav.bench.backends`) runs
the episode tasks (:mod:`wolfnav.bench.tasks`) and returns records, which the parent appends
as each one completes, so an interrupted sweep loses at most the episodes in flight.
Episodes whose key is already in the file are not run again; episodes that drew nothing from
their seed stand for the other seeds of their setting (:mod:`wolfnav.bench.seeds`).
"""

from __future__ import annotations

import math
import os
import sys
import threading
import time
from collections.abc import Mapping, Sequence
from contextlib import closing
from dataclasses import dataclass, field, replace
from functools import partial
from pathlib import Path
from typing import Any

import numba
import numpy as np

from wolfnav import __version__
from wolfnav.bench.backends import Backend, SequentialBackend, make_backend, warm_up_tasks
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
from wolfnav.bench.figures import FIGURES_DIR, figure_seed, path_figures
from wolfnav.bench.progress import progress_bar
from wolfnav.bench.report import summarize
from wolfnav.bench.results import ResultsLog, latest, log_run, read_records, results_path
from wolfnav.bench.seeds import SeedPlan
from wolfnav.errors import ParameterError, WolfnavError
from wolfnav.planners import make
from wolfnav.sim import EpisodeResult

# One folder's results file is read whole at every resume: keep it to a few hundred MB.
MAX_EPISODES = 1_000_000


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


class _EpisodeLoop:
    """Runs batches of a sweep's tasks on a backend: each record is appended to the results
    log (and to ``done``) as it arrives, seeds that stand for others are repeated from their
    record (:class:`~wolfnav.bench.seeds.SeedPlan`), and the results the figures need are
    kept. Counts what it ran, repeated and could not run."""

    def __init__(self, backend: Backend, done: dict[tuple, Any], plan: SeedPlan) -> None:
        self.backend = backend
        self.done = done
        self.plan = plan
        self.kept: dict[tuple, EpisodeResult] = {}
        self.failed: list[tuple[EpisodeTask, str]] = []
        self.ran = self.errors = self.repeated = 0

    def _record(self, task: EpisodeTask, record: dict[str, Any], log: ResultsLog, bar: Any) -> None:
        log.append(record)
        self.done[task.key] = record
        bar.update(1)

    def run(self, batch: Sequence[EpisodeTask], log: ResultsLog, bar: Any) -> None:
        """Repeat or run every task of ``batch`` not done yet."""
        for task, repeat in self.plan.repeats(batch):
            self._record(task, repeat, log, bar)
            self.repeated += 1
        runnable = [t for t in batch if t.key not in self.done]
        with closing(self.backend.run(runnable)) as stream:
            for task, outcome, exc in stream:
                if outcome is None:  # not run: not counted by the bar
                    self.failed.append((task, f"{type(exc).__name__}: {exc}"))
                    continue
                record, result = outcome
                self._record(task, record, log, bar)
                self.plan.learn(task, record)
                self.ran += 1
                self.errors += record["status"] == "error"
                if result is not None:
                    self.kept[task.key] = result
                bar.set_postfix(errors=self.errors, refresh=False)


@dataclass
class SweepOutcome:
    """What :func:`sweep` did: the sweep's records and how many were run, repeated from
    another seed (:func:`~wolfnav.bench.seeds.repeated_record`), skipped, failed."""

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


def _check_params(planners: Sequence[str], params: Mapping[str, Any]) -> None:
    """Build each planner once so bad parameters fail before the sweep starts."""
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
        "compiled_kernels": not numba.config.DISABLE_JIT,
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
    row_figures: bool = False,
) -> SweepOutcome:
    """Run a sweep (see :func:`run_sweep`) and report what was run and what was skipped."""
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

    loop = _EpisodeLoop(backend, done, SeedPlan(done, every_seed))
    figure_args = (folder / FIGURES_DIR, tasks, done, loop.kept, fig_seed, backend)
    speed_before = numpy_call_ns() if todo else math.nan
    loop_started = time.perf_counter()
    interrupted = True
    entry: dict[str, Any] | None = None
    drawing: _Background | None = None

    def run_entry(complete: bool) -> dict[str, Any]:
        counts = (loop.ran, loop.repeated, already)
        return _run_entry(backend.name, counts, loop_started, complete, speed_before)

    try:
        with ResultsLog(folder) as log:
            if todo:
                backend.start(warm_up_tasks(todo))  # before the bar: its rate is the episodes'
            with progress_bar(len(todo), progress, "episodes") as bar:
                loop.run(loop.plan.first(todo), log, bar)
                if (
                    figures
                    and loop.plan.rest
                    and _drawn_now(tasks, done, loop.kept, fig_seed, backend)
                ):
                    drawing = _Background(
                        partial(path_figures, row_figures=row_figures), *figure_args
                    )
                loop.run(loop.plan.rest, log, bar)
        if loop.ran or loop.repeated:
            entry = run_entry(complete=True)
        # (Matplotlib in one thread at a time: the path figures are finished first; an
        # error of theirs is raised once the summary is written.)
        if drawing is not None:
            drawing.join()
        summary = summarize(folder, figures=figures, row_figures=row_figures, progress=progress)
        written = list(summary.figures)
        paths = drawing.result() if drawing is not None else None
        if figures and paths is None:
            paths = path_figures(*figure_args, row_figures=row_figures, progress=progress)
        written += paths or []
        interrupted = False
    except KeyboardInterrupt as exc:
        drawing = None  # not waited for: it writes each figure whole or not at all
        finished = sum(t.key in done for t in tasks)
        exc.add_note(
            f"the sweep's finished episodes ({finished} of {len(tasks)}) are in "
            f"{results_path(folder)}; "
            "run the same sweep again to resume (finished episodes are skipped)"
        )
        raise
    finally:
        if drawing is not None:
            drawing.join()  # an error stopped the sweep: no drawing outlives it
        # Logged also when interrupted: its episodes are in the results file.
        if loop.ran or loop.repeated:
            log_run(folder, entry or run_entry(complete=False))
        backend.close(interrupted=interrupted)

    records = [done[t.key] for t in tasks if t.key in done]
    report = SweepOutcome(
        records=records,
        total=len(tasks),
        already_done=already,
        ran=loop.ran,
        errors=loop.errors,
        repeated=loop.repeated,
        failed=loop.failed,
        figures=written,
        out=folder,
        seconds=time.perf_counter() - started,
    )
    if loop.failed:
        task, message = loop.failed[0]
        raise WolfnavError(
            f"{len(loop.failed)} episode(s) could not run on {backend.name} (first: {task.planner} "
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
    row_figures: bool = False,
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
    (:func:`~wolfnav.bench.seeds.repeated_record`); ``every_seed`` runs them all.
    ``row_figures`` also draws a path and a length-ratio figure for each ``.scen`` row
    (by default one length-ratio figure per map). Returns the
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
        row_figures=row_figures,
    ).records
