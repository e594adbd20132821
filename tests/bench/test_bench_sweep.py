"""Sweeps: the results file, resuming, error episodes, local processes."""

from __future__ import annotations

import json
import multiprocessing

import pytest

from wolfnav import __version__
from wolfnav.bench import backends as bench_backends
from wolfnav.bench import load_results, run_sweep, scenario_hash, sweep
from wolfnav.bench import runner as bench_runner
from wolfnav.bench import tasks as bench_tasks
from wolfnav.bench.config import make_tasks
from wolfnav.bench.results import METRIC_FIELDS, TIMING_FIELDS, read_runs
from wolfnav.errors import ParameterError

FAST = {"progress": False, "figures": False}
CONTRACT = (
    "status",
    "path_length",
    "steps",
    "sim_time",
    "collisions",
    "collided_with",
    "min_clearance",
    "total_turn",
    "plan_ms_median",
    "plan_ms_p99",
    "optimal_length",
    "length_ratio",
    "final_distance",
    "dithering",
)


def lines(out):
    return (out / "results.jsonl").read_text().splitlines()


def without_timings(records):
    return [{k: v for k, v in r.items() if k not in TIMING_FIELDS} for r in records]


def test_every_episode_is_recorded_with_its_configuration(tmp_path, tiny):
    out = tmp_path / "out"
    records = run_sweep(tiny, "mgwo,apso", 2, out=out, max_steps=25, **FAST)
    assert [(r["planner"], r["seed"]) for r in records] == [
        ("mgwo", 0),
        ("mgwo", 1),
        ("apso", 0),
        ("apso", 1),
    ]
    written = [json.loads(line) for line in lines(out)]
    assert len(written) == 4
    for record in written:
        assert record["scenario"] == "tiny"
        assert record["scenario_hash"] == scenario_hash(tiny)
        assert record["params"] == {} and record["max_steps"] == 25
        assert record["wolfnav_version"] == __version__
        assert record["max_speed"] == tiny.robot.max_speed
        assert set(CONTRACT) <= set(record)
        assert record["status"] == "timeout" and record["steps"] == 25
        assert record["error"] is None and record["wall_s"] > 0 and record["cpu_s"] > 0
    assert sorted(map(json.dumps, written)) == sorted(map(json.dumps, records))


def test_a_repeated_run_does_nothing_and_says_so(tmp_path, tiny, capsys):
    out = tmp_path / "out"
    first = run_sweep(tiny, "mgwo", 3, out=out, max_steps=20, **FAST)
    outcome = sweep(tiny, "mgwo", 3, out=out, max_steps=20, figures=False)
    assert (outcome.ran, outcome.already_done, outcome.total) == (0, 3, 3)
    assert outcome.records == first
    assert len(lines(out)) == 3
    assert "3 already done" in capsys.readouterr().err
    # Only the run that ran something is in the run log.
    (run,) = read_runs(out)
    assert (run["episodes_run"], run["already_done"]) == (3, 0)
    assert run["backend"] == "sequential" and run["episodes_wall_s"] > 0
    assert run["interrupted"] is False
    before, after = run["numpy_add_ns"]
    assert 0 < before < 1e6 and 0 < after < 1e6
    assert run["wolfnav_version"] == __version__ and isinstance(run["compiled_kernels"], bool)


def test_an_interrupted_run_resumes_where_it_stopped(tmp_path, tiny):
    out = tmp_path / "out"
    full = run_sweep(tiny, "mgwo", 4, out=out, max_steps=20, **FAST)
    kept = lines(out)[:2]
    (out / "results.jsonl").write_text("\n".join(kept) + "\n" + kept[0][:40])
    outcome = sweep(tiny, "mgwo", 4, out=out, max_steps=20, **FAST)
    assert (outcome.ran, outcome.already_done) == (2, 2)
    assert len(lines(out)) == 4
    assert all(json.loads(line) for line in lines(out))
    assert without_timings(load_results(out)) == without_timings(
        sorted(full, key=lambda r: r["seed"] not in (0, 1))
    )


