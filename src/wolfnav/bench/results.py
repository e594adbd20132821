"""``results.jsonl``: one JSON object per finished episode, appended and flushed as it ends.

A record holds the episode's configuration (scenario name and content hash, planner,
parameters as given and as resolved, seed, step limit, wolfnav version, the robot's top
speed for the score) and every metric of :class:`~wolfnav.sim.metrics.Metrics`, plus
``error`` (the message when the episode raised, status ``error``), ``wall_s`` and
``cpu_s`` (the episode's wall and CPU time). Reading keeps the last record of each
episode key and skips lines that are not whole records; the next run truncates a last
line cut short by an interrupted write before appending.
"""

from __future__ import annotations

import json
import os
import warnings
from collections.abc import Callable, Iterable, Mapping
from dataclasses import fields
from pathlib import Path
from typing import IO, Any

from wolfnav.bench.config import record_key
from wolfnav.errors import ParameterError
from wolfnav.sim.metrics import Metrics

RESULTS_FILE = "results.jsonl"
RUNS_FILE = "runs.jsonl"
METRIC_FIELDS = tuple(f.name for f in fields(Metrics))
CONFIG_FIELDS = (
    "scenario",
    "scenario_hash",
    "planner",
    "params",
    "planner_params",
    "seed",
    "max_steps",
    "wolfnav_version",
    "max_speed",
)
TIMING_FIELDS = ("plan_ms_median", "plan_ms_p99", "wall_s", "cpu_s")
_REQUIRED = ("scenario", "scenario_hash", "planner", "seed", "status")


def results_path(out: str | os.PathLike[str]) -> Path:
    """``out/results.jsonl``."""
    return Path(out) / RESULTS_FILE


def log_run(out: str | os.PathLike[str], run: Mapping[str, Any]) -> None:
    """Append one line to ``out/runs.jsonl``: what one ``wolfnav bench`` invocation ran and
    how long it took (the provenance of the records' timings)."""
    with open(Path(out) / RUNS_FILE, "a", encoding="utf-8") as fh:
        fh.write(json.dumps(dict(run)) + "\n")


def read_runs(out: str | os.PathLike[str]) -> list[dict[str, Any]]:
    """The run log of ``out`` (``[]`` when there is none); unreadable lines are skipped."""
    runs, _ = _read_json_lines(Path(out) / RUNS_FILE, lambda run: isinstance(run, dict))
    return runs


def _valid(record: Any) -> bool:
    if not isinstance(record, dict) or any(k not in record for k in _REQUIRED):
        return False
    seed = record["seed"]
    return isinstance(seed, int) and not isinstance(seed, bool)


def read_records(path: Path) -> tuple[list[dict[str, Any]], int]:
    """Every whole record of ``path`` in file order (``[]`` if missing), and the bad-line count."""
    return _read_json_lines(path, _valid)


def _read_json_lines(path: Path, valid: Callable[[Any], bool]) -> tuple[list[dict[str, Any]], int]:
    """The ``valid`` JSON lines of ``path`` in file order (``[]`` if missing), and how many
    lines were not."""
    if not path.exists():
        return [], 0
    records: list[dict[str, Any]] = []
    bad = 0
    try:
        text = path.read_text(encoding="utf-8", errors="replace")
    except OSError as exc:
        raise ParameterError(f"{path}: cannot read ({exc.strerror})") from None
    for line in text.splitlines():
        if not line.strip():
            continue
        try:
            record = json.loads(line)
        except ValueError:
            bad += 1
            continue
        if valid(record):
            records.append(record)
        else:
            bad += 1
    return records, bad


def latest(records: Iterable[Mapping[str, Any]]) -> dict[tuple, dict[str, Any]]:
    """The last record of each episode key, in first-seen key order."""
    out: dict[tuple, dict[str, Any]] = {}
    for record in records:
        out[record_key(record)] = dict(record)
    return out


def load_results(out: str | os.PathLike[str]) -> list[dict[str, Any]]:
    """The records of ``out/results.jsonl``: the last one of each episode, in file order."""
    path = results_path(out)
    if not path.is_file():
        raise ParameterError(f"{path}: no results file; run 'wolfnav bench --out {out}' first")
    records, bad = read_records(path)
    if bad:
        warnings.warn(f"{path}: skipped {bad} unreadable line(s)", stacklevel=2)
    return list(latest(records).values())


def _drop_cut_line(fh: IO[bytes]) -> None:
    """Truncate a last line left without its newline by an interrupted write."""
    size = fh.seek(0, os.SEEK_END)
    if size == 0:
        return
    fh.seek(size - 1)
    if fh.read(1) == b"\n":
        return
    keep = 0
    block = 1 << 16
    end = size
    while end > 0:
        start = max(0, end - block)
        fh.seek(start)
        chunk = fh.read(end - start)
        cut = chunk.rfind(b"\n")
        if cut >= 0:
            keep = start + cut + 1
            break
        end = start
    fh.truncate(keep)
    fh.seek(0, os.SEEK_END)


class ResultsLog:
    """``results.jsonl`` opened for appending, locked against a second writer."""

    def __init__(self, out: Path) -> None:
        self.path = results_path(out)
        self._fh: IO[bytes] | None = None

    def __enter__(self) -> ResultsLog:
        try:
            fh = open(self.path, "a+b")
        except OSError as exc:
            raise ParameterError(f"{self.path}: cannot open for writing ({exc.strerror})") from None
        try:
            import fcntl

            fcntl.flock(fh.fileno(), fcntl.LOCK_EX | fcntl.LOCK_NB)
        except ImportError:
            pass
        except OSError:
            fh.close()
            raise ParameterError(
                f"{self.path}: another 'wolfnav bench' is writing to this folder"
            ) from None
        _drop_cut_line(fh)
        self._fh = fh
        return self

    def append(self, record: Mapping[str, Any]) -> None:
        """Write one record as a line and flush it to the file."""
        if self._fh is None:
            raise RuntimeError("ResultsLog.append outside its with-block")
        self._fh.write((json.dumps(record, allow_nan=False) + "\n").encode("utf-8"))
        self._fh.flush()

    def __exit__(self, *exc: object) -> None:
        if self._fh is not None:
            self._fh.close()
            self._fh = None
