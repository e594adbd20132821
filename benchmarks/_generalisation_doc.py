"""docs/generalisation.md from a generated-worlds sweep: per family x planner outcomes,
the paired test of mgwo against dstar-lite, and the worst mgwo episode of each family
re-simulated and drawn (used by ``benchmarks/generalisation.py``).

Every number comes from ``results.jsonl`` and the families' ``index.csv`` and
``generation.json``; a record counts for a family when its scenario hash is one of the
family's worlds, so records of worlds generated otherwise (another count or seed) are left
out.
"""

from __future__ import annotations

import math
import os
from collections.abc import Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from wolfnav import load_scenario, simulate
from wolfnav.bench import load_results, scenario_hash, spl
from wolfnav.bench.results import read_runs
from wolfnav.bench.stats import mean, paired_wilcoxon, planner_order
from wolfnav.viz import plot_episode
from wolfnav.world.generate import generate

Record = dict[str, Any]
REFERENCE, RIVAL = "mgwo", "dstar-lite"
# The worst failure first: touching something, then a false proof, then the rest.
FAILURE_RANK = {"collision": 0, "unreachable": 1, "stuck": 2, "timeout": 3, "error": 4}


@dataclass
class Family:
    """One generated family: its folder, definition (``generation.json``), index rows and
    the records of its worlds."""

    name: str
    folder: Path
    spec: dict[str, Any]
    index: list[dict[str, str]]
    records: list[Record] = field(default_factory=list)

    @property
    def rows(self) -> dict[str, dict[str, str]]:
        """The index rows by scenario hash."""
        hashes = self.spec["scenario_hash"]
        return {hashes[row["name"]]: row for row in self.index}

    def solvable(self) -> dict[str, bool]:
        """Whether each world (by scenario hash) is reachable by construction, which the
        oracle verified."""
        return {h: row["construction"] == "reachable" for h, row in self.rows.items()}


def fmt(value: float | None, spec: str = ".3f") -> str:
    """A number, or n/a."""
    return "n/a" if value is None else format(value, spec)


def _count(records: Sequence[Record], status: str) -> int:
    return sum(1 for r in records if r.get("status") == status)


def dithering(records: Sequence[Record]) -> float | None:
    """Mean of the records' ``dithering`` metric where they have it (None when none do)."""
    values = [r.get("dithering") for r in records]
    return mean(v for v in values if isinstance(v, int | float) and math.isfinite(v))


def cell_row(
    family: str, planner: str, records: Sequence[Record], solvable: dict[str, bool]
) -> dict[str, Any]:
    """The outcome counts and scores of one family x planner cell; ``solvable`` says which
    worlds (by scenario hash) have a path."""
    good = [r for r in records if solvable[r["scenario_hash"]]]
    bad = [r for r in records if not solvable[r["scenario_hash"]]]
    reached = [r for r in good if r.get("status") == "reached"]
    value, _, _ = spl(good)

    def split(status: str) -> str:
        return f"{_count(good, status)} / {_count(bad, status)}"

    return {
        "family": family,
        "planner": planner,
        "episodes": str(len(records)),
        "success": f"{len(reached)}/{len(good)}",
        "spl": fmt(value),
        "ratio": fmt(mean(r.get("length_ratio") for r in reached)),
        "detected": f"{_count(bad, 'unreachable')}/{len(bad)}",
        "wrong": str(_count(good, "unreachable")),
        "collisions": split("collision"),
        "stuck": split("stuck"),
        "timeouts": split("timeout"),
        "errors": str(_count(records, "error")),
        "dithering": fmt(dithering(records), ".3g"),
    }


COLUMNS = (
    ("family", "family"),
    ("planner", "planner"),
    ("episodes", "episodes"),
    ("success", "reached (solvable)"),
    ("spl", "SPL"),
    ("ratio", "length ratio"),
    ("detected", "`unreachable` (unsolvable)"),
    ("wrong", "wrong claims"),
    ("collisions", "collisions"),
    ("stuck", "stuck"),
    ("timeouts", "timeouts"),
    ("errors", "errors"),
    ("dithering", "dithering"),
)


def by_planner(records: Sequence[Record]) -> dict[str, list[Record]]:
    """Records by planner, ``mgwo`` first."""
    out: dict[str, list[Record]] = {}
    for r in records:
        out.setdefault(str(r["planner"]), []).append(r)
    return {p: out[p] for p in planner_order(out)}