def test_an_interrupted_run_is_in_the_run_log(tmp_path, tiny, monkeypatch):
    """Ctrl-C after two episodes: both are in the results and the run log says so."""
    real = bench_tasks.simulate

    def interrupted_at_seed_2(scenario, planner, seed, **kwargs):
        if seed == 2:
            raise KeyboardInterrupt
        return real(scenario, planner, seed, **kwargs)

    monkeypatch.setattr(bench_tasks, "simulate", interrupted_at_seed_2)
    out = tmp_path / "out"
    with pytest.raises(KeyboardInterrupt):
        sweep(tiny, "mgwo", 4, out=out, max_steps=15, **FAST)
    (run,) = read_runs(out)
    assert (run["episodes_run"], run["interrupted"]) == (2, True)
    assert len(lines(out)) == 2


def test_ctrl_c_inside_a_kernel_stops_the_sweep_instead_of_recording_an_error(
    tmp_path, tiny, monkeypatch
):
    """A Ctrl-C that lands while compiled code runs reaches Python as a SystemError caused
    by the KeyboardInterrupt; the sweep stops on it, as on the interrupt itself."""
    real = bench_tasks.simulate

    def interrupted_in_a_kernel_at_seed_1(scenario, planner, seed, **kwargs):
        if seed == 1:
            try:
                raise KeyboardInterrupt
            except KeyboardInterrupt as ctrl_c:
                raise SystemError("returned a result with an exception set") from ctrl_c
        return real(scenario, planner, seed, **kwargs)

    monkeypatch.setattr(bench_tasks, "simulate", interrupted_in_a_kernel_at_seed_1)
    out = tmp_path / "out"
    with pytest.raises(KeyboardInterrupt):
        sweep(tiny, "mgwo", 4, out=out, max_steps=15, **FAST)
    assert len(lines(out)) == 1
    assert json.loads(lines(out)[0])["error"] is None


def test_params_and_step_limit_are_part_of_the_key(tmp_path, tiny):
    out = tmp_path / "out"
    run_sweep(tiny, "mgwo", 1, out=out, max_steps=10, **FAST)
    assert sweep(tiny, "mgwo", 1, out=out, max_steps=12, **FAST).ran == 1
    again = sweep(tiny, "mgwo", 1, out=out, max_steps=12, params={"n_agents": 4}, **FAST)
    assert again.ran == 1
    assert again.records[0]["params"] == {"n_agents": 4}
    assert len(load_results(out)) == 3


def test_an_episode_that_raises_is_recorded_and_the_sweep_goes_on(tmp_path, tiny, monkeypatch):
    real = bench_tasks.simulate

    def flaky(scenario, planner, seed, **kwargs):
        if seed == 1:
            raise RuntimeError("sensor on fire")
        return real(scenario, planner, seed, **kwargs)

    monkeypatch.setattr(bench_tasks, "simulate", flaky)
    out = tmp_path / "out"
    outcome = sweep(tiny, "mgwo", 3, out=out, max_steps=15, **FAST)
    assert (outcome.ran, outcome.errors) == (3, 1)
    failed = next(r for r in outcome.records if r["seed"] == 1)
    assert failed["status"] == "error"
    assert failed["error"] == "RuntimeError: sensor on fire"
    assert all(failed[m] is None for m in METRIC_FIELDS if m != "status")
    assert [r["status"] for r in outcome.records if r["seed"] != 1] == ["timeout", "timeout"]
    assert sweep(tiny, "mgwo", 3, out=out, max_steps=15, **FAST).ran == 0

    monkeypatch.setattr(bench_tasks, "simulate", real)
    retried = sweep(tiny, "mgwo", 3, out=out, max_steps=15, retry_errors=True, **FAST)
    assert (retried.ran, retried.errors) == (1, 0)
    assert [r["status"] for r in load_results(out)] == ["timeout"] * 3


