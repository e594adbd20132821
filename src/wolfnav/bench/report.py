"""``summary.md``, ``summary.csv`` and ``enhancement.csv``, rebuilt from ``results.jsonl`` alone."""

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
from wolfnav.bench.results import RESULTS_FILE, load_results
from wolfnav.bench.stats import (
    REFERENCE,
    Setting,
    cell_stats,
    enhancement,
    group_records,
    json_params,
    mean,
    setting_labels,
)
from wolfnav.errors import ParameterError

SUMMARY_MD = "summary.md"
SUMMARY_CSV = "summary.csv"
ENHANCEMENT_CSV = "enhancement.csv"

SETTING_COLUMNS = ("scenario", "scenario_hash", "params", "max_steps")
STAT_COLUMNS = (
    "n",
    "reached",
    "errors",
    "timeouts",
    "stuck",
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
    "plan_ms_median",
    "plan_ms_p99",
    "score",
    "optimal_length",
    "wall_s_mean",
    "cpu_s_mean",
)
SUMMARY_COLUMNS = (*SETTING_COLUMNS, "planner", *STAT_COLUMNS)
ENHANCEMENT_COLUMNS = (
    *SETTING_COLUMNS,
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
    enhancement: list[dict[str, Any]]
    averages: list[dict[str, Any]]
    timing: list[dict[str, Any]]
    markdown: str
    labels: dict[Setting, str]
    files: list[Path] = field(default_factory=list)
    figures: list[Path] = field(default_factory=list)


def _setting_fields(setting: Setting) -> dict[str, Any]:
    return {
        "scenario": setting.scenario,
        "scenario_hash": setting.scenario_hash,
        "params": setting.params,
        "max_steps": setting.max_steps_value,
    }


def build_summary(records: Iterable[Mapping[str, Any]]) -> Summary:
    """The summary tables of ``records`` (nothing written)."""
    records = list(records)
    groups = group_records(records)
    labels = setting_labels(groups)
    rows: list[dict[str, Any]] = []
    enh: list[dict[str, Any]] = []
    for setting, by_planner in groups.items():
        for planner, cell in by_planner.items():
            rows.append({**_setting_fields(setting), "planner": planner, **cell_stats(cell)})
        reference = by_planner.get(REFERENCE)
        if reference is None:
            continue
        for rival, cell in by_planner.items():
            if rival != REFERENCE:
                enh.append(
                    {**_setting_fields(setting), "rival": rival, **enhancement(reference, cell)}
                )
    averages = _averages(enh)
    timing = _timing(groups)
    markdown = _markdown(records, groups, labels, rows, enh, averages, timing)
    return Summary(rows, enh, averages, timing, markdown, labels)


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


def _num(value: Any, digits: int) -> str:
    if value is None:
        return "n/a"
    text = f"{value:.{digits}f}"
    return text[1:] if text.startswith("-") and not text.strip("-0.") else text


def _pct(value: Any) -> str:
    return "n/a" if value is None else f"{100.0 * value:.1f} %"


def _p(value: float | None, note: str) -> str:
    if value is None:
        return f"n/a ({note})"
    return f"{value:.3f}" if value >= 1e-3 else f"{value:.1e}"


def _failures(row: Mapping[str, Any]) -> str:
    parts = [
        f"{label} {row[key]}"
        for key, label in (
            ("collisions", "collision"),
            ("timeouts", "timeout"),
            ("stuck", "stuck"),
            ("errors", "error"),
        )
        if row[key]
    ]
    return ", ".join(parts) if parts else "–"


def _table(header: Sequence[str], lines: Iterable[Sequence[str]]) -> list[str]:
    out = ["| " + " | ".join(header) + " |", "|" + "|".join("---" for _ in header) + "|"]
    out.extend("| " + " | ".join(cells) + " |" for cells in lines)
    return out


def _markdown(
    records: Sequence[Mapping[str, Any]],
    groups: Mapping[Setting, Mapping[str, Any]],
    labels: Mapping[Setting, str],
    rows: Sequence[Mapping[str, Any]],
    enh: Sequence[Mapping[str, Any]],
    averages: Sequence[Mapping[str, Any]],
    timing: Sequence[Mapping[str, Any]],
) -> str:
    planners = sorted({r["planner"] for r in records})
    versions = sorted({str(r.get("wolfnav_version")) for r in records})
    errors = sum(1 for r in records if r.get("status") == "error")
    lines = [
        "# Benchmark summary",
        "",
        f"Built from `{RESULTS_FILE}` alone: {len(records)} episodes ({errors} errors), "
        f"{len(groups)} scenario settings, {len(planners)} planners; wolfnav "
        f"{', '.join(versions)}. Rebuild with `wolfnav bench --summarize-only --out DIR`.",
        "",
        "Success = reached / n (an error counts as a failure). Path length (mean ± std), "
        "length ratio, steps and turn are over the reached episodes; clearance (mean / worst) "
        "over all that ran. Score = mean of success · OT / clip(AT, 2·OT, 8·OT), OT = optimal "
        "length / max speed, AT = simulated time (0.5 at best). Planning times are wall-clock "
        "(median over episodes of each episode's median and 99th percentile) and vary between "
        "runs and machines; every other number reproduces from the episodes.",
        "",
    ]
    header = (
        "planner",
        "n",
        "success",
        "failures",
        "collisions (episodes)",
        "path length [m]",
        "ratio mean",
        "ratio max",
        "steps",
        "turn [rad]",
        "clearance [m]",
        "plan ms med / p99",
        "score",
    )
    by_setting: dict[tuple, list[Mapping[str, Any]]] = {}
    for row in rows:
        by_setting.setdefault(tuple(row[c] for c in SETTING_COLUMNS), []).append(row)
    for setting in groups:
        cells = by_setting[tuple(_setting_fields(setting).values())]
        optimal = cells[0]["optimal_length"] if cells else None
        known = isinstance(optimal, int | float) and math.isfinite(optimal)
        unit = " m" if known else ""
        lines += [f"## {labels[setting]}", "", f"Optimal length {_num(optimal, 2)}{unit}.", ""]
        table = []
        for r in cells:
            length = _num(r["path_length_mean"], 2)
            if r["path_length_std"] is not None:
                length += f" ± {r['path_length_std']:.2f}"
            table.append(
                (
                    r["planner"],
                    str(r["n"]),
                    _pct(r["success_rate"]),
                    _failures(r),
                    f"{r['collisions']} ({_pct(r['collision_rate'])})",
                    length,
                    _num(r["length_ratio_mean"], 3),
                    _num(r["length_ratio_max"], 3),
                    _num(r["steps_mean"], 0),
                    _num(r["total_turn_mean"], 2),
                    f"{_num(r['min_clearance_mean'], 3)} / {_num(r['min_clearance_min'], 3)}",
                    f"{_num(r['plan_ms_median'], 2)} / {_num(r['plan_ms_p99'], 2)}",
                    _num(r["score"], 3),
                )
            )
        lines += [*_table(header, table), ""]
    lines += _enhancement_markdown(groups, labels, enh, averages)
    lines += [
        "## Time per episode",
        "",
        "Wall and CPU time (of the episode's thread) measured in the worker around each "
        "episode, oracle included; wall time also depends on the machine's load.",
        "",
        *_table(
            ("planner", "episodes", "wall mean [s]", "wall total [s]", "CPU mean [s]"),
            [
                (
                    t["planner"],
                    str(t["episodes"]),
                    _num(t["wall_s_mean"], 2),
                    _num(t["wall_s_total"], 0),
                    _num(t["cpu_s_mean"], 2),
                )
                for t in timing
            ],
        ),
        "",
    ]
    return "\n".join(lines).rstrip() + "\n"


def _enhancement_markdown(
    groups: Mapping[Setting, Any],
    labels: Mapping[Setting, str],
    enh: Sequence[Mapping[str, Any]],
    averages: Sequence[Mapping[str, Any]],
) -> list[str]:
    lines = ["## Table 3: enhancement rate of mgwo", ""]
    if not enh:
        lines += [f"No table: `{REFERENCE}` and at least one rival are needed in one scenario.", ""]
        return lines
    lines += [
        "rate = (L_rival − L_mgwo) / L_rival × 100 %, L = mean path length over the seeds where "
        "both reached (positive: mgwo drives shorter); p = two-sided paired Wilcoxon "
        "signed-rank test on the per-seed lengths (n/a below 6 pairs or with no difference).",
        "",
    ]
    label_of = {tuple(_setting_fields(s).values()): labels[s] for s in groups}
    table = [
        (
            label_of[tuple(row[c] for c in SETTING_COLUMNS)],
            row["rival"],
            str(row["pairs"]),
            _num(row["rival_length_mean"], 2),
            _num(row["mgwo_length_mean"], 2),
            _num(row["rate_pct"], 2),
            f"{row['mgwo_shorter']} / {row['pairs']}",
            _p(row["wilcoxon_p"], row["p_note"]),
        )
        for row in enh
    ]
    header = ("scenario", "rival", "pairs", "L_rival [m]", "L_mgwo [m]", "rate [%]")
    lines += [*_table((*header, "mgwo shorter", "p"), table), ""]
    lines += ["### Mean rate over scenarios", ""]
    avg_table = []
    for row in averages:
        extra = []
        if json_params(row["params"]):
            extra.append(row["params"])
        if row["max_steps"] is not None:
            extra.append(f"max_steps {row['max_steps']}")
        rival = row["rival"] + (f" ({'; '.join(extra)})" if extra else "")
        avg_table.append((rival, str(row["scenarios"]), _num(row["rate_pct_mean"], 2)))
    lines += [*_table(("rival", "scenarios", "mean rate [%]"), avg_table), ""]
    return lines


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


def summarize(out: str | os.PathLike[str], *, figures: bool = True) -> Summary:
    """Rebuild ``summary.md``, ``summary.csv`` and ``enhancement.csv`` of ``out`` from its
    ``results.jsonl`` (and, with ``figures``, the length-ratio box plots)."""
    folder = Path(out)
    records = load_results(folder)
    summary = build_summary(records)
    summary.files = [
        _write(folder / SUMMARY_MD, summary.markdown),
        _write(folder / SUMMARY_CSV, to_csv(summary.rows, SUMMARY_COLUMNS)),
        _write(folder / ENHANCEMENT_CSV, to_csv(summary.enhancement, ENHANCEMENT_COLUMNS)),
    ]
    if figures:
        summary.figures = length_ratio_figures(records, folder / FIGURES_DIR)
    return summary
