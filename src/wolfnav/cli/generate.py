"""``wolfnav generate``: write N scenario files of a generated world family, each with its
oracle length (or "no path") and its difficulty metrics, and an index of them.

World i of a run has the world seed ``--seed + i`` (``wolfnav.world.generate.generate``
rebuilds it alone); with ``--unreachable SHARE`` exactly ``round(SHARE * N)`` of them,
chosen by a permutation drawn from ``--seed``, get a blocker. The oracle (the exact
visibility graph every episode is measured against) then checks each world: a reachable one
must have a path and an unreachable one must not; a world where they disagree is reported
and the command exits 1.
"""

from __future__ import annotations

import argparse
import csv
import math
import sys
import time
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np
import yaml

from wolfnav.errors import ParameterError
from wolfnav.sim.episode import oracle_path
from wolfnav.viz._common import output_path
from wolfnav.viz.draw import agg_figure, draw_map, draw_start
from wolfnav.world.generate import COMMON as COMMON_OPTIONS
from wolfnav.world.generate import FAMILIES, METRICS, OPTIONS, GeneratedWorld, generate

if TYPE_CHECKING:
    from matplotlib.axes import Axes

INDEX = "index.csv"
MAX_COUNT = 100_000
COLUMNS = (
    "file", "name", "family", "seed", "construction", "blocker", "oracle_length", "optimal_length",
    "verified",
    *METRICS, "raster_length", "straight", "obstacles", "attempts",
)  # fmt: skip


def add_parser(sub: argparse._SubParsersAction) -> None:
    """Register ``generate``."""
    lines = [f"{name}: " + ", ".join(f"{k}={o.default}" for k, o in opts.items())
             for name, opts in OPTIONS.items()]  # fmt: skip
    common = ", ".join(f"{k}={o.default}" for k, o in COMMON_OPTIONS.items())
    p = sub.add_parser(
        "generate",
        help="write scenario files of a generated world family",
        description="Write COUNT scenario files of a world family to DIR, each with its oracle "
        "length (or 'no path') and BARN's difficulty metrics in a comment and in "
        f"DIR/{INDEX} (docs/generated-worlds.md).",
        epilog="Options (--option KEY=VALUE), with their defaults. Every family: "
        + common
        + ". "
        + "; ".join(lines)
        + ". Exit status: 0 when every world's oracle verdict matches its construction, 1 "
        "when one does not, 2 on bad input.",
    )
    p.add_argument("family", metavar="FAMILY", help="one of " + ", ".join(FAMILIES))
    p.add_argument("--count", type=int, default=10, help="worlds to write (default: 10)")
    p.add_argument("--seed", type=int, default=0, help="seed of the first world (default: 0)")
    p.add_argument("--out", required=True, metavar="DIR", help="folder for the files")
    p.add_argument(
        "--unreachable",
        type=float,
        default=0.0,
        metavar="SHARE",
        help="share of the worlds made unreachable by construction (default: 0)",
    )
    p.add_argument(
        "--option",
        action="append",
        default=[],
        metavar="KEY=VALUE",
        help="a family option, repeatable (e.g. --option count=60)",
    )
    p.add_argument("--preview", metavar="PNG", help="draw the first worlds (up to 12) here")
    p.set_defaults(handler=run)


def _parse_options(items: list[str]) -> dict[str, Any]:
    out: dict[str, Any] = {}
    for item in items:
        key, eq, value = item.partition("=")
        if not eq or not key.strip():
            raise ParameterError(f"--option: expected KEY=VALUE, got {item!r}")
        text = value.strip()
        try:
            out[key.strip()] = float(text) if text.lower() not in ("nan", "inf", "-inf") else text
        except ValueError:
            out[key.strip()] = text
    return out


def _check(args: argparse.Namespace) -> None:
    if args.family not in FAMILIES:
        generate(args.family, 0)  # raises the message naming the families
    if not 1 <= args.count <= MAX_COUNT:
        raise ParameterError(f"--count: expected an integer in 1..{MAX_COUNT}, got {args.count}")
    if args.seed < 0:
        raise ParameterError(f"--seed: expected a non-negative integer, got {args.seed}")
    if not (math.isfinite(args.unreachable) and 0.0 <= args.unreachable <= 1.0):
        raise ParameterError(f"--unreachable: expected a share in [0, 1], got {args.unreachable}")
    if args.preview:
        output_path(args.preview, {".png"})  # a bad preview path fails before the work
    out = Path(args.out)
    if out.exists() and not out.is_dir():
        raise ParameterError(f"--out: {out} exists and is not a folder")


def unreachable_indices(count: int, share: float, seed: int) -> set[int]:
    """Which of ``count`` worlds get a blocker: ``round(share * count)`` of them, drawn."""
    k = round(share * count)
    return {int(i) for i in np.random.default_rng(seed).permutation(count)[:k]}


def verify(world: GeneratedWorld) -> tuple[float, bool, np.ndarray, float]:
    """The oracle's length (inf: no path, nan: the oracle refused the query), whether it
    matches the construction, its path (k, 2) and its time in seconds."""
    began = time.perf_counter()
    best = oracle_path(world.scenario, world.scenario.goal.position)
    seconds = time.perf_counter() - began
    if best is None:
        return math.nan, False, np.empty((0, 2)), seconds
    return best.length, best.reachable == world.reachable, best.points, seconds


