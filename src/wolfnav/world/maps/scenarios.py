"""Scenarios on real maps: a grid plus a start and goal, with defaults from the resolution.

:func:`scenario_from_grid` builds the :class:`~wolfnav.world.Scenario` of a grid world;
:func:`load_map_scenario` reads a ROS ``map.yaml`` or a MovingAI ``.map`` (and optionally a
``.scen`` row) into one. ``wolfnav.load_scenario`` and ``wolfnav run`` call them for map files.

Defaults, all proportional to the resolution ``res`` (metres per cell; see
``docs/real-maps.md``): robot radius ``0.25·res``, top speed ``1·res`` per second, step
``dt = 0.1`` s (0.1 cell per step, so a step never skips a cell), sensor range ``8·res`` with
120 beams over the full circle, goal tolerance ``0.5·res``, stuck rule: less than ``1·res`` of
progress in 30 s, and ``max_steps = max(2000, ceil(20 · octile / (max_speed·dt / res)))``
with ``octile`` the start-goal octile length in cells.
"""

from __future__ import annotations

import dataclasses
import math
import os
from collections.abc import Sequence
from pathlib import Path
from typing import Any

import numpy as np

from wolfnav.errors import ParameterError, ScenarioError
from wolfnav.world._util import fmt
from wolfnav.world.maps.grid import OccupancyGrid
from wolfnav.world.maps.movingai import (
    check_scen_rows,
    movingai_to_cell,
    movingai_to_world,
    read_movingai_map,
    read_movingai_scen,
)
from wolfnav.world.maps.octile import OctileGraph
from wolfnav.world.maps.rosmap import UNKNOWN_RULES, read_ros_map
from wolfnav.world.specs import GoalSpec, RobotSpec, Scenario, ScenRef, SensorSpec, SimSpec
from wolfnav.world.world import World

__all__ = [
    "MIN_STEPS",
    "default_max_steps",
    "load_map_scenario",
    "sample_scen_rows",
    "scen_scenarios",
    "scenario_from_grid",
]

RADIUS_CELLS = 0.25
SPEED_CELLS = 1.0
DT = 0.1
SENSOR_CELLS = 8.0
BEAMS = 120
TOLERANCE_CELLS = 0.5
STUCK_WINDOW = 30.0
STUCK_CELLS = 1.0
# An online robot in an unknown map explores dead ends: 20 x the octile length is its budget.
DETOUR_FACTOR = 20.0
# Short problems still get 200 s: room to turn in place, back off and leave a wrong corridor,
# several stuck windows long, so that the timeout never decides a short row.
MIN_STEPS = 2000


def default_max_steps(octile_cells: float, max_speed: float, dt: float, resolution: float) -> int:
    """``max(2000, ceil(20 · octile / cells per step))``, the step budget of a map problem."""
    per_step = max_speed * dt / resolution
    return max(MIN_STEPS, math.ceil(DETOUR_FACTOR * octile_cells / per_step))


def _point(value: Any, name: str) -> np.ndarray:
    try:
        arr = np.asarray(value, dtype=float)
    except (TypeError, ValueError):
        arr = np.empty(0)
    if arr.shape != (2,) or not np.isfinite(arr).all():
        raise ScenarioError(f"{name}: expected a point X,Y (two finite numbers), got {value!r}")
    return arr


