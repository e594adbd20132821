"""Figures of a sweep in ``DIR/figures/``: per scenario, the paths of every planner for one
seed over the map with the oracle path (``<scenario>-paths.png``, like the paper's Figures
6-10), and box plots of the length ratio per planner (``<scenario>-length-ratio.png``).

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
from collections.abc import Iterable, Mapping, Sequence
from contextlib import closing
from dataclasses import replace
from pathlib import Path
from typing import Any

from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.figure import Figure

from wolfnav.bench.backends import Backend
from wolfnav.bench.config import EpisodeTask
from wolfnav.bench.progress import progress_bar
from wolfnav.bench.stats import REFERENCE, Setting, group_records, setting_labels, setting_of
from wolfnav.bench.tasks import config_record
from wolfnav.errors import ParameterError
from wolfnav.sim import EpisodeResult
from wolfnav.viz import plot_paths

FIGURES_DIR = "figures"
MANIFEST = "paths.json"
DPI = 100
_BOX_COLOR = "#1565c0"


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


def length_ratio_figure(label: str, by_planner: Mapping[str, Sequence[Mapping[str, Any]]]) -> Any:
    """Box plots of the length ratio (reached episodes) of each planner in one scenario."""
    planners = list(by_planner)
    data = [_ratios(by_planner[p]) for p in planners]
    fig = _figure(max(4.5, 0.75 * len(planners) + 1.8), 4.2)
    ax = fig.add_subplot()
    filled = [(i + 1, d) for i, d in enumerate(data) if d]
    if filled:
        ax.boxplot(
            [d for _, d in filled],
            positions=[i for i, _ in filled],
            widths=0.6,
            showmeans=True,
            patch_artist=True,
            boxprops={"facecolor": "#bbdefb", "edgecolor": _BOX_COLOR},
            medianprops={"color": _BOX_COLOR, "linewidth": 1.6},
            meanprops={"marker": "D", "markerfacecolor": "white", "markeredgecolor": "#424242"},
            flierprops={"marker": "o", "markersize": 3, "markeredgecolor": "#757575"},
        )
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
    ax.set_ylabel("length ratio (path / optimal)")
    ax.set_xlabel("planner (reached / episodes)", fontsize=8)
    ax.set_title(f"{label}: length ratio over reached episodes", fontsize=10)
    ax.grid(axis="y", alpha=0.3)
    ax.legend(loc="best", fontsize=8)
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


def length_ratio_figures(records: Iterable[Mapping[str, Any]], folder: Path) -> list[Path]:
    """One length-ratio box-plot PNG per scenario setting of ``records``."""
    groups = group_records(records)
    labels = setting_labels(groups)
    _folder(folder)
    return [
        _save(length_ratio_figure(labels[s], cells), folder / f"{slug(labels[s])}-length-ratio.png")
        for s, cells in groups.items()
    ]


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
    progress: bool = True,
) -> list[Path]:
    """Draw (or keep, when up to date) the path figure of each scenario setting of ``tasks``,
    planners in the summary's order.

    Episodes of ``seed`` that ended in an error are left out. ``kept`` holds results the
    sweep already has; the others are rerun on ``backend``.
    """
    _folder(folder)
    by_setting: dict[Setting, list[EpisodeTask]] = {}
    for task in tasks:
        record = done.get(task.key)
        if task.seed == seed and record is not None and record.get("status") != "error":
            by_setting.setdefault(setting_of(config_record(task)), []).append(task)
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
    for setting, path in stale.items():
        group = [t for t in by_setting[setting] if t.key in kept]
        if not group:
            continue
        fig = plot_paths([kept[t.key] for t in group], layout="grid")
        written.append(_save(fig, path))
        manifest[path.name] = [_key_text(t) for t in group]
    try:
        manifest_path.write_text(json.dumps(manifest, indent=1, sort_keys=True) + "\n")
    except OSError as exc:
        raise ParameterError(f"{manifest_path}: cannot write ({exc.strerror})") from None
    return sorted(written)
