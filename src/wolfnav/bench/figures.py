"""Figures of a sweep in ``DIR/figures/``: per scenario, the paths of every planner for one
seed over the map with the oracle path (``<scenario>-paths.png``, like the paper's Figures
6-10), and the length ratio per planner (``<scenario>-length-ratio.png``: every episode a
point, a box over them from five). The rows of a ``.scen`` map get one length-ratio figure
for the map and, only when asked (``row_figures``), a path and a length-ratio figure each.

The box plots come from ``results.jsonl`` alone. The path figures need the trajectories,
which the file does not hold: they are taken from the sweep's own runs of the figure seed
or, when those were done earlier, from reruns (deterministic, so identical). A manifest
(``paths.json``) records which episodes each path figure shows, so an unchanged figure is
not drawn again.
"""

from __future__ import annotations

import json
import os
import re
import sys
import textwrap
from collections.abc import Iterable, Mapping, Sequence
from contextlib import closing
from dataclasses import replace
from pathlib import Path
from typing import Any

from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.figure import Figure
from matplotlib.lines import Line2D
from tqdm.auto import tqdm

from wolfnav.bench.backends import Backend
from wolfnav.bench.config import EpisodeTask
from wolfnav.bench.progress import progress_bar
from wolfnav.bench.stats import (
    REFERENCE,
    Setting,
    group_records,
    map_groups,
    map_label,
    natural_key,
    planner_order,
    row_of,
    setting_labels,
    setting_of,
)
from wolfnav.bench.tasks import config_record
from wolfnav.errors import ParameterError
from wolfnav.sim import EpisodeResult
from wolfnav.viz import plot_paths

FIGURES_DIR = "figures"
MANIFEST = "paths.json"
DPI = 100
_BOX_COLOR = "#1565c0"
MIN_BOX = 5


def figure_seed(seeds: Sequence[int]) -> int:
    """The seed whose paths are drawn: 0 when swept, else the smallest."""
    return 0 if 0 in seeds else min(seeds)


def slug(label: str) -> str:
    """A file-name-safe form of a label."""
    return re.sub(r"[^A-Za-z0-9._-]+", "_", label).strip("_") or "scenario"


def _folder(path: Path) -> Path:
    try:
        path.mkdir(parents=True, exist_ok=True)
    except OSError as exc:
        raise ParameterError(f"{path}: cannot create the folder ({exc.strerror})") from None
    return path


def _figure(width: float, height: float) -> Figure:
    fig = Figure(figsize=(width, height), layout="constrained")
    FigureCanvasAgg(fig)
    return fig


def _ratios(cell: Iterable[Mapping[str, Any]]) -> list[float]:
    return [
        float(r["length_ratio"])
        for r in cell
        if r.get("status") == "reached" and r.get("length_ratio") is not None
    ]


def _title_chars(fig: Any) -> int:
    """How many characters of a 9 pt title fit across ``fig`` (at most about 0.09 in each)."""
    return max(30, int(fig.get_figwidth() / 0.09) - 4)


def _spread(n: int, width: float = 0.36) -> Any:
    """Deterministic horizontal offsets of ``n`` strip-plot points (a golden-ratio
    sequence from the centre: evenly filled, a single point on its tick, no random draw)."""
    import numpy as np

    return ((np.arange(n) * 0.6180339887 + 0.5) % 1.0 - 0.5) * width


