"""What a sweep runs: scenarios, planners and seeds from their command-line spellings.

An episode is identified by its :class:`EpisodeTask` key (the scenario's content hash,
the planner, its parameters, the seed and the step limit): two tasks with the same key
produce the same result, which is what lets a sweep resume.
"""

from __future__ import annotations

import hashlib
import json
import numbers
import os
from collections.abc import Iterable, Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from wolfnav.errors import ParameterError, ScenarioError
from wolfnav.planners import EXTERNAL, available, check_name
from wolfnav.world import Scenario, list_scenarios, load_scenario
from wolfnav.world._util import as_count
from wolfnav.world.specs import MAX_STEPS

PAPER_PREFIX = "paper-"
MAX_SEEDS = 100_000
SCENARIO_SUFFIXES = (".yaml", ".yml")

ScenarioSpec = str | os.PathLike[str] | Scenario | Mapping[str, Any]


def canonical_json(value: Any) -> str:
    """Compact JSON with sorted keys: the same data always gives the same text."""
    return json.dumps(value, sort_keys=True, separators=(",", ":"), allow_nan=False)


def scenario_hash(scenario: Scenario) -> str:
    """A content hash (16 hex digits of SHA-256) of ``scenario.to_dict()``."""
    return hashlib.sha256(canonical_json(scenario.to_dict()).encode("utf-8")).hexdigest()[:16]


def paper_scenarios() -> list[str]:
    """Names of the built-in ``paper-*`` scenarios, sorted."""
    return [name for name, _ in list_scenarios() if name.startswith(PAPER_PREFIX)]


def _folder_scenarios(folder: Path) -> list[Scenario]:
    files = sorted(p for p in folder.iterdir() if p.is_file() and p.suffix in SCENARIO_SUFFIXES)
    if not files:
        raise ScenarioError(f"{folder}: no scenario files (*.yaml) in this folder")
    return [load_scenario(p) for p in files]


def _load_token(token: str) -> list[Scenario]:
    if token == "paper":
        names = paper_scenarios()
        if not names:
            raise ScenarioError("no built-in paper-* scenarios are installed")
        return [load_scenario(name) for name in names]
    path = Path(token)
    if path.is_dir():
        return _folder_scenarios(path)
    try:
        return [load_scenario(token)]
    except ScenarioError as exc:
        if path.exists() or "/" in token or token.endswith(SCENARIO_SUFFIXES):
            raise
        raise ScenarioError(
            f"{exc}; or 'paper' for every paper-* scenario, or a folder of .yaml files"
        ) from None


def _split(spec: str) -> list[str]:
    return [part.strip() for part in spec.split(",") if part.strip()]


def resolve_scenarios(spec: ScenarioSpec | Sequence[ScenarioSpec]) -> list[Scenario]:
    """Scenarios from ``"paper"``, built-in names, YAML paths or folders (comma-separated
    in a string, or a sequence), or ``Scenario`` objects and mappings; duplicates dropped.
    """
    items: list[Any]
    if isinstance(spec, str | os.PathLike | Scenario | Mapping):
        items = [spec]
    else:
        items = list(spec)
    scenarios: list[Scenario] = []
    for item in items:
        if isinstance(item, Scenario):
            scenarios.append(item)
        elif isinstance(item, Mapping):
            scenarios.append(load_scenario(item))
        elif isinstance(item, os.PathLike):
            path = Path(item)
            scenarios.extend(_folder_scenarios(path) if path.is_dir() else [load_scenario(path)])
        elif isinstance(item, str):
            for token in _split(item):
                scenarios.extend(_load_token(token))
        else:
            raise ScenarioError(
                f"expected a scenario name, path, Scenario or mapping, got {type(item).__name__}"
            )
    if not scenarios:
        raise ScenarioError("no scenarios given; use 'paper', built-in names, files or folders")
    unique: dict[str, Scenario] = {}
    by_name: dict[str, str] = {}
    for scenario in scenarios:
        digest = scenario_hash(scenario)
        other = by_name.setdefault(scenario.name, digest)
        if other != digest:
            raise ScenarioError(
                f"two different scenarios are both named {scenario.name!r}; rename one"
            )
        unique.setdefault(digest, scenario)
    return list(unique.values())


def resolve_planners(spec: str | Sequence[str]) -> list[str]:
    """Planner names from ``"all"`` or names (comma-separated or a sequence), checked."""
    valid = available()
    tokens = _split(spec) if isinstance(spec, str) else [t for s in spec for t in _split(str(s))]
    if not tokens:
        raise ParameterError(
            f"no planners given; valid planners: all, {', '.join(valid)}, or {EXTERNAL}"
        )
    names: list[str] = []
    for token in tokens:
        if token == "all":
            names.extend(valid)
            continue
        names.append(check_name(token))
    return list(dict.fromkeys(names))