def preview(worlds: list[tuple[GeneratedWorld, np.ndarray]], path: str, columns: int = 4) -> None:
    """Draw ``worlds`` (with their oracle paths) side by side into the PNG ``path``."""
    target = output_path(path, {".png"})
    rows = math.ceil(len(worlds) / columns)
    cols = min(columns, len(worlds))
    fig = agg_figure(3.2 * cols, 3.4 * rows)
    for k, (world, points) in enumerate(worlds):
        draw_world(fig.add_subplot(rows, cols, k + 1), world, points)
    fig.savefig(target, dpi=110)


def draw_world(ax: Axes, world: GeneratedWorld, points: np.ndarray, note: str = "") -> None:
    """One world's panel: its map, start, goal and oracle path ``points`` (k, 2), titled
    with its name, how it was built and ``note``."""
    draw_map(ax, world.scenario)
    draw_start(ax, world.scenario)
    gx, gy = world.scenario.goal.position
    ax.plot([gx], [gy], marker="*", markersize=11, color="#d62728", linestyle="none")
    if points.shape[0]:
        ax.plot(points[:, 0], points[:, 1], color="#1f77b4", linewidth=1.2)
    what = world.blocker.split(" with ")[0] if world.blocker else "reachable"
    ax.set_title(f"{world.scenario.name}: {what}{note}", fontsize=8)
    ax.set_xlabel("")
    ax.set_ylabel("")


def _header(world: GeneratedWorld, length: float, ok: bool) -> str:
    if math.isnan(length):
        verdict = "oracle: error (the oracle refused the query)"
    elif math.isinf(length):
        verdict = "oracle: no path"
    else:
        optimal = max(length - world.scenario.goal.tolerance, 0.0)
        verdict = (
            f"oracle length: {length:.3f} m (an episode's optimal_length: {optimal:.3f} m, "
            "less the goal tolerance)"
        )
    build = "reachable" if world.reachable else f"unreachable ({world.blocker})"
    metrics = ", ".join(f"{k} {world.metrics[k]:.3f}" for k in METRICS)
    lines = [
        f"wolfnav generate: family {world.family}, world seed {world.seed}",
        f"construction: {build}; {verdict}" + ("" if ok else "  ** DISAGREES **"),
        f"difficulty (BARN, m): {metrics}",
    ]
    return "".join(f"# {line}\n" for line in lines)


def _row(world: GeneratedWorld, file: str, length: float, ok: bool) -> dict[str, Any]:
    oracle: Any = "error" if math.isnan(length) else "no path"
    optimal: Any = oracle
    if math.isfinite(length):
        oracle = round(length, 4)
        optimal = round(max(length - world.scenario.goal.tolerance, 0.0), 4)
    row: dict[str, Any] = {
        "file": file,
        "name": world.scenario.name,
        "family": world.family,
        "seed": world.seed,
        "construction": "reachable" if world.reachable else "unreachable",
        "blocker": world.blocker,
        "oracle_length": oracle,
        "optimal_length": optimal,
        "verified": ok,
        "obstacles": len(world.scenario.world.obstacles),
        "attempts": world.attempts,
    }
    for key in (*METRICS, "raster_length", "straight"):
        row[key] = round(world.metrics[key], 4)
    return row


def run(args: argparse.Namespace) -> int:
    """Generate, verify with the oracle and write; one summary line per world."""
    _check(args)
    options = _parse_options(args.option)
    generate(args.family, args.seed, **options)  # bad options fail before anything is written
    out = Path(args.out)
    try:
        out.mkdir(parents=True, exist_ok=True)
    except OSError as err:
        raise ParameterError(f"--out: cannot make the folder {out} ({err.strerror})") from None
    blocked = unreachable_indices(args.count, args.unreachable, args.seed)
    rows, worlds, disagree = [], [], 0
    for i in range(args.count):
        world = generate(args.family, args.seed + i, unreachable=i in blocked, **options)
        length, ok, points, oracle_s = verify(world)
        disagree += not ok
        file = f"{world.scenario.name}.yaml"
        text = _header(world, length, ok) + yaml.safe_dump(
            world.scenario.to_dict(), sort_keys=False, default_flow_style=None, width=100
        )
        (out / file).write_text(text, encoding="utf-8")
        rows.append(_row(world, file, length, ok))
        worlds.append((world, points))
        r = rows[-1]
        print(
            f"{file}: {r['construction']}, oracle {r['oracle_length']}"
            f"{'' if ok else ' (DISAGREES with the construction)'}, tortuosity "
            f"{r['tortuosity']}, generated in {world.seconds:.2f} s, oracle {oracle_s:.2f} s"
        )
    with (out / INDEX).open("w", newline="", encoding="utf-8") as f:
        writer = csv.DictWriter(f, fieldnames=COLUMNS)
        writer.writeheader()
        writer.writerows(rows)
    print(f"wrote {args.count} scenarios and {INDEX} to {out}")
    if args.preview:
        preview(worlds[:12], args.preview)
        print(f"preview: {args.preview}")
    if disagree:
        print(f"wolfnav: {disagree} world(s) where the oracle disagrees", file=sys.stderr)
        return 1
    return 0
