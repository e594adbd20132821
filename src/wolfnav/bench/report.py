"""``summary.md``, ``summary.csv``, ``maps.csv`` and ``enhancement.csv``, rebuilt from
``results.jsonl`` alone.

SPL is the headline score of every table, the BARN-style score a secondary column. The
rows of a MovingAI ``.scen`` sweep are aggregated per map as well as per row. The Markdown
text is :mod:`wolfnav.bench.markdown`'s.
"""

from __future__ import annotations

import csv
import io
import math
import os
from collections.abc import Iterable, Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from wolfnav.bench.figures import FIGURES_DIR, length_ratio_figures
from wolfnav.bench.markdown import summary_markdown
from wolfnav.bench.results import load_results
from wolfnav.bench.stats import (
    REFERENCE,
    SETTING_COLUMNS,
    Setting,
    cell_stats,
    enhancement,
    group_records,
    map_fields,
    map_groups,
    map_label,
    mean,
    planner_order,
    row_of,
    setting_fields,
    setting_labels,
)
from wolfnav.errors import ParameterError

SUMMARY_MD = "summary.md"
SUMMARY_CSV = "summary.csv"
MAPS_CSV = "maps.csv"
ENHANCEMENT_CSV = "enhancement.csv"

STAT_COLUMNS = (
    "n",
    "spl",
    "spl_n",
    "spl_excluded",
    "reached",
    "errors",
    "timeouts",
    "stuck",
    "unreachable",
    "unreachable_wrong",
    "success_rate",
    "collision_rate",
    "collisions",
    "path_length_mean",
    "path_length_std",
    "length_ratio_mean",
    "length_ratio_max",
    "steps_mean",
    "total_turn_mean",
    "min_clearance_mean",
    "min_clearance_min",
    "dithering_mean",
    "plan_ms_median",
    "plan_ms_p99",
    "score",
    "optimal_length",
    "wall_s_mean",
    "cpu_s_mean",
)
SUMMARY_COLUMNS = (*SETTING_COLUMNS, "planner", *STAT_COLUMNS)
MAP_COLUMNS = ("map", "params", "max_steps", "planner", "rows", *STAT_COLUMNS)
ENHANCEMENT_COLUMNS = (
    *SETTING_COLUMNS,
    "rows",
    "rival",
    "pairs",
    "rival_length_mean",
    "mgwo_length_mean",
    "rate_pct",
    "mgwo_shorter",
    "wilcoxon_p",
    "p_note",
)


@dataclass
class Summary:
    """The tables of a results folder, as data and as the Markdown text written."""

    rows: list[dict[str, Any]]
    maps: list[dict[str, Any]]
    enhancement: list[dict[str, Any]]
    averages: list[dict[str, Any]]
    timing: list[dict[str, Any]]
    markdown: str
    labels: dict[Setting, str]
    files: list[Path] = field(default_factory=list)
    figures: list[Path] = field(default_factory=list)


def _enhancement_rows(
    fields: Mapping[str, Any], label: str, rows: int, by_planner: Mapping[str, Sequence[Any]]
) -> list[dict[str, Any]]:
    """Table 3 lines of one setting or map: mgwo against each rival (none without mgwo)."""
    reference = by_planner.get(REFERENCE)
    if reference is None:
        return []
    return [
        {**fields, "label": label, "rows": rows, "rival": rival, **enhancement(reference, cell)}
        for rival, cell in by_planner.items()
        if rival != REFERENCE
    ]


def _pooled(
    groups: Mapping[Setting, Mapping[str, Sequence[Mapping[str, Any]]]],
    settings: Iterable[Setting],
) -> dict[str, list[Mapping[str, Any]]]:
    """The records of ``settings`` by planner, in the report's planner order."""
    cells: dict[str, list[Mapping[str, Any]]] = {}
    for setting in settings:
        for planner, cell in groups[setting].items():
            cells.setdefault(planner, []).extend(cell)
    return {p: cells[p] for p in planner_order(cells)}