def test_local_processes_give_the_sequential_results(tmp_path, tiny):
    kwargs = {"max_steps": 30, **FAST}
    sequential = run_sweep(tiny, "mgwo,apf", 3, out=tmp_path / "seq", **kwargs)
    parallel = run_sweep(tiny, "mgwo,apf", 3, out=tmp_path / "par", workers=2, **kwargs)
    assert without_timings(parallel) == without_timings(sequential)
    assert len(lines(tmp_path / "par")) == 6
    assert [r["same_as_seed"] for r in parallel[3:]] == [None, 0, 0]


@pytest.mark.skipif("fork" not in multiprocessing.get_all_start_methods(), reason="no fork")
def test_the_worker_processes_run_one_blas_thread_each(monkeypatch, tiny):
    """Each local worker limits its BLAS (and OpenMP) libraries to one thread: a worker has
    a core, and the libraries' own threads would spin on the other workers' cores. (Forked
    workers, so that they answer with the patched run_task.)"""
    from threadpoolctl import threadpool_info

    monkeypatch.setattr(bench_backends, "run_task", lambda task: (threadpool_info(), None))
    backend = bench_backends.ProcessBackend(2, context="fork")
    tasks = make_tasks([tiny], ["mgwo"], [0, 1], {}, 5)
    try:
        answers = [outcome[0] for _, outcome, _ in backend.run(tasks)]
    finally:
        backend.close()
    if not any(answers):
        pytest.skip("threadpoolctl finds no BLAS or OpenMP library on this machine")
    assert len(answers) == 2
    assert all(pool["num_threads"] == 1 for pools in answers for pool in pools)


@pytest.mark.slow  # worker processes and figures: about 20-35 s
def test_path_figures_drawn_beside_the_workers_are_the_sequential_ones(monkeypatch, tmp_path, tiny):
    """With worker processes the path figures are drawn while the other seeds run (the
    figure seed's episodes all ran first); the figures are the sequential sweep's, byte for
    byte."""
    drawn = []
    start = bench_runner._Background.start

    def counting(self):
        fn = self._call[0]
        drawn.append(getattr(fn, "func", fn).__name__)  # a functools.partial's function
        start(self)

    monkeypatch.setattr(bench_runner._Background, "start", counting)
    kwargs = {"max_steps": 30, "progress": False}
    sequential = sweep(tiny, "mgwo,apf", 3, out=tmp_path / "seq", **kwargs)
    assert drawn == []
    parallel = sweep(tiny, "mgwo,apf", 3, out=tmp_path / "par", workers=2, **kwargs)
    assert drawn == ["path_figures"]
    names = [p.name for p in sequential.figures]
    assert names == [p.name for p in parallel.figures] and any("paths" in n for n in names)
    for a, b in zip(sequential.figures, parallel.figures, strict=True):
        assert a.read_bytes() == b.read_bytes()


@pytest.mark.slow  # worker processes and figures: about 20-35 s
def test_a_path_figure_error_beside_the_workers_comes_after_the_summary(
    monkeypatch, tmp_path, tiny
):
    """The figures drawn beside the workers fail: the summary is written all the same, then
    the sweep raises their error (as when they are drawn after the summary)."""

    def broken(*args, **kwargs):
        raise ParameterError("cannot draw")

    monkeypatch.setattr(bench_runner, "path_figures", broken)
    out = tmp_path / "out"
    with pytest.raises(ParameterError, match="cannot draw"):
        sweep(tiny, "mgwo,apf", 3, out=out, workers=2, max_steps=30, progress=False)
    assert (out / "summary.md").is_file() and len(lines(out)) == 6


def test_bad_configurations_fail_before_any_episode(tmp_path, tiny):
    out = tmp_path / "out"
    with pytest.raises(ParameterError, match="bogus"):
        run_sweep(tiny, "mgwo", 1, out=out, params={"bogus": 1}, **FAST)
    with pytest.raises(ParameterError, match="workers"):
        run_sweep(tiny, "mgwo", 1, out=out, workers=0, **FAST)
    with pytest.raises(ParameterError, match="either"):
        run_sweep(tiny, "mgwo", 1, out=out, workers=2, scheduler="tcp://x:1", **FAST)
    with pytest.raises(ParameterError, match="max_steps"):
        run_sweep(tiny, "mgwo", 1, out=out, max_steps=0, **FAST)
    assert not (out / "results.jsonl").exists()