def scenario_from_grid(
    grid: OccupancyGrid,
    start: Sequence[float],
    goal: Sequence[float],
    *,
    radius: float | None = None,
    sensor_range: float | None = None,
    name: str | None = None,
    description: str = "",
    scen: ScenRef | None = None,
    source: str | None = None,
    movingai: bool = False,
) -> Scenario:
    """The scenario of ``grid`` from world point ``start`` to ``goal`` (metres).

    Robot, sensor and step settings are the resolution-derived defaults of the module
    docstring; ``radius`` and ``sensor_range`` (metres) override two of them. The robot
    starts facing the goal. ScenarioError if the start or goal is blocked or the goal cannot be
    reached (no octile path between their cells; ``movingai`` names those cells in MovingAI's
    ``(x, y)`` rather than the grid's row and column).
    """
    if not isinstance(grid, OccupancyGrid):
        raise ParameterError(f"grid: expected an OccupancyGrid, got {type(grid).__name__}")
    res = grid.resolution
    label = source or grid.source or "<grid>"
    s = _point(start, "start")
    g = _point(goal, "goal")
    rad = RADIUS_CELLS * res if radius is None else radius
    sensing = SENSOR_CELLS * res if sensor_range is None else sensor_range
    speed = SPEED_CELLS * res
    heading = math.atan2(g[1] - s[1], g[0] - s[0]) if np.any(g != s) else 0.0
    try:
        robot = RobotSpec(s, heading=heading, radius=rad, max_speed=speed)
        sensor = SensorSpec(range=sensing, beams=BEAMS)
    except ParameterError as err:
        raise ScenarioError(f"{label}: {err}") from None
    sim = SimSpec(
        dt=DT, max_steps=MIN_STEPS, stuck_window=STUCK_WINDOW, stuck_progress=STUCK_CELLS * res
    )
    scenario = Scenario(
        name=name or Path(label).stem,
        world=World(None, (), grid),
        robot=robot,
        sensor=sensor,
        goal=GoalSpec(g, tolerance=TOLERANCE_CELLS * res),
        sim=sim,
        description=description,
        source=label,
        scen=scen,
    )
    rows, cols = grid.cell_of(np.stack((s, g)))
    graph = OctileGraph(grid)
    if scen is not None:
        # The row's own octile length sets the step limit; the map must still join the two
        # cells (a hand-made .scen file may claim a path its map does not have).
        octile = scen.optimal_length
        cells = rows * grid.width + cols
        joined = graph.connected(int(cells[0]), int(cells[1]))
    else:
        octile = graph.length((int(rows[0]), int(cols[0])), (int(rows[1]), int(cols[1])))
        joined = math.isfinite(octile)
    if not joined:
        claim = (
            ""
            if scen is None
            else f" ({Path(scen.file).name} row {scen.row} gives an octile length of {octile:g})"
        )
        if movingai:  # the cells as the user gave them: x the column, y from the top line
            ends = [
                f"MovingAI cell (x, y) = ({c}, {grid.height - 1 - r})"
                for r, c in zip(rows, cols, strict=True)
            ]
        else:
            ends = [f"cell (row {r}, col {c})" for r, c in zip(rows, cols, strict=True)]
        raise ScenarioError(
            f"{label}: goal {fmt(g)} cannot be reached from start {fmt(s)}: no 8-connected "
            f"path of free cells (without corner cutting) joins {ends[0]} to {ends[1]}{claim}"
        )
    steps = default_max_steps(octile, speed, DT, res)
    return dataclasses.replace(scenario, sim=dataclasses.replace(sim, max_steps=steps))


def _cell(value: Any, name: str, grid: OccupancyGrid, label: str) -> tuple[int, int]:
    """A MovingAI cell ``(x, y)`` of ``grid`` (integers inside the map)."""
    arr = _point(value, name)
    if np.any(arr != np.round(arr)):
        raise ScenarioError(
            f"{label}: {name}: expected MovingAI cell coordinates x,y (integers), got {fmt(arr)}"
        )
    x, y = (int(v) for v in arr)
    if not (0 <= x < grid.width and 0 <= y < grid.height):
        raise ScenarioError(
            f"{label}: {name}: MovingAI cell (x, y) = ({x}, {y}) is outside the {grid.width} x "
            f"{grid.height} map; expected 0 <= x < {grid.width} and 0 <= y < {grid.height}"
        )
    return x, y