def build_summary(records: Iterable[Mapping[str, Any]]) -> Summary:
    """The summary tables of ``records`` (nothing written)."""
    records = list(records)
    groups = group_records(records)
    labels = setting_labels(groups)
    maps = map_groups(groups)
    rows: list[dict[str, Any]] = []
    enh: list[dict[str, Any]] = []
    for setting, by_planner in groups.items():
        for planner, cell in by_planner.items():
            rows.append({**setting_fields(setting), "planner": planner, **cell_stats(cell)})
        if row_of(setting) is None:
            enh += _enhancement_rows(setting_fields(setting), labels[setting], 1, by_planner)
    map_rows: list[dict[str, Any]] = []
    for group, members in maps.items():
        pooled = _pooled(groups, (s for _, s in members))
        for planner, cell in pooled.items():
            map_rows.append(
                {**map_fields(group), "planner": planner, "rows": len(members), **cell_stats(cell)}
            )
        fields = {"scenario": group.map, "scenario_hash": None, **map_fields(group)}
        del fields["map"]
        enh += _enhancement_rows(fields, map_label(group), len(members), pooled)
    averages = _averages(enh)
    timing = _timing(groups)
    markdown = summary_markdown(records, groups, labels, rows, map_rows, enh, averages, timing)
    return Summary(rows, map_rows, enh, averages, timing, markdown, labels)


def _timing(groups: Mapping[Setting, Mapping[str, Sequence[Mapping[str, Any]]]]) -> list[dict]:
    """Wall and CPU time per episode of each planner over every setting."""
    cells: dict[str, list[Mapping[str, Any]]] = {}
    for by_planner in groups.values():
        for planner, cell in by_planner.items():
            cells.setdefault(planner, []).extend(cell)
    out = []
    for planner in sorted(cells, key=lambda n: (n != REFERENCE, n)):
        walls = [float(r["wall_s"]) for r in cells[planner] if r.get("wall_s") is not None]
        cpus = [float(r["cpu_s"]) for r in cells[planner] if r.get("cpu_s") is not None]
        out.append(
            {
                "planner": planner,
                "episodes": len(cells[planner]),
                "wall_s_mean": mean(walls),
                "wall_s_total": math.fsum(walls),
                "cpu_s_mean": mean(cpus),
                "cpu_s_total": math.fsum(cpus) if cpus else None,
            }
        )
    return out


def _averages(enh: Sequence[Mapping[str, Any]]) -> list[dict[str, Any]]:
    """Mean enhancement rate of each rival over the scenarios (per parameters and step limit)."""
    buckets: dict[tuple[str, int, str], list[float]] = {}
    for row in enh:
        max_steps = -1 if row["max_steps"] is None else int(row["max_steps"])
        bucket = buckets.setdefault((row["params"], max_steps, row["rival"]), [])
        if row["rate_pct"] is not None:
            bucket.append(row["rate_pct"])
    return [
        {
            "params": params,
            "max_steps": None if max_steps < 0 else max_steps,
            "rival": rival,
            "scenarios": len(rates),
            "rate_pct_mean": mean(rates),
        }
        for (params, max_steps, rival), rates in sorted(buckets.items())
    ]


def _csv_value(value: Any) -> str:
    if value is None:
        return ""
    if isinstance(value, float):
        return format(value, ".10g")
    return str(value)


def to_csv(rows: Iterable[Mapping[str, Any]], columns: Sequence[str]) -> str:
    """CSV text of ``rows`` with ``columns`` (None as empty, floats to 10 digits)."""
    buffer = io.StringIO()
    writer = csv.writer(buffer, lineterminator="\n")
    writer.writerow(columns)
    for row in rows:
        writer.writerow([_csv_value(row.get(c)) for c in columns])
    return buffer.getvalue()


def _write(path: Path, text: str) -> Path:
    try:
        path.write_text(text, encoding="utf-8")
    except OSError as exc:
        raise ParameterError(f"{path}: cannot write ({exc.strerror})") from None
    return path


def summarize(
    out: str | os.PathLike[str],
    *,
    figures: bool = True,
    row_figures: bool = False,
    progress: bool = False,
) -> Summary:
    """Rebuild ``summary.md``, ``summary.csv``, ``enhancement.csv`` (and ``maps.csv`` when
    there are ``.scen`` rows) of ``out`` from its ``results.jsonl``; with ``figures``, the
    length-ratio plots (one per ``.scen`` map, and per row too with ``row_figures``), with a
    progress bar on stderr when ``progress``."""
    folder = Path(out)
    records = load_results(folder)
    summary = build_summary(records)
    summary.files = [
        _write(folder / SUMMARY_MD, summary.markdown),
        _write(folder / SUMMARY_CSV, to_csv(summary.rows, SUMMARY_COLUMNS)),
        _write(folder / ENHANCEMENT_CSV, to_csv(summary.enhancement, ENHANCEMENT_COLUMNS)),
    ]
    if summary.maps:
        summary.files.append(_write(folder / MAPS_CSV, to_csv(summary.maps, MAP_COLUMNS)))
    if figures:
        summary.figures = length_ratio_figures(
            records, folder / FIGURES_DIR, row_figures=row_figures, progress=progress
        )
    return summary