def _seed(text: str, spec: str) -> int:
    try:
        value = int(text)
    except ValueError:
        raise ParameterError(
            f"seeds: expected N, A-B or a comma list like 1,4,9, got {spec!r}"
        ) from None
    if value < 0:
        raise ParameterError(f"seeds must be non-negative, got {spec!r}")
    return value


def _too_many(count: int, spec: Any) -> None:
    if count > MAX_SEEDS:
        raise ParameterError(
            f"seeds: at most {MAX_SEEDS} seeds per sweep, got {count} from {spec!r}"
        )


def parse_seeds(spec: int | str | Iterable[int]) -> list[int]:
    """Seeds from ``N`` (0..N-1), ``"A-B"`` (inclusive), ``"1,4,9"`` or an iterable; sorted;
    at most :data:`MAX_SEEDS` of them."""
    seeds: list[int] = []
    if isinstance(spec, bool):
        raise ParameterError(f"seeds: expected a count, a range or a list, got {spec!r}")
    if isinstance(spec, numbers.Integral):
        if spec < 1:
            raise ParameterError(f"seeds: the count must be at least 1, got {spec}")
        _too_many(int(spec), spec)
        return list(range(int(spec)))
    if isinstance(spec, str):
        parts = _split(spec)
        if len(parts) == 1 and "-" not in parts[0]:
            return parse_seeds(_seed(parts[0], spec))
        for part in parts:
            low, dash, high = part.partition("-")
            if dash:
                a, b = _seed(low, spec), _seed(high, spec)
                if b < a:
                    raise ParameterError(f"seeds: empty range {part!r}")
                _too_many(len(seeds) + b - a + 1, spec)
                seeds.extend(range(a, b + 1))
            else:
                seeds.append(_seed(part, spec))
    else:
        for item in spec:
            if isinstance(item, bool) or not isinstance(item, numbers.Integral) or item < 0:
                raise ParameterError(f"seeds must be non-negative integers, got {item!r}")
            seeds.append(int(item))
            _too_many(len(seeds), "the list")
    if not seeds:
        raise ParameterError(f"seeds: no seeds in {spec!r}")
    return sorted(set(seeds))


def normalize_params(params: Mapping[str, Any] | None) -> dict[str, Any]:
    """Planner parameters as plain JSON data (keys sorted), or ParameterError."""
    if not params:
        return {}
    try:
        return json.loads(canonical_json(dict(params)))
    except (TypeError, ValueError) as exc:
        raise ParameterError(f"planner parameters must be JSON-serialisable: {exc}") from None


def check_max_steps(max_steps: Any) -> int | None:
    """``max_steps`` as an int in 1..MAX_STEPS, or None."""
    if max_steps is None:
        return None
    if isinstance(max_steps, bool) or not isinstance(max_steps, numbers.Integral):
        raise ParameterError(f"max_steps must be a positive integer, got {max_steps!r}")
    return as_count(max_steps, "max_steps", MAX_STEPS)


def episode_key(
    scenario_hash: str, planner: str, params: Mapping[str, Any], seed: int, max_steps: int | None
) -> tuple[str, str, str, int, int | None]:
    """The identity of an episode: what decides its result."""
    return (scenario_hash, planner, canonical_json(dict(params)), int(seed), max_steps)


def record_key(record: Mapping[str, Any]) -> tuple[str, str, str, int, int | None]:
    """:func:`episode_key` of a results.jsonl record."""
    return episode_key(
        record["scenario_hash"],
        record["planner"],
        record.get("params") or {},
        record["seed"],
        record.get("max_steps"),
    )


@dataclass(frozen=True)
class EpisodeTask:
    """One episode to run, self-contained so that it can travel to another process.

    ``keep`` asks the worker to return the full :class:`~wolfnav.sim.EpisodeResult` too
    (for the path figures).
    """

    scenario_name: str
    scenario_hash: str
    scenario_data: dict[str, Any] = field(repr=False)
    max_speed: float
    planner: str
    params: dict[str, Any]
    seed: int
    max_steps: int | None
    keep: bool = False

    @property
    def key(self) -> tuple[str, str, str, int, int | None]:
        """See :func:`episode_key`."""
        return episode_key(self.scenario_hash, self.planner, self.params, self.seed, self.max_steps)


def make_tasks(
    scenarios: Sequence[Scenario],
    planners: Sequence[str],
    seeds: Sequence[int],
    params: Mapping[str, Any],
    max_steps: int | None,
) -> list[EpisodeTask]:
    """Every scenario x planner x seed, in that nesting order."""
    tasks = []
    for scenario in scenarios:
        data = scenario.to_dict()
        digest = scenario_hash(scenario)
        for planner in planners:
            for seed in seeds:
                tasks.append(
                    EpisodeTask(
                        scenario_name=scenario.name,
                        scenario_hash=digest,
                        scenario_data=data,
                        max_speed=float(scenario.robot.max_speed),
                        planner=planner,
                        params=dict(params),
                        seed=int(seed),
                        max_steps=max_steps,
                    )
                )
    return tasks
