"""docs/metaheuristics.md from the records of results/metaheuristics (nothing typed in).

Tables: every planner over the seven paper maps (success, SPL, its mean path length over
mgwo's on the episodes both reached, paired by map and seed, with the Wilcoxon signed-rank
p of those pairs: :func:`wolfnav.bench.stats.enhancement`), SPL map by map, and the time
per control step of each planner (the records' median planning time per step).
"""

from __future__ import annotations

from collections import defaultdict
from collections.abc import Sequence
from pathlib import Path

from _doc_sections import write_section

from wolfnav.bench import load_results
from wolfnav.bench.stats import Record, cell_stats, enhancement, median, spl


def fmt(value: float | None, spec: str = ".3f") -> str:
    """A number, or n/a."""
    return "n/a" if value is None else format(value, spec)


def _p(value: float | None, note: str) -> str:
    if value is None:
        return f"n/a ({note})" if note else "n/a"
    return f"{value:.2g}" if value >= 1e-3 else f"{value:.0e}"


def _complete(records: Sequence[Record], planners: Sequence[str]) -> set[tuple[str, int]]:
    """The (scenario, seed) episodes every one of ``planners`` has a record of."""
    have: dict[tuple[str, int], set[str]] = defaultdict(set)
    for r in records:
        have[(r["scenario"], int(r["seed"]))].add(r["planner"])
    return {key for key, names in have.items() if names >= set(planners)}


def _ranges(values: Sequence[int]) -> str:
    """``0-4, 7`` for [0, 1, 2, 3, 4, 7]; ``none`` when empty."""
    if not values:
        return "none"
    parts, start = [], values[0]
    for prev, cur in zip(values, [*values[1:], None], strict=True):
        if cur != prev + 1:
            parts.append(str(start) if start == prev else f"{start}-{prev}")
            start = cur
    return ", ".join(parts)


def _label(name: str) -> str:
    return f"`{name}`" if ":" in name else f"**{name}** (ours)"


def overall_table(
    by_planner: dict[str, list[Record]], reference: str
) -> tuple[list[str], list[str]]:
    """Every planner on all maps pooled, best SPL first; also the planners in that order."""
    rows = []
    for name, records in by_planner.items():
        stats = cell_stats(records)
        value = stats["spl"]
        vs = enhancement(by_planner[reference], records) if name != reference else None
        ratio = None
        if vs and vs["rival_length_mean"] and vs["mgwo_length_mean"]:
            ratio = vs["rival_length_mean"] / vs["mgwo_length_mean"]
        rows.append((value if value is not None else -1.0, name, stats, vs, ratio))
    rows.sort(key=lambda row: (-row[0], row[1]))
    lines = [
        f"| planner | episodes | reached | collisions | SPL | length / {reference}'s "
        f"(pairs) | {reference} shorter | Wilcoxon p | ms per step |",
        "|---|---|---|---|---|---|---|---|---|",
    ]
    for _, name, stats, vs, ratio in rows:
        n = stats["n"]
        if vs is None:
            paired, shorter, p = "1 (reference)", "", ""
        else:
            paired = f"{fmt(ratio)} ({vs['pairs']})"
            shorter = f"{vs['mgwo_shorter']} of {vs['pairs']}"
            p = _p(vs["wilcoxon_p"], vs["p_note"])
        lines.append(
            f"| {_label(name)} | {n} | {stats['reached']} ({100 * stats['reached'] / n:.0f} %) | "
            f"{stats['collisions']} | {fmt(stats['spl'])} | {paired} | {shorter} | {p} | "
            f"{fmt(stats['plan_ms_median'], '.2f')} |"
        )
    return lines, [row[1] for row in rows]


def map_table(records: Sequence[Record], planners: Sequence[str], maps: Sequence[str]) -> list[str]:
    """SPL of every planner on every map (the order of the overall table)."""
    cell: dict[tuple[str, str], list[Record]] = defaultdict(list)
    for r in records:
        cell[(r["planner"], r["scenario"])].append(r)
    short = [m.removeprefix("paper-") for m in maps]
    lines = ["| planner | " + " | ".join(short) + " |", "|---|" + "---|" * len(maps)]
    for name in planners:
        values = [fmt(spl(cell[(name, m)])[0], ".2f") for m in maps]
        lines.append(f"| {_label(name)} | " + " | ".join(values) + " |")
    return lines