def _need_start_goal(start: Any, goal: Any, label: str, what: str, extra: str = "") -> None:
    missing = [n for n, v in (("start", start), ("goal", goal)) if v is None]
    if missing:
        raise ScenarioError(
            f"{label}: {' and '.join(missing)} missing: a map file needs --start X,Y and "
            f"--goal X,Y ({what}){extra}"
        )


def load_map_scenario(
    path: str | os.PathLike[str],
    fmt_name: str,
    *,
    start: Sequence[float] | None = None,
    goal: Sequence[float] | None = None,
    radius: float | None = None,
    sensor_range: float | None = None,
    scen: str | os.PathLike[str] | None = None,
    row: int | None = None,
    unknown: str | None = None,
) -> Scenario:
    """The scenario of a map file: ``fmt_name`` is ``"movingai"`` (a ``.map``) or ``"ros"``.

    MovingAI: ``start``/``goal`` are cells ``(x, y)`` (first map line y = 0), or ``scen`` and
    ``row`` pick a problem (0-based among the file's problems) whose start, goal and octile
    length are used. A ``.scen`` row for a map of another file name is an error (as is one for
    another size, or a blocked start or goal). ROS: ``start``/``goal`` in world metres,
    ``unknown`` the rule for undecided cells (default ``occupied``).
    """
    p = Path(path)
    label = str(p)
    if fmt_name == "ros":
        if scen is not None or row is not None:
            raise ScenarioError(
                f"{label}: --scen and --row apply to MovingAI .map files, not to a ROS map.yaml"
            )
        rule = "occupied" if unknown is None else unknown
        if rule not in UNKNOWN_RULES:
            raise ScenarioError(f"{label}: unknown: expected occupied or free, got {rule!r}")
        _need_start_goal(start, goal, label, "world coordinates in metres")
        grid = read_ros_map(p, unknown=rule)  # type: ignore[arg-type]
        s, g = _point(start, "start"), _point(goal, "goal")
        return scenario_from_grid(
            grid, s, g, radius=radius, sensor_range=sensor_range, source=label, name=p.stem
        )
    if unknown is not None:
        raise ScenarioError(f"{label}: --unknown applies to ROS maps, not to a MovingAI .map")
    grid = read_movingai_map(p)
    if scen is None:
        if row is not None:
            raise ScenarioError(f"{label}: --row needs --scen FILE.scen (the problem list)")
        _need_start_goal(start, goal, label, "MovingAI cells x,y", ", or --scen FILE.scen --row K")
        sx, sy = _cell(start, "start", grid, label)
        gx, gy = _cell(goal, "goal", grid, label)
        s = movingai_to_world(sx, sy, grid)
        g = movingai_to_world(gx, gy, grid)
        return scenario_from_grid(
            grid,
            s,
            g,
            radius=radius,
            sensor_range=sensor_range,
            source=label,
            name=p.stem,
            movingai=True,
        )
    if start is not None or goal is not None:
        raise ScenarioError(
            f"{label}: give either --start/--goal or --scen/--row, not both (the .scen row "
            f"sets the start and goal)"
        )
    rows = read_movingai_scen(scen)
    if row is None:
        raise ScenarioError(
            f"{scen}: --row K is required with --scen; the file has {len(rows)} problems "
            f"(valid rows 0..{len(rows) - 1})"
        )
    if isinstance(row, bool) or not isinstance(row, int | np.integer):
        raise ScenarioError(f"{scen}: --row: expected an integer, got {row!r}")
    if not rows:
        raise ScenarioError(f"{scen}: the file has no problems")
    if not 0 <= row < len(rows):
        raise ScenarioError(
            f"{scen}: row {row} is out of range; the file has {len(rows)} problems "
            f"(valid rows 0..{len(rows) - 1})"
        )
    item = rows[int(row)]
    wanted = Path(item.map_name.replace("\\", "/")).name
    if wanted != p.name:
        raise ScenarioError(
            f"{scen}: line {item.line}: the row is for map {wanted!r}, not {p.name!r}; pass the "
            f".scen file of {p.name} (or the map {wanted})"
        )
    check_scen_rows([item], grid)
    s = movingai_to_world(*item.start, grid)
    g = movingai_to_world(*item.goal, grid)
    (r0,), (c0,) = (np.atleast_1d(v) for v in movingai_to_cell(*item.start, grid))
    ref = ScenRef(str(Path(scen).resolve()), int(row), item.optimal_length)
    return scenario_from_grid(
        grid,
        s,
        g,
        radius=radius,
        sensor_range=sensor_range,
        name=f"{p.stem}-row{int(row)}",
        description=(
            f"MovingAI {p.name}, {Path(scen).name} row {int(row)} (line {item.line}, bucket "
            f"{item.bucket}): start (x, y) = {item.start} (cell row {r0}, col {c0}), goal "
            f"{item.goal}, octile {item.optimal_length:g}"
        ),
        scen=ref,
        source=label,
        movingai=True,
    )