def _pair_key(r: Record) -> tuple[str, int]:
    return str(r["scenario_hash"]), int(r["seed"])


def wilcoxon_row(family: Family) -> str | None:
    """The paired test of mgwo's and dstar-lite's length ratios on one family's (world, seed)
    pairs where both reached, as a table line; None without both planners."""
    cells = by_planner(family.records)
    if REFERENCE not in cells or RIVAL not in cells:
        return None
    ref = {_pair_key(r): r for r in cells[REFERENCE] if r.get("status") == "reached"}
    riv = {_pair_key(r): r for r in cells[RIVAL] if r.get("status") == "reached"}
    pairs = sorted(set(ref) & set(riv))
    a = [float(ref[k]["length_ratio"]) for k in pairs]
    b = [float(riv[k]["length_ratio"]) for k in pairs]
    p, note = paired_wilcoxon(b, a) if pairs else (None, "no pair")
    lower = sum(1 for x, y in zip(a, b, strict=True) if x < y)
    return (
        f"| {family.name} | {len(pairs)} | {fmt(mean(a))} | {fmt(mean(b))} | {lower}/{len(pairs)} "
        f"| {fmt(p, '.3g') if p is not None else note} |"
    )


def worst(family: Family) -> Record | None:
    """The mgwo episode of a family with the worst outcome: a failure on a solvable world
    (collision, wrong unreachable claim, stuck, timeout, error; then the farthest from the
    goal), else the highest length ratio."""
    solvable = family.solvable()
    mine = [r for r in family.records if r["planner"] == REFERENCE and solvable[r["scenario_hash"]]]
    failed = [r for r in mine if r.get("status") != "reached"]
    if failed:
        return min(
            failed,
            key=lambda r: (
                FAILURE_RANK.get(str(r.get("status")), 5),
                -(r.get("final_distance") or 0.0),
                r["scenario"],
                int(r["seed"]),
            ),
        )
    reached = [r for r in mine if r.get("length_ratio") is not None]
    if not reached:
        return None
    return max(reached, key=lambda r: (float(r["length_ratio"]), r["scenario"], -int(r["seed"])))


def world_of(family: Family, record: Record):
    """The scenario of a record: its file when present, else rebuilt from its seed."""
    row = family.rows[record["scenario_hash"]]
    path = family.folder / row["file"]
    if path.is_file():
        return load_scenario(path)
    options = {k: float(v) if _number(v) else v for k, v in family.spec["options"].items()}
    unreachable = row["construction"] == "unreachable"
    return generate(family.name, int(row["seed"]), unreachable=unreachable, **options).scenario


def _number(text: str) -> bool:
    try:
        float(text)
    except ValueError:
        return False
    return True


def worst_figure(family: Family, figures: Path, doc: Path) -> list[str]:
    """Re-simulate and draw a family's worst mgwo episode; the doc's lines about it."""
    record = worst(family)
    if record is None:
        return [f"**{family.name}**: no mgwo episode on a solvable world.", ""]
    scenario = world_of(family, record)
    if scenario_hash(scenario) != record["scenario_hash"]:
        return [f"**{family.name}**: `{record['scenario']}` could not be rebuilt as recorded.", ""]
    result = simulate(
        scenario,
        REFERENCE,
        int(record["seed"]),
        max_steps=record.get("max_steps"),
        **(record.get("params") or {}),
    )
    path = figures / f"worst-{family.name}.png"
    plot_episode(result, path)
    m = result.metrics
    same = m.status == record["status"] and _close(m.path_length, record.get("path_length"))
    check = (
        "the rerun repeats the recorded episode"
        if same
        else f"the rerun differs from the record: {m.status}, {fmt(m.path_length, '.2f')} m"
    )
    what = (
        f"ratio {fmt(record.get('length_ratio'))}"
        if record["status"] == "reached"
        else f"{fmt(record.get('final_distance'), '.1f')} m from the goal at the end"
    )
    rel = os.path.relpath(path, doc.parent)
    return [
        f"**{family.name}**: `{record['scenario']}`, seed {record['seed']}: "
        f"{record['status']} after {record.get('steps')} steps, {what} ({check}).",
        "",
        f"![worst mgwo episode on {family.name}]({rel})",
        "",
    ]