def time_table(by_planner: dict[str, list[Record]], reference: str) -> list[str]:
    """Planning time per control step: each planner's median over its episodes of the
    per-episode median and 99th percentile, and its ratio to ``reference``'s."""
    base = median(r.get("plan_ms_median") for r in by_planner[reference]) or float("nan")
    rows = []
    for name, records in by_planner.items():
        med = median(r.get("plan_ms_median") for r in records)
        p99 = median(r.get("plan_ms_p99") for r in records)
        rows.append((med if med is not None else float("inf"), name, med, p99))
    rows.sort()
    lines = [
        f"| planner | median ms per step | p99 ms per step | / {reference}'s |",
        "|---|---|---|---|",
    ]
    for _, name, med, p99 in rows:
        ratio = f"{med / base:.0f}x" if med is not None else "n/a"
        lines.append(f"| {_label(name)} | {fmt(med, '.3f')} | {fmt(p99, '.3f')} | {ratio} |")
    return lines


def write_doc(
    doc: Path,
    results: Path,
    *,
    scenarios: Sequence[str],
    planners: Sequence[str],
    seeds: int,
    reference: str,
) -> None:
    """Write the sweep's section of ``doc`` from ``results``/results.jsonl: the planned
    ``scenarios`` x ``planners`` x seeds ``0..seeds-1``, as far as they are recorded."""
    every = load_results(results)
    records = [r for r in every if r.get("status") != "error" and r["planner"] in planners]
    errors = sum(1 for r in every if r.get("status") == "error")
    # Only the episodes (map, seed) that every planner has count, so that all are measured
    # on the same ones; an interrupted sweep leaves the others out until it is completed.
    complete = _complete(records, planners)
    used = [r for r in records if (r["scenario"], int(r["seed"])) in complete]
    by_planner: dict[str, list[Record]] = {name: [] for name in planners}
    for r in used:
        by_planner[r["planner"]].append(r)
    maps = list(scenarios)
    ours = [p for p in planners if ":" not in p]
    theirs = [p for p in planners if ":" in p]
    planned = len(maps) * seeds
    per_map = {m: sorted(s for mm, s in complete if mm == m) for m in maps}
    status = f"All {planned} planned episodes per planner are in ({seeds} seeds on each map)."
    if len(complete) < planned:
        have = "; ".join(
            f"{m.removeprefix('paper-')}: {len(v)} ({_ranges(v)})" for m, v in per_map.items()
        )
        status = (
            f"**{len(complete)} of the {planned} planned episodes per planner ({len(maps)} "
            f"maps x {seeds} seeds) are in**; seeds per map: {have}. The sweep did not finish "
            "in the time it had on the shared machine; running `python "
            "benchmarks/metaheuristics.py` again runs the missing episodes only and rewrites "
            "this section."
        )
    if errors:
        status += f" {errors} episode(s) raised an error and are left out."
    if not used:
        text = f"No episode has a record of every planner yet. {status}"
        write_section(doc, "sweep", text, "Bring your own optimizer")
        return
    overall, order = overall_table(by_planner, reference)
    lines = [
        f"{len(maps)} scenarios x {len(planners)} planners ({len(ours)} of ours, "
        f"{len(theirs)} of mealpy): {len(used)} episodes. {status}",
        "",
        "Pooled over the maps. *reached*: episodes that reached the target without a "
        f"contact; *SPL*: success weighted by path length (docs/bench.md); *length / "
        f"{reference}'s*: the mean path length over {reference}'s on the episodes (map and "
        f"seed) both reached, with the number of those pairs; *{reference} shorter*: in how "
        f"many of those pairs {reference}'s path was the shorter; *Wilcoxon p*: "
        "two-sided signed-rank test of the paired lengths; *ms per step*: the median over "
        "the episodes of the median planning time per control step (sensing excluded).",
        "",
        *overall,
        "",
        "### SPL map by map",
        "",
        *map_table(used, order, maps),
        "",
        "### Time per control step",
        "",
        "The planner's decision per control step (tracker, memory, geodesic field and the "
        "optimisation of eq (5)), from the records' `plan_ms_median` and `plan_ms_p99`. Ours "
        "run eq (5) and the optimizer in one compiled call; an adapter calls the library, "
        "which calls eq (5) once per agent (mealpy, niapy) from Python. The times come from "
        "episodes run two at a time on a machine shared with other jobs, so they are "
        "slower than on a quiet one, for every planner alike; the ratios are what to read.",
        "",
        *time_table(by_planner, reference),
    ]
    write_section(doc, "sweep", "\n".join(lines), "Bring your own optimizer")
