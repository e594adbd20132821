"""Local worker processes: a worker that dies is replaced and its episode run again once;
the kernels are warmed up before the progress bar starts."""

from __future__ import annotations

import json
import multiprocessing
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

import wolfnav
from wolfnav.bench import backends as bench_backends
from wolfnav.bench import runner as bench_runner
from wolfnav.bench import sweep
from wolfnav.bench.backends import WARM_UP_STEPS
from wolfnav.bench.config import make_tasks
from wolfnav.bench.runner import _EpisodeLoop
from wolfnav.bench.seeds import SeedPlan
from wolfnav.errors import WolfnavError
from wolfnav.world import scenario_from_dict

# The workers must run a run_task patched in this process: forked workers inherit it (the
# default start method, forkserver, would import the real one).
needs_fork = pytest.mark.skipif(
    "fork" not in multiprocessing.get_all_start_methods(), reason="no fork start method"
)


def dying(marker, times):
    """A run_task whose worker process dies (os._exit(3)) on seed 1, ``times`` times: the
    count is kept in a file, which the worker processes share."""
    real = bench_backends.run_task

    def run_task(task):
        if task.seed == 1 and task.max_steps != WARM_UP_STEPS:
            deaths = int(marker.read_text()) if marker.exists() else 0
            if deaths < times:
                marker.write_text(str(deaths + 1))
                os._exit(3)
        return real(task)

    return run_task


def run_all(backend, tasks):
    try:
        return list(backend.run(tasks))
    finally:
        backend.close()


@needs_fork
def test_a_worker_that_dies_is_replaced_and_its_episode_run_again(tmp_path, monkeypatch, tiny):
    monkeypatch.setattr(bench_backends, "run_task", dying(tmp_path / "deaths", times=1))
    tasks = make_tasks([tiny], ["mgwo"], [0, 1, 2, 3], {}, 12)
    backend = bench_backends.ProcessBackend(2, context="fork")
    completed = run_all(backend, tasks)
    assert sorted(task.seed for task, _, _ in completed) == [0, 1, 2, 3]
    assert all(exc is None for _, _, exc in completed)
    assert [r["status"] for _, (r, _), _ in completed] == ["timeout"] * 4
    assert [(task.seed, death) for task, death in backend.retried] == [(1, "exit status 3")]
    assert (tmp_path / "deaths").read_text() == "1"


@needs_fork
def test_an_episode_whose_worker_dies_twice_is_recorded_as_an_error(tmp_path, monkeypatch, tiny):
    monkeypatch.setattr(bench_backends, "run_task", dying(tmp_path / "deaths", times=2))
    tasks = make_tasks([tiny], ["mgwo"], [0, 1, 2], {}, 12)
    completed = run_all(bench_backends.ProcessBackend(2, context="fork"), tasks)
    records = {task.seed: record for task, (record, _), _ in completed}
    assert sorted(records) == [0, 1, 2]
    assert records[1]["status"] == "error"
    assert (
        records[1]["error"] == "the worker process died twice running this episode (exit status 3)"
    )
    assert records[1]["path_length"] is None and records[1]["seed"] == 1
    assert records[0]["status"] == records[2]["status"] == "timeout"


@needs_fork
def test_a_sweep_goes_on_past_a_dead_worker_and_keeps_every_record(tmp_path, monkeypatch, tiny):
    monkeypatch.setattr(bench_backends, "run_task", dying(tmp_path / "deaths", times=1))
    monkeypatch.setattr(
        bench_runner, "make_backend", lambda w, s: bench_backends.ProcessBackend(w, "fork")
    )
    out = tmp_path / "out"
    outcome = sweep(
        tiny, "mgwo", 4, out=out, workers=2, max_steps=12, progress=False, figures=False
    )
    assert (outcome.ran, outcome.errors, outcome.failed) == (4, 0, [])
    assert sorted(r["seed"] for r in outcome.records) == [0, 1, 2, 3]
    assert len((out / "results.jsonl").read_text().splitlines()) == 4


class CountingBar:
    def __init__(self):
        self.n = 0

    def update(self, n):
        self.n += n

    def set_postfix(self, **kwargs):
        pass


class Unreachable:
    """A backend whose second task never runs (as a Dask task lost with its cluster)."""

    name = "test"

    def run(self, tasks):
        yield tasks[0], bench_backends.run_task(tasks[0]), None
        yield tasks[1], None, OSError("cluster gone")


def test_the_bar_counts_only_the_episodes_that_ran(tmp_path, tiny):
    from wolfnav.bench.results import ResultsLog

    tasks = make_tasks([tiny], ["mgwo"], [0, 1], {}, 5)
    loop = _EpisodeLoop(Unreachable(), {}, SeedPlan({}, every_seed=True))
    bar = CountingBar()
    with ResultsLog(tmp_path) as log:
        loop.run(tasks, log, bar)
    assert (bar.n, loop.ran, len(loop.failed)) == (1, 1, 1)