def _close(a: float | None, b: float | None) -> bool:
    if a is None or b is None:
        return a is None and b is None
    return math.isclose(a, b, rel_tol=1e-9, abs_tol=1e-9)


def world_lines(families: Sequence[Family]) -> list[str]:
    """How the worlds were made: one table line per family."""
    lines = [
        "| family | worlds | world seeds | unreachable by construction | oracle agrees | "
        "mean optimum (m, solvable) | mean tortuosity | options |",
        "|---|---|---|---|---|---|---|---|",
    ]
    for f in families:
        seeds = sorted(int(row["seed"]) for row in f.index)
        blocked = sum(1 for row in f.index if row["construction"] == "unreachable")
        agree = sum(1 for row in f.index if row["verified"] == "True")
        optimum = mean(float(r["optimal_length"]) for r in f.index if _number(r["optimal_length"]))
        tortuosity = mean(
            float(r["tortuosity"]) for r in f.index if r["construction"] == "reachable"
        )
        options = ", ".join(f"{k}={v}" for k, v in f.spec["options"].items()) or "defaults"
        lines.append(
            f"| {f.name} | {len(f.index)} | {seeds[0]}-{seeds[-1]} | {blocked} | "
            f"{agree}/{len(f.index)} | {fmt(optimum, '.1f')} | {fmt(tortuosity, '.2f')} | "
            f"{options} |"
        )
    return lines


def speed_lines(results: Path, families: Sequence[Family]) -> list[str]:
    """Episode cost per family (episodes that ran) and the sweep's recorded wall time."""
    lines = [
        "| family | episodes run | mean wall s | max wall s | mean CPU s |",
        "|---|---|---|---|---|",
    ]
    for f in families:
        ran = [r for r in f.records if r.get("same_as_seed") is None]
        walls = [r.get("wall_s") for r in ran]
        lines.append(
            f"| {f.name} | {len(ran)} | {fmt(mean(walls), '.2f')} | "
            f"{fmt(max((w for w in walls if w is not None), default=None), '.2f')} | "
            f"{fmt(mean(r.get('cpu_s') for r in ran), '.2f')} |"
        )
    runs = read_runs(results)
    minutes = sum(float(run.get("episodes_wall_s", 0.0)) for run in runs) / 60
    ran = sum(int(run.get("episodes_run", 0)) for run in runs)
    workers = sorted({str(run.get("backend")) for run in runs})
    lines += [
        "",
        f"`runs.jsonl`: {len(runs)} run(s) of the sweep ({', '.join(workers) or 'none'}) ran "
        f"{ran} episodes in {minutes:.1f} min of wall time (with the workers' start-up; the "
        "machine is shared, so times vary by up to twice).",
    ]
    return lines


def rerun_command(
    families: Sequence[Family], records: Sequence[Record], results: Path, doc: Path
) -> str:
    """The command line that regenerates these worlds and this sweep."""
    spec = families[0].spec
    planners = ",".join(planner_order({str(r["planner"]) for r in records}))
    seed_list = sorted({int(r["seed"]) for r in records})
    seeds = (
        ",".join(map(str, seed_list)) if len(seed_list) > 1 else f"{seed_list[0]}-{seed_list[0]}"
    )
    parts = [
        "python benchmarks/generalisation.py",
        f"--families {','.join(f.name for f in families)}",
        f"--count {spec['count']} --world-seed {spec['seed']} --unreachable {spec['unreachable']}",
    ]
    for f in families:
        parts += [f"--option {f.name}.{k}={v}" for k, v in f.spec["options"].items()]
    parts += [f"--planners {planners} --seeds {seeds}", f"--results {results} --doc {doc}"]
    return " ".join(parts)