def length_ratio_figure(
    label: str, by_planner: Mapping[str, Sequence[Mapping[str, Any]]], *, what: str = ""
) -> Any:
    """The length ratio (reached episodes) of each planner in one scenario or ``.scen`` map:
    every episode as a point, with a box plot over it from :data:`MIN_BOX` episodes on (a
    box of fewer is no distribution). ``what`` names what the episodes are, in the title."""
    planners = list(by_planner)
    data = [_ratios(by_planner[p]) for p in planners]
    fig = _figure(max(5.0, 0.8 * len(planners) + 2.0), 4.4)
    ax = fig.add_subplot()
    boxed = [(i + 1, d) for i, d in enumerate(data) if len(d) >= MIN_BOX]
    if boxed:
        ax.boxplot(
            [d for _, d in boxed],
            positions=[i for i, _ in boxed],
            widths=0.6,
            showmeans=True,
            showfliers=False,
            patch_artist=True,
            boxprops={"facecolor": "#e3f2fd", "edgecolor": _BOX_COLOR},
            whiskerprops={"color": _BOX_COLOR},
            capprops={"color": _BOX_COLOR},
            medianprops={"color": _BOX_COLOR, "linewidth": 1.6},
            meanprops={"marker": "D", "markerfacecolor": "white", "markeredgecolor": "#424242"},
            zorder=2,
        )
    label_points = "episode"
    for i, d in enumerate(data):
        if d:
            ax.scatter(
                i + 1 + _spread(len(d)),
                d,
                s=18,
                color=_BOX_COLOR,
                alpha=0.6,
                linewidths=0,
                zorder=3,
                label=label_points,
            )
            label_points = None
    ax.axhline(1.0, color="#212121", linestyle=(0, (5, 3)), linewidth=1.0, label="optimum")
    ticks = [f"{p}\n{len(d)}/{len(by_planner[p])}" for p, d in zip(planners, data, strict=True)]
    crowded = len(planners) > 6
    ax.set_xticks(
        range(1, len(planners) + 1),
        labels=ticks,
        rotation=45 if crowded else 0,
        ha="right" if crowded else "center",
        fontsize=8,
    )
    ax.set_xlim(0.4, len(planners) + 0.6)
    ax.ticklabel_format(axis="y", useOffset=False)
    ax.set_ylabel("length ratio (path / optimal)")
    ax.set_xlabel(
        f"planner (reached / episodes; a box from {MIN_BOX} reached episodes)", fontsize=8
    )
    title = textwrap.fill(label, width=_title_chars(fig), break_on_hyphens=False)
    ax.set_title(f"{title}\nlength ratio of the reached episodes{what}", fontsize=9)
    ax.grid(axis="y", alpha=0.3)
    handles, names = ax.get_legend_handles_labels()
    if boxed:
        handles.append(
            Line2D(
                [],
                [],
                linestyle="none",
                marker="D",
                markerfacecolor="white",
                markeredgecolor="#424242",
            )
        )
        names.append("mean")
    ax.legend(handles, names, loc="best", fontsize=8)
    return fig


def _save(fig: Any, path: Path) -> Path:
    """Write ``fig`` to ``path`` whole or not at all (a temporary file renamed over it): a
    sweep stopped while it draws never leaves a truncated figure."""
    part = path.with_name(path.name + ".part")
    try:
        fig.savefig(part, dpi=DPI, facecolor="white", format=path.suffix.lstrip(".") or "png")
        os.replace(part, path)
    except OSError as exc:
        part.unlink(missing_ok=True)
        raise ParameterError(f"{path}: cannot write the figure ({exc.strerror})") from None
    return path


def _figure_bar(total: int, enabled: bool) -> Any:
    """A bar over the figures being written (stderr; none when disabled or nothing to do)."""
    return tqdm(
        total=total,
        desc="figures",
        unit="fig",
        file=sys.stderr,
        disable=not enabled or total == 0,
        dynamic_ncols=True,
    )


