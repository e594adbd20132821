"""Loading scenarios: built-in names, scenario files, map files (a ROS ``map.yaml`` or a
MovingAI ``.map``, through :mod:`wolfnav.world.maps.scenarios`) and parsed mappings.
``load_scenario`` reads any of them; every error is a ``ScenarioError`` that says what was
expected.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from importlib import resources
from importlib.resources.abc import Traversable
from pathlib import Path
from typing import Any

import yaml

from wolfnav.errors import ScenarioError
from wolfnav.world.maps.scenarios import load_map_scenario
from wolfnav.world.parse import parse_scenario, read_yaml, scenario_from_dict
from wolfnav.world.specs import Scenario
from wolfnav.world.validation import suggestion

__all__ = ["BUILTIN_DIR", "list_scenarios", "load_scenario"]

BUILTIN_DIR: Traversable = resources.files("wolfnav.world").joinpath("scenarios")


def _builtin_files() -> dict[str, Traversable]:
    """Built-in scenario files by name (file stem), sorted."""
    try:
        entries = list(BUILTIN_DIR.iterdir())
    except (FileNotFoundError, NotADirectoryError):
        return {}
    found = {}
    for entry in entries:
        stem, dot, suffix = entry.name.rpartition(".")
        if dot and suffix in ("yaml", "yml") and entry.is_file():
            found[stem] = entry
    return dict(sorted(found.items()))


def _load_text(text: str, label: str, default_name: str, base: Path | None = None) -> Scenario:
    data = read_yaml(text, label)
    if data is None:
        raise ScenarioError(
            f"{label}: the file is empty; expected a mapping with world, robot and goal"
        )
    return parse_scenario(data, label, default_name, base)


def _not_found(source: str, as_path: bool) -> ScenarioError:
    names = list(_builtin_files())
    available = ", ".join(names) if names else "(none installed)"
    hint = suggestion(Path(source).stem if as_path else source, names)
    if as_path:
        return ScenarioError(
            f"scenario file {source!r} not found; built-in scenarios: {available}{hint}"
        )
    return ScenarioError(
        f"unknown scenario {source!r}: not a built-in name and no such file; "
        f"built-in scenarios: {available}{hint}"
    )


def _read_text(path: Path) -> str:
    label = str(path)
    if path.is_dir():
        raise ScenarioError(
            f"{label}: is a directory; expected a scenario .yaml file (wolfnav bench "
            "--scenarios DIR runs every scenario of a folder)"
        )
    if not path.exists():
        raise _not_found(label, as_path=True)
    try:
        return path.read_text(encoding="utf-8")
    except UnicodeDecodeError as err:
        raise ScenarioError(
            f"{label}: expected UTF-8 text, got undecodable bytes ({err.reason})"
        ) from None
    except OSError as err:
        raise ScenarioError(f"{label}: cannot read the file ({err.strerror})") from None


def _is_ros_map(data: Any) -> bool:
    """A ROS map_server ``map.yaml`` (an ``image`` key, or the ``resolution`` and ``origin``
    of one whose image line is missing), not a scenario file."""
    if not isinstance(data, dict) or "world" in data:
        return False
    return "image" in data or {"resolution", "origin"} <= data.keys()


_IMAGE_SUFFIXES = (".pgm", ".png", ".bmp", ".jpg", ".jpeg", ".tif", ".tiff", ".gif")


def _load_path(path: Path, map_options: dict[str, Any]) -> Scenario:
    label = str(path)
    suffix = path.suffix.lower()
    if suffix == ".map":
        return _load_map(path, "movingai", map_options)
    if suffix == ".scen":
        raise ScenarioError(
            f"{label}: a MovingAI .scen file lists problems of a map; run its map with one of "
            f"them: wolfnav run MAP.map --scen {label} --row K"
        )
    if suffix in _IMAGE_SUFFIXES:
        raise ScenarioError(
            f"{label}: an image; pass the ROS map.yaml that names it (image: {path.name}, "
            "resolution, origin, thresholds)"
        )
    text = _read_text(path)
    data = read_yaml(text, label)
    if _is_ros_map(data):
        return _load_map(path, "ros", map_options)
    given = [k for k, v in map_options.items() if v is not None]
    if given:
        raise ScenarioError(
            f"{label}: the map options {', '.join(given)} apply only to map files (a MovingAI "
            f".map or a ROS map.yaml); a scenario file sets the robot, sensor and goal itself"
        )
    if data is None:
        raise ScenarioError(
            f"{label}: the file is empty; expected a mapping with world, robot and goal"
        )
    return parse_scenario(data, label, path.stem, path.parent)


def _load_map(path: Path, fmt_name: str, options: dict[str, Any]) -> Scenario:
    if not path.is_file():
        what = "a MovingAI .map file" if fmt_name == "movingai" else "a ROS map.yaml file"
        raise ScenarioError(f"{path}: file not found; expected {what}")
    return load_map_scenario(path, fmt_name, **options)


def _looks_like_path(source: str) -> bool:
    return "/" in source or "\\" in source or source.endswith((".yaml", ".yml", ".map"))


def load_scenario(
    source: str | Path | Mapping[str, Any],
    start: Sequence[float] | None = None,
    goal: Sequence[float] | None = None,
    radius: float | None = None,
    sensor_range: float | None = None,
    scen: str | Path | None = None,
    row: int | None = None,
    *,
    unknown: str | None = None,
) -> Scenario:
    """Load a scenario from a built-in name, a YAML path, a map file, or a parsed mapping.

    A bare name (no slash, no ``.yaml``) that names a built-in wins over a file of that name
    in the working directory. A map file is a ROS map_server ``map.yaml`` (give ``start`` and
    ``goal`` in world metres) or a MovingAI ``.map`` (give ``start`` and ``goal`` as MovingAI
    cells ``(x, y)``, or ``scen`` and ``row``: the 0-based problem of a ``.scen`` file).
    ``radius``, ``sensor_range`` (metres) and ``unknown`` (ROS maps: ``occupied`` or
    ``free``) override the defaults derived from the map's resolution
    (:func:`wolfnav.world.maps.scenarios.scenario_from_grid`, ``docs/real-maps.md``).
    """
    options: dict[str, Any] = {
        "start": start,
        "goal": goal,
        "radius": radius,
        "sensor_range": sensor_range,
        "scen": scen,
        "row": row,
        "unknown": unknown,
    }
    if isinstance(source, Mapping):
        return _no_map_options(scenario_from_dict(source), options)
    if isinstance(source, Path):
        return _load_path(source, options)
    if not isinstance(source, str):
        raise ScenarioError(
            f"expected a scenario name, a path or a mapping, got {type(source).__name__}"
        )
    if not _looks_like_path(source):
        builtins = _builtin_files()
        if source in builtins:
            entry = builtins[source]
            scenario = _load_text(entry.read_text(encoding="utf-8"), entry.name, source)
            return _no_map_options(scenario, options)
        if Path(source).exists():
            return _load_path(Path(source), options)
        raise _not_found(source, as_path=False)
    return _load_path(Path(source), options)


def _no_map_options(scenario: Scenario, options: dict[str, Any]) -> Scenario:
    given = [k for k, v in options.items() if v is not None]
    if given:
        raise ScenarioError(
            f"{scenario.source or scenario.name}: the map options {', '.join(given)} apply only "
            f"to map files (a MovingAI .map or a ROS map.yaml); a scenario sets the robot, "
            f"sensor and goal itself"
        )
    return scenario


def list_scenarios() -> list[tuple[str, str]]:
    """``(name, description)`` of every built-in scenario, sorted by name."""
    out = []
    for name, entry in _builtin_files().items():
        try:
            data = yaml.safe_load(entry.read_text(encoding="utf-8"))
        except (yaml.YAMLError, OSError, UnicodeDecodeError):
            data = None
        description = data.get("description", "") if isinstance(data, dict) else ""
        out.append((name, description if isinstance(description, str) else ""))
    return out