def sample_scen_rows(buckets: Sequence[int], n: int, seed: int = 0) -> list[int]:
    """``n`` row indices spread across the difficulty buckets of a ``.scen`` file.

    ``buckets[i]`` is row ``i``'s bucket. The buckets are sorted and ``n`` of them are taken
    evenly spaced from the easiest to the hardest (repeating buckets when ``n`` exceeds their
    number); each pick is a row of its bucket drawn without replacement by a generator
    seeded with ``seed``. All rows, in file order, when ``n`` is at least their number.
    The result is sorted.
    """
    if isinstance(n, bool) or not isinstance(n, int | np.integer) or n < 1:
        raise ParameterError(f"rows: expected a positive integer, got {n!r}")
    count = len(buckets)
    if n >= count:
        return list(range(count))
    rng = np.random.default_rng(seed)
    labels = np.asarray(buckets)
    levels = np.unique(labels)
    picks = levels[np.round(np.linspace(0, levels.size - 1, n)).astype(int)]
    chosen: list[int] = []
    for level, times in zip(*np.unique(picks, return_counts=True), strict=True):
        members = np.flatnonzero(labels == level)
        extra = np.setdiff1d(np.flatnonzero(labels != level), chosen)
        pool = rng.permutation(members)
        if times > pool.size:
            pool = np.concatenate([pool, rng.permutation(extra)])
        chosen.extend(int(i) for i in pool[:times] if int(i) not in chosen)
    return sorted(chosen)


def _scen_map(scen: Path, map_name: str) -> Path:
    name = Path(map_name.replace("\\", "/")).name
    for folder in (scen.parent, scen.parent.parent):
        if (folder / name).is_file():
            return folder / name
    raise ScenarioError(
        f"{scen}: its map {name!r} is neither beside it nor in the folder above; pass --map FILE"
    )


def scen_scenarios(
    scen: str | os.PathLike[str],
    rows: int | None = None,
    *,
    sample_seed: int = 0,
    map_path: str | os.PathLike[str] | None = None,
    radius: float | None = None,
    sensor_range: float | None = None,
) -> list[Scenario]:
    """Scenarios of ``rows`` problems of a MovingAI ``.scen`` file (all when None), spread
    across its buckets by :func:`sample_scen_rows`.

    The map is ``map_path``, or the file the rows name, looked for beside the ``.scen`` and
    in the folder above it (the MovingAI MAPF layout keeps scen files in a subfolder).
    """
    path = Path(scen)
    problems = read_movingai_scen(path)
    if not problems:
        raise ScenarioError(f"{path}: the file has no problems")
    chosen = (
        list(range(len(problems)))
        if rows is None
        else sample_scen_rows([r.bucket for r in problems], rows, sample_seed)
    )
    the_map = Path(map_path) if map_path is not None else _scen_map(path, problems[0].map_name)
    return [
        load_map_scenario(
            the_map,
            "movingai",
            scen=path,
            row=k,
            radius=radius,
            sensor_range=sensor_range,
        )
        for k in chosen
    ]