def length_ratio_figures(
    records: Iterable[Mapping[str, Any]],
    folder: Path,
    *,
    row_figures: bool = False,
    progress: bool = False,
) -> list[Path]:
    """The length-ratio PNGs of ``records``: one per scenario setting, except that the rows
    of a ``.scen`` map get one figure for the whole map (and one each with ``row_figures``)."""
    groups = group_records(records)
    labels = setting_labels(groups)
    maps = map_groups(groups)
    jobs: list[tuple[str, Mapping[str, Sequence[Mapping[str, Any]]], str]] = []
    for group, members in maps.items():
        cells: dict[str, list[Mapping[str, Any]]] = {}
        for _, setting in members:
            for planner, cell in groups[setting].items():
                cells.setdefault(planner, []).extend(cell)
        ordered = {p: cells[p] for p in planner_order(cells)}
        jobs.append((map_label(group), ordered, f", {len(members)} .scen rows"))
    for setting, cells in groups.items():
        if row_figures or row_of(setting) is None:
            jobs.append((labels[setting], cells, ""))
    _folder(folder)
    written = []
    with _figure_bar(len(jobs), progress) as bar:
        for label, cells, what in jobs:
            fig = length_ratio_figure(label, cells, what=what)
            written.append(_save(fig, folder / f"{slug(label)}-length-ratio.png"))
            bar.update(1)
    return written


def _key_text(task: EpisodeTask) -> str:
    return json.dumps(list(task.key))


def _read_manifest(path: Path) -> dict[str, list[str]]:
    try:
        data = json.loads(path.read_text(encoding="utf-8"))
    except (OSError, ValueError):
        return {}
    return data if isinstance(data, dict) else {}


def path_figures(
    folder: Path,
    tasks: Sequence[EpisodeTask],
    done: Mapping[tuple, Mapping[str, Any]],
    kept: dict[tuple, EpisodeResult],
    seed: int,
    backend: Backend,
    *,
    row_figures: bool = False,
    progress: bool = True,
) -> list[Path]:
    """Draw (or keep, when up to date) the path figure of each scenario setting of ``tasks``,
    planners in the summary's order; of a ``.scen`` row only with ``row_figures``.

    Episodes of ``seed`` that ended in an error are left out. ``kept`` holds results the
    sweep already has; the others are rerun on ``backend``. With ``progress``, a bar on
    stderr counts the figures drawn.
    """
    _folder(folder)
    by_setting: dict[Setting, list[EpisodeTask]] = {}
    for task in tasks:
        record = done.get(task.key)
        if task.seed != seed or record is None or record.get("status") == "error":
            continue
        setting = setting_of(config_record(task))
        if row_figures or row_of(setting) is None:
            by_setting.setdefault(setting, []).append(task)
    for group in by_setting.values():
        group.sort(key=lambda t: (t.planner != REFERENCE, t.planner))
    labels = setting_labels(by_setting)
    manifest_path = folder / MANIFEST
    manifest = _read_manifest(manifest_path)
    stale: dict[Setting, Path] = {}
    written: list[Path] = []
    for setting, group in by_setting.items():
        path = folder / f"{slug(labels[setting])}-paths.png"
        if path.is_file() and manifest.get(path.name) == [_key_text(t) for t in group]:
            written.append(path)
        else:
            stale[setting] = path
    rerun = [replace(t, keep=True) for s in stale for t in by_setting[s] if t.key not in kept]
    if rerun:
        if progress:
            print(
                f"wolfnav bench: rerunning {len(rerun)} seed-{seed} episodes for the path figures",
                file=sys.stderr,
                flush=True,
            )
        with (
            progress_bar(len(rerun), progress, "figure episodes") as bar,
            closing(backend.run(rerun)) as stream,
        ):
            for task, outcome, _ in stream:
                if outcome is not None and outcome[1] is not None:
                    kept[task.key] = outcome[1]
                bar.update(1)
    with _figure_bar(len(stale), progress) as bar:
        for setting, path in stale.items():
            group = [t for t in by_setting[setting] if t.key in kept]
            if group:
                fig = plot_paths([kept[t.key] for t in group], layout="grid")
                written.append(_save(fig, path))
                manifest[path.name] = [_key_text(t) for t in group]
            bar.update(1)
    try:
        manifest_path.write_text(json.dumps(manifest, indent=1, sort_keys=True) + "\n")
    except OSError as exc:
        raise ParameterError(f"{manifest_path}: cannot write ({exc.strerror})") from None
    return sorted(written, key=lambda p: natural_key(p.name))
