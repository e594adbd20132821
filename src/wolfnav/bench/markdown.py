"""The Markdown of ``summary.md``: a table per scenario setting, one per ``.scen`` map (its
aggregate, then its rows in numeric order), Table 3 and the time per episode, SPL first.

Only text: the numbers come from :mod:`wolfnav.bench.report`, which builds and writes them.
"""

from __future__ import annotations

import math
from collections.abc import Iterable, Mapping, Sequence
from typing import Any

from wolfnav.bench.results import RESULTS_FILE
from wolfnav.bench.stats import (
    REFERENCE,
    SETTING_COLUMNS,
    MapGroup,
    Setting,
    json_params,
    map_fields,
    map_groups,
    map_label,
    row_of,
    setting_fields,
)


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
            ("unreachable", "unreachable"),
            ("timeouts", "timeout"),
            ("stuck", "stuck"),
            ("errors", "error"),
        )
        if row.get(key)
    ]
    if row.get("unreachable_wrong"):
        parts[1 if row.get("collisions") else 0] += f" ({row['unreachable_wrong']} with a path)"
    return ", ".join(parts) if parts else "–"


def _table(header: Sequence[str], lines: Iterable[Sequence[str]]) -> list[str]:
    out = ["| " + " | ".join(header) + " |", "|" + "|".join("---" for _ in header) + "|"]
    out.extend("| " + " | ".join(cells) + " |" for cells in lines)
    return out


def _spl(row: Mapping[str, Any]) -> str:
    text = _num(row["spl"], 3)
    if row["spl_excluded"]:
        text += f" ({row['spl_excluded']} excl.)"
    return text


def _length(row: Mapping[str, Any]) -> str:
    text = _num(row["path_length_mean"], 2)
    if row["path_length_std"] is not None:
        text += f" ± {row['path_length_std']:.2f}"
    return text


def _collisions(row: Mapping[str, Any]) -> str:
    return f"{row['collisions']} ({_pct(row['collision_rate'])})"


_INTRO = (
    "SPL (the headline score; Anderson et al. 2018, success weighted by path length) = mean "
    "over episodes of S · ℓ / max(p, ℓ): S = 1 when the episode reached the goal without a "
    "contact, ℓ the optimal length, p the driven length; 1 is every episode reached along "
    "the optimum, 0 none reached. Episodes whose optimum is unknown (no oracle path: the "
    "goal cannot be reached) are left out of SPL and counted as '(k excl.)'; an error "
    "counts as 0. Success = reached / n (an error counts as a failure). Failures "
    "list the other endings; 'unreachable' is the planner's proof that no path exists "
    "(correct when the optimum is n/a; '(k with a path)' counts wrong claims). Path length "
    "(mean ± std), length ratio, steps and turn are over the reached episodes; clearance "
    "(mean / worst) and dithering (the mean share of the path driven again over ground "
    "already driven: 0 never came back, about 0.5 out and back; n/a in records older than "
    "the measure) over all that ran. BARN score (secondary) = mean of success · OT / "
    "clip(AT, 2·OT, 8·OT), OT = optimal length / max speed, AT = simulated time (0.5 at "
    "best, so it saturates for planners that drive near the top speed). Planning times are "
    "wall-clock (median over episodes of each episode's median and 99th percentile) and "
    "vary between runs and machines; every other number reproduces from the episodes."
)
_SETTING_HEADER = (
    "planner",
    "n",
    "SPL",
    "success",
    "failures",
    "collisions (episodes)",
    "path length [m]",
    "ratio mean",
    "ratio max",
    "steps",
    "turn [rad]",
    "clearance [m]",
    "dithering",
    "plan ms med / p99",
    "BARN score",
)


def _setting_markdown(label: str, cells: Sequence[Mapping[str, Any]]) -> list[str]:
    optimal = cells[0]["optimal_length"] if cells else None
    known = isinstance(optimal, int | float) and math.isfinite(optimal)
    unit = " m" if known else ""
    lines = [f"## {label}", "", f"Optimal length {_num(optimal, 2)}{unit}.", ""]
    table = [
        (
            r["planner"],
            str(r["n"]),
            _spl(r),
            _pct(r["success_rate"]),
            _failures(r),
            _collisions(r),
            _length(r),
            _num(r["length_ratio_mean"], 3),
            _num(r["length_ratio_max"], 3),
            _num(r["steps_mean"], 0),
            _num(r["total_turn_mean"], 2),
            f"{_num(r['min_clearance_mean'], 3)} / {_num(r['min_clearance_min'], 3)}",
            _num(r["dithering_mean"], 3),
            f"{_num(r['plan_ms_median'], 2)} / {_num(r['plan_ms_p99'], 2)}",
            _num(r["score"], 3),
        )
        for r in cells
    ]
    return [*lines, *_table(_SETTING_HEADER, table), ""]