def test_the_warm_up_runs_one_short_episode_per_planner_and_kind_of_world(tiny_dict):
    moving = tiny_dict("moving")
    moving["obstacles"].append(
        {
            "type": "circle",
            "center": [5.0, 2.0],
            "radius": 0.3,
            "motion": {"type": "linear", "velocity": [0.0, 0.2]},
        }
    )
    scenarios = [scenario_from_dict(d) for d in (tiny_dict("a"), tiny_dict("b", 4.0), moving)]
    tasks = make_tasks(scenarios, ["mgwo", "apf"], [0, 1, 2], {}, None)
    warm = bench_backends.warm_up_tasks(tasks)
    assert [(t.scenario_name, t.planner, t.seed) for t in warm] == [
        ("a", "mgwo", 0),
        ("a", "apf", 0),
        ("moving", "mgwo", 0),
        ("moving", "apf", 0),
    ]
    assert {t.max_steps for t in warm} == {WARM_UP_STEPS} and not any(t.keep for t in warm)


def test_the_bar_starts_after_the_warm_up(tmp_path, monkeypatch, tiny):
    events = []
    real_task, real_bar = bench_backends.run_task, bench_runner.progress_bar

    def run_task(task):
        events.append("warm-up" if task.max_steps == WARM_UP_STEPS else "episode")
        return real_task(task)

    def progress_bar(*args):
        events.append("bar")
        return real_bar(*args)

    monkeypatch.setattr(bench_backends, "run_task", run_task)
    monkeypatch.setattr(bench_runner, "progress_bar", progress_bar)
    sweep(tiny, "mgwo,apf", 2, out=tmp_path, max_steps=10, progress=False, figures=False)
    assert events[:3] == ["warm-up", "warm-up", "bar"]
    assert events.count("warm-up") == 2 and events.count("episode") >= 3


@needs_fork
def test_workers_that_die_as_they_start_stop_the_sweep_with_our_error(monkeypatch, tiny):
    parent, real = os.getpid(), bench_backends.run_task

    def dies_in_a_worker(task):
        if os.getpid() != parent:
            os._exit(4)
        return real(task)

    monkeypatch.setattr(bench_backends, "run_task", dies_in_a_worker)
    backend = bench_backends.ProcessBackend(2, context="fork")
    tasks = make_tasks([tiny], ["mgwo"], [0, 1], {}, 12)
    with pytest.raises(WolfnavError, match=r"die as they start \(exit status 4\)"):
        backend.start(bench_backends.warm_up_tasks(tasks))
        run_all(backend, tasks)
    backend.close(interrupted=True)


def descendants(pid: int) -> list[int]:
    """The processes below ``pid`` (from /proc)."""
    children: dict[int, list[int]] = {}
    for entry in filter(str.isdigit, os.listdir("/proc")):
        try:
            stat = Path(f"/proc/{entry}/stat").read_text().rsplit(")", 1)[1].split()
        except (OSError, IndexError):
            continue
        children.setdefault(int(stat[1]), []).append(int(entry))
    found, todo = [], [pid]
    while todo:
        below = children.get(todo.pop(), [])
        found += below
        todo += below
    return found


@pytest.mark.slow  # worker processes through the CLI: about 20-60 s
@pytest.mark.skipif(not Path("/proc/self/stat").exists(), reason="needs /proc")
def test_killing_a_worker_of_wolfnav_bench_does_not_stop_the_sweep(tmp_path):
    """The issue's experiment: SIGKILL to one of the two workers (forkserver, as a user
    runs them) after the first record; the sweep ends with every episode recorded once."""
    out = tmp_path / "out"
    src = str(Path(wolfnav.__file__).resolve().parents[1])
    env = {**os.environ, "PYTHONPATH": os.pathsep.join([src, os.environ.get("PYTHONPATH", "")])}
    args = ["--scenarios", "paper-map3-local-minima,paper-map5-maze", "--planners", "mgwo"]
    args += ["--seeds", "6", "--workers", "2", "--out", str(out), "--no-figures"]
    proc = subprocess.Popen(
        [sys.executable, "-m", "wolfnav.cli.main", "bench", *args, "--no-progress"],
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
        env=env,
    )
    results = out / "results.jsonl"
    deadline = time.monotonic() + 180
    while not (results.exists() and results.read_text().count("\n") >= 1):
        assert proc.poll() is None and time.monotonic() < deadline
        time.sleep(0.05)
    # The newest process below the sweep is a worker (after the forkserver and the
    # resource tracker).
    os.kill(max(descendants(proc.pid)), signal.SIGKILL)
    stdout, stderr = proc.communicate(timeout=300)
    assert proc.returncode == 0, stderr
    seeds = sorted((r["scenario"], r["seed"]) for r in map(json.loads, results.open()))
    assert len(seeds) == 12 and len(set(seeds)) == 12
    assert "Traceback" not in stderr
    assert "12 episodes: 12 run now (0 errors)" in stdout