def test_a_reached_sweep_writes_summaries_and_figures(tmp_path, tiny):
    out = tmp_path / "out"
    run_sweep(tiny, "mgwo,apso", 2, out=out, progress=False, figures=False)
    summary = (out / "summary.md").read_text()
    assert "## tiny" in summary and "Table 3" in summary
    assert "n/a (n = 2 < 6)" in summary
    assert not (out / "figures" / "tiny-paths.png").exists()

    outcome = sweep(tiny, "mgwo,apso", 2, out=out, progress=False)
    paths = out / "figures" / "tiny-paths.png"
    assert outcome.ran == 0
    assert paths.stat().st_size > 10_000
    assert (out / "figures" / "tiny-length-ratio.png").stat().st_size > 5_000
    manifest = json.loads((out / "figures" / "paths.json").read_text())
    assert len(manifest["tiny-paths.png"]) == 2

    stamp = paths.stat().st_mtime_ns
    sweep(tiny, "mgwo,apso", 2, out=out, progress=False)
    assert paths.stat().st_mtime_ns == stamp


SEED_FIELDS = ("used_seed", "same_as_seed")


def test_a_seedless_episode_stands_for_the_other_seeds(tmp_path, tiny):
    kwargs = {"max_steps": 40, **FAST}
    outcome = sweep(tiny, "apf,mgwo", 3, out=tmp_path / "reuse", **kwargs)
    assert (outcome.ran, outcome.repeated, outcome.total) == (4, 2, 6)
    every = sweep(tiny, "apf,mgwo", 3, out=tmp_path / "every", every_seed=True, **kwargs)
    assert (every.ran, every.repeated) == (6, 0)
    apf = [r for r in outcome.records if r["planner"] == "apf"]
    assert [(r["seed"], r["used_seed"], r["same_as_seed"]) for r in apf] == [
        (0, False, None),
        (1, False, 0),
        (2, False, 0),
    ]
    assert all(r["used_seed"] and r["same_as_seed"] is None for r in outcome.records[3:])

    def compared(records):
        ignored = (*TIMING_FIELDS, *SEED_FIELDS)
        return [{k: v for k, v in r.items() if k not in ignored} for r in records]

    assert compared(outcome.records) == compared(every.records)
    (run,) = read_runs(tmp_path / "reuse")
    assert (run["episodes_run"], run["episodes_repeated"]) == (4, 2)
    # On the same folder, --every-seed runs the repeated seeds.
    again = sweep(tiny, "apf,mgwo", 3, out=tmp_path / "reuse", every_seed=True, **kwargs)
    assert (again.ran, again.repeated, again.already_done) == (2, 0, 4)
    assert [r["same_as_seed"] for r in again.records] == [None] * 6
    assert compared(again.records) == compared(every.records)


def test_a_resumed_sweep_repeats_from_the_recorded_seedless_episode(tmp_path, tiny):
    out = tmp_path / "out"
    run_sweep(tiny, "apf", 2, out=out, max_steps=30, **FAST)
    outcome = sweep(tiny, "apf", "0-4", out=out, max_steps=30, **FAST)
    assert (outcome.ran, outcome.repeated, outcome.already_done) == (0, 3, 2)
    assert [r["same_as_seed"] for r in outcome.records] == [None, 0, 0, 0, 0]
    # Every record is accounted for in the run log, the repeated ones too.
    runs = read_runs(out)
    assert sum(r["episodes_run"] + r["episodes_repeated"] for r in runs) == 5
    # Records written before used_seed existed say nothing: the first new seed runs.
    old = [json.loads(line) for line in lines(out)][:1]
    for record in old:
        del record["used_seed"], record["same_as_seed"]
    (out / "results.jsonl").write_text("".join(json.dumps(r) + "\n" for r in old))
    outcome = sweep(tiny, "apf", "0-3", out=out, max_steps=30, **FAST)
    assert (outcome.ran, outcome.repeated) == (1, 2)
    assert [r.get("same_as_seed") for r in outcome.records] == [None, None, 1, 1]
