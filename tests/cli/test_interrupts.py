"""Ctrl-C, for real: a SIGINT sent to ``python -m wolfnav.cli.main`` stops it within a few
seconds with one line and exit status 130; a sweep keeps its finished records, says how to
resume, and the same command resumes without running them again."""

from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

import wolfnav

SRC = str(Path(wolfnav.__file__).resolve().parents[1])
STOP_S = 5.0  # from SIGINT to exit (measured: 0.3-1.5 s on a loaded 2-core machine)
# About 0.2-0.4 s an episode: a sweep of these outlasts any test.
SWEEP = ["--scenarios", "paper-map5-maze", "--planners", "mgwo", "--seeds", "300"]


def start(*args: str) -> subprocess.Popen[str]:
    env = {**os.environ, "PYTHONPATH": os.pathsep.join([SRC, os.environ.get("PYTHONPATH", "")])}
    return subprocess.Popen(
        [sys.executable, "-m", "wolfnav.cli.main", *args],
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
        env=env,
    )


def wait_until_in_main(proc: subprocess.Popen[str], timeout: float = 60.0) -> None:
    """Until the process has loaded Numba, which ``wolfnav.cli.main`` imports only inside
    ``main()`` (where Ctrl-C is ours: before it, during Python's own start-up, it is not),
    then one more second; where there is no /proc, three seconds."""
    maps = Path(f"/proc/{proc.pid}/maps")
    if not maps.exists():
        time.sleep(3.0)
        return
    deadline = time.monotonic() + timeout
    while "numba" not in maps.read_text():
        assert proc.poll() is None, proc.communicate()
        assert time.monotonic() < deadline, "Numba not loaded"
        time.sleep(0.05)
    time.sleep(1.0)


def records(out: Path) -> list[dict]:
    path = out / "results.jsonl"
    if not path.exists():
        return []
    return [json.loads(line) for line in path.read_text().splitlines() if line.endswith("}")]


def wait_for_records(proc: subprocess.Popen[str], out: Path, n: int, timeout: float = 180.0):
    deadline = time.monotonic() + timeout
    while len(records(out)) < n:
        assert proc.poll() is None, proc.communicate()
        assert time.monotonic() < deadline, f"no {n} records in {timeout} s"
        time.sleep(0.05)


def interrupt(proc: subprocess.Popen[str]) -> tuple[int, str, str, float]:
    """SIGINT; the exit status, stdout, stderr and the seconds it took to stop.

    The status is 130, as a shell shows it: wolfnav returns 130; when the interrupt came
    while modules were still being imported, CPython sometimes ends the process by SIGINT
    itself after wolfnav's line (measured: status -2, the one line, no traceback), which a
    shell shows as 130 too."""
    sent = time.monotonic()
    proc.send_signal(signal.SIGINT)
    stdout, stderr = proc.communicate(timeout=60)
    code = 128 + signal.SIGINT if proc.returncode == -signal.SIGINT else proc.returncode
    return code, stdout, stderr, time.monotonic() - sent


def last_line(stderr: str) -> str:
    return stderr.replace("\r", "\n").strip().splitlines()[-1]


def check_sweep_interrupt(out: Path, *extra: str) -> list[dict]:
    proc = start("bench", *SWEEP, "--out", str(out), "--no-figures", *extra)
    wait_for_records(proc, out, 1)
    code, _, stderr, seconds = interrupt(proc)
    kept = records(out)
    assert (code, "Traceback" not in stderr) == (130, True), stderr
    assert seconds < STOP_S
    assert last_line(stderr) == (
        f"wolfnav: interrupted; the sweep's finished episodes ({len(kept)} of 300) are in "
        f"{out / 'results.jsonl'}; run the same sweep again to resume (finished episodes "
        "are skipped)"
    )
    assert len((out / "results.jsonl").read_text().splitlines()) == len(kept)  # none cut
    return kept


def test_ctrl_c_stops_a_sweep_keeps_its_records_and_the_same_command_resumes(tmp_path):
    out = tmp_path / "out"
    kept = check_sweep_interrupt(out)
    assert kept

    again = start("bench", *SWEEP, "--out", str(out), "--no-figures")
    wait_for_records(again, out, len(kept) + 1)
    code, _, stderr, _ = interrupt(again)
    assert code == 130
    assert f": {len(kept)} already done in {out / 'results.jsonl'}, {300 - len(kept)} to run" in (
        stderr
    )
    seeds = [r["seed"] for r in records(out)]
    assert seeds[: len(kept)] == [r["seed"] for r in kept]
    assert len(seeds) > len(kept) and len(set(seeds)) == len(seeds)  # none run twice


@pytest.mark.slow  # worker processes: about 15-30 s
def test_ctrl_c_stops_a_sweep_on_local_workers(tmp_path):
    kept = check_sweep_interrupt(tmp_path / "out", "--workers", "2")
    assert len({r["seed"] for r in kept}) == len(kept)


def test_ctrl_c_stops_wolfnav_run_in_one_line():
    proc = start("run", "paper-map5-maze", "--param", "n_agents=200", "--param", "n_iter=200")
    wait_until_in_main(proc)  # start-up or the episode: either is interrupted the same way
    code, stdout, stderr, seconds = interrupt(proc)
    assert (code, stdout, stderr) == (130, "", "wolfnav: interrupted\n"), stderr
    assert seconds < STOP_S


def test_ctrl_c_stops_wolfnav_optimize_in_one_line():
    proc = start("optimize", "--seeds", "1000", "--iterations", "2000", "--json")
    wait_until_in_main(proc)
    code, stdout, stderr, seconds = interrupt(proc)
    assert (code, stdout, "Traceback" in stderr) == (130, "", False), stderr
    assert last_line(stderr) == "wolfnav: interrupted"
    assert seconds < STOP_S


# About 6 s of episode on a quiet 2-core machine, so that the interrupts below land in it
# (with 100 iterations the episode ended before the later one on a quiet machine).
BIG_PACK = ("run", "paper-map5-maze", "--param", "n_agents=100", "--param", "n_iter=400")


@pytest.fixture(scope="module")
def big_pack_compiled() -> None:
    """The episode run once to its end: every kernel it uses is compiled and cached, so the
    interrupts below land in the episode, not in Numba's compiler (where a Ctrl-C that
    arrives inside LLVM's ctypes callback is ignored by CPython: ``docs/bench.md``)."""
    proc = start(*BIG_PACK)
    proc.communicate(timeout=600)


@pytest.mark.parametrize("delay", [0.5, 1.5])
def test_a_ctrl_c_mid_episode_never_crashes(delay, big_pack_compiled):
    """SIGINT while the control steps of a large pack run in compiled code: before no
    kernel returned to Python an object that Numba builds by running Python code (a
    NamedTuple), this killed the process with SIGSEGV in 3 of 5 tries (measured), or
    became a SystemError."""
    proc = start(*BIG_PACK)
    wait_until_in_main(proc)
    time.sleep(delay)
    code, stdout, stderr, seconds = interrupt(proc)
    assert (code, stdout, stderr) == (130, "", "wolfnav: interrupted\n"), stderr[-2000:]
    assert seconds < STOP_S