def write_doc(doc: Path, results: Path, families: list[Family], *, progress: bool) -> None:
    """Write the document and the worst-episode figures from the sweep's records."""
    records = load_results(results)
    known = 0
    for f in families:
        hashes = set(f.spec["scenario_hash"].values())
        f.records = [r for r in records if r["scenario_hash"] in hashes]
        known += len(f.records)
    mine = [r for f in families for r in f.records]
    others = len(records) - known
    if not mine:
        raise SystemExit(f"generalisation: no records of these worlds in {results}")
    figures = results / "figures"
    figures.mkdir(parents=True, exist_ok=True)
    n_worlds = sum(len(f.index) for f in families)
    lines = [
        "# Generalisation: generated world families",
        "",
        f"Generated by `benchmarks/generalisation.py` from `{results}/results.jsonl` "
        f"({len(mine)} episodes on {n_worlds} worlds of {len(families)} families"
        + (f"; {others} records of other worlds left out" if others else "")
        + "). Every number below is computed from those records and the worlds' "
        "`index.csv`; rerun with",
        "",
        "```",
        rerun_command(families, mine, results, doc),
        "```",
        "",
        "(resumable: finished episodes are skipped; `--summarize-only` rebuilds this page and "
        "its figures from the records).",
        "",
        "## The worlds",
        "",
        "Each family's worlds come from `wolfnav generate FAMILY --count N --seed S "
        "--unreachable SHARE` (`docs/generated-worlds.md`): world i has the seed S + i, and "
        "round(SHARE x N) of them, chosen by a permutation drawn from S, get a blocker that "
        "walls the goal in or cuts the world in two (half of them leave a gap narrower than "
        "the robot). The oracle checks every world: a reachable one must have a path, an "
        "unreachable one must not. The scenario files are rebuilt from the seeds; "
        "`index.csv` and `generation.json` (the command and each world's scenario hash) "
        "are kept in each family's folder.",
        "",
        *world_lines(families),
        "",
        "## Outcomes per family and planner",
        "",
        "*Reached (solvable)*: reached without contact / episodes on worlds with a path. "
        "*SPL* over the same episodes. *Length ratio*: path / optimum, mean over the reached "
        "ones. *`unreachable` (unsolvable)*: episodes where the planner proved that no path "
        "exists / episodes on worlds without one; *wrong claims*: that proof on a world "
        "with a path. *Collisions, stuck, timeouts*: episodes on solvable / unsolvable "
        "worlds. *Dithering*: the mean of the records' `dithering` metric (n/a when the "
        "records do not have it). Seeds are the planners' seeds; a deterministic planner "
        "on the noiseless sensor repeats its episode for every seed (`same_as_seed`).",
        "",
        "| " + " | ".join(title for _, title in COLUMNS) + " |",
        "|" + "---|" * len(COLUMNS),
    ]
    solvable = {h: ok for f in families for h, ok in f.solvable().items()}
    for f in families:
        for planner, cell in by_planner(f.records).items():
            row = cell_row(f.name, planner, cell, solvable)
            lines.append("| " + " | ".join(row[k] for k, _ in COLUMNS) + " |")
    if len(families) > 1:
        for planner, cell in by_planner(mine).items():
            row = cell_row("all", planner, cell, solvable)
            lines.append("| " + " | ".join(f"**{row[k]}**" for k, _ in COLUMNS) + " |")
    lines += [
        "",
        "## mgwo against dstar-lite",
        "",
        "Length ratios on the (world, seed) pairs where both reached; two-sided paired "
        "Wilcoxon signed-rank test (`wolfnav.bench.stats.paired_wilcoxon`, at least 6 pairs). "
        "dstar-lite is deterministic, so its ratio is the same for both seeds of a world: "
        "the pairs of one world are not independent.",
        "",
        "| family | pairs | mgwo mean ratio | dstar-lite mean ratio | mgwo lower in | p |",
        "|---|---|---|---|---|---|",
    ]
    tests = [row for row in (wilcoxon_row(f) for f in families) if row is not None]
    lines += tests or ["| (no family with both planners) | | | | | |"]
    lines += [
        "",
        "## The worst mgwo episode of each family",
        "",
        "A failure on a solvable world when there is one (a collision first, then a wrong "
        "`unreachable` claim, stuck, timeout; among equals the one that ended farthest from "
        "the goal), else the highest length ratio; re-simulated with "
        "`wolfnav.simulate(scenario, 'mgwo', seed)` and drawn by `wolfnav.viz.plot_episode` "
        "(what `wolfnav run --plot` draws).",
        "",
    ]
    for f in families:
        if progress:
            print(f"generalisation: drawing the worst mgwo episode of {f.name} ...", flush=True)
        lines += worst_figure(f, figures, doc)
    lines += ["## Cost", "", *speed_lines(results, families)]
    doc.parent.mkdir(parents=True, exist_ok=True)
    doc.write_text("\n".join(lines) + "\n")