def _map_markdown(
    group: MapGroup,
    members: Sequence[tuple[int, Setting]],
    aggregate: Sequence[Mapping[str, Any]],
    by_setting: Mapping[tuple, Sequence[Mapping[str, Any]]],
) -> list[str]:
    """A ``.scen`` map: the aggregate over its rows per planner, then one line per row and
    planner, rows in numeric order."""
    label = map_label(group)
    lines = [
        f"## {label}: {len(members)} .scen rows",
        "",
        "Over every row and seed of the map (one episode each); ratio over the reached ones.",
        "",
    ]
    header = (
        "planner",
        "rows",
        "episodes",
        "SPL",
        "success",
        "failures",
        "collisions (episodes)",
        "ratio mean",
        "ratio max",
        "clearance [m]",
        "dithering",
        "BARN score",
    )
    table = [
        (
            r["planner"],
            str(r["rows"]),
            str(r["n"]),
            _spl(r),
            _pct(r["success_rate"]),
            _failures(r),
            _collisions(r),
            _num(r["length_ratio_mean"], 3),
            _num(r["length_ratio_max"], 3),
            f"{_num(r['min_clearance_mean'], 3)} / {_num(r['min_clearance_min'], 3)}",
            _num(r["dithering_mean"], 3),
            _num(r["score"], 3),
        )
        for r in aggregate
    ]
    lines += [*_table(header, table), "", f"### {label}: per row", ""]
    row_header = (
        "row",
        "optimal [m]",
        "planner",
        "n",
        "SPL",
        "success",
        "failures",
        "collisions",
        "path length [m]",
        "ratio",
        "steps",
    )
    row_table = []
    for row, setting in members:
        for r in by_setting[tuple(setting_fields(setting).values())]:
            row_table.append(
                (
                    str(row),
                    _num(r["optimal_length"], 2),
                    r["planner"],
                    str(r["n"]),
                    _spl(r),
                    _pct(r["success_rate"]),
                    _failures(r),
                    str(r["collisions"]),
                    _length(r),
                    _num(r["length_ratio_mean"], 3),
                    _num(r["steps_mean"], 0),
                )
            )
    return [*lines, *_table(row_header, row_table), ""]


def summary_markdown(
    records: Sequence[Mapping[str, Any]],
    groups: Mapping[Setting, Mapping[str, Any]],
    labels: Mapping[Setting, str],
    rows: Sequence[Mapping[str, Any]],
    map_rows: Sequence[Mapping[str, Any]],
    enh: Sequence[Mapping[str, Any]],
    averages: Sequence[Mapping[str, Any]],
    timing: Sequence[Mapping[str, Any]],
) -> str:
    """The text of ``summary.md``: an introduction, a table per scenario setting or
    ``.scen`` map, Table 3 and the time per episode."""
    planners = sorted({r["planner"] for r in records})
    versions = sorted({str(r.get("wolfnav_version")) for r in records})
    errors = sum(1 for r in records if r.get("status") == "error")
    maps = map_groups(groups)
    lines = [
        "# Benchmark summary",
        "",
        f"Built from `{RESULTS_FILE}` alone: {len(records)} episodes ({errors} errors), "
        f"{len(groups)} scenario settings"
        + (
            f" ({sum(len(m) for m in maps.values())} of them .scen rows of {len(maps)} maps)"
            if maps
            else ""
        )
        + f", {len(planners)} planners; wolfnav {', '.join(versions)}. Rebuild with "
        "`wolfnav bench --summarize-only --out DIR`.",
        "",
        _INTRO,
        "",
    ]
    by_setting: dict[tuple, list[Mapping[str, Any]]] = {}
    for row in rows:
        by_setting.setdefault(tuple(row[c] for c in SETTING_COLUMNS), []).append(row)
    by_map: dict[tuple, list[Mapping[str, Any]]] = {}
    for row in map_rows:
        by_map.setdefault((row["map"], row["params"], row["max_steps"]), []).append(row)
    shown: set[MapGroup] = set()
    for setting in groups:
        found = row_of(setting)
        if found is None:
            cells = by_setting[tuple(setting_fields(setting).values())]
            lines += _setting_markdown(labels[setting], cells)
        elif found[0] not in shown:
            group = found[0]
            shown.add(group)
            key = tuple(map_fields(group).values())
            lines += _map_markdown(group, maps[group], by_map[key], by_setting)
    lines += _enhancement_markdown(enh, averages)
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
    enh: Sequence[Mapping[str, Any]], averages: Sequence[Mapping[str, Any]]
) -> list[str]:
    lines = ["## Table 3: enhancement rate of mgwo", ""]
    if not enh:
        lines += [f"No table: `{REFERENCE}` and at least one rival are needed in one scenario.", ""]
        return lines
    lines += [
        "rate = (L_rival − L_mgwo) / L_rival × 100 %, L = mean path length over the seeds where "
        "both reached (positive: mgwo drives shorter); p = two-sided paired Wilcoxon "
        "signed-rank test on the per-seed lengths (n/a below 6 pairs or with no difference). "
        "The rows of a .scen map are pooled: a pair is a row and seed where both reached.",
        "",
    ]
    table = [
        (
            row["label"],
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
