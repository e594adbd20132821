"""Competence on generated world families: generate them, sweep the planners, write
docs/generalisation.md (issue 20).

    python benchmarks/generalisation.py                  # generate, sweep (resumes), write the doc
    python benchmarks/generalisation.py --summarize-only # rebuild the doc and figures only
    python benchmarks/generalisation.py --count 4 --results /tmp/gen --doc /tmp/gen/doc.md

Each family gets ``--count`` worlds of seeds ``--world-seed`` .. ``--world-seed + count - 1``
(``wolfnav generate FAMILY --seed S``), ``round(--unreachable x count)`` of them unreachable
by construction, in ``RESULTS/worlds/FAMILY/``; the scenario files are regenerable from the
seeds and are not committed, ``index.csv`` and ``generation.json`` (the definition and each
world's scenario hash) are. ``wolfnav bench`` then runs every world x planner x seed into
``RESULTS/results.jsonl`` (an interrupted run resumes). The document and the figures of the
worst episodes are computed from the records (and the worlds' index) alone.
"""

from __future__ import annotations

import argparse
import contextlib
import csv
import io
import json
import subprocess
import sys
import time
from concurrent.futures import ThreadPoolExecutor
from pathlib import Path
from typing import Any

from _generalisation_doc import Family, write_doc

from wolfnav import load_scenario
from wolfnav.bench import scenario_hash, sweep
from wolfnav.cli.main import main as wolfnav_main
from wolfnav.errors import WolfnavError
from wolfnav.world.generate import FAMILIES

PLANNERS = "mgwo,dstar-lite,tangent-bug"
SEEDS = "0,1"
COUNT = 50
WORLD_SEED = 1000
UNREACHABLE = 0.2


def family_options(items: list[str], family: str) -> dict[str, str]:
    """The ``--option`` values for ``family``: ``KEY=VALUE`` for every family,
    ``FAMILY.KEY=VALUE`` for one (the later wins)."""
    out: dict[str, str] = {}
    for item in items:
        key, eq, value = item.partition("=")
        if not eq:
            raise SystemExit(f"generalisation: --option: expected [FAMILY.]KEY=VALUE, got {item!r}")
        name, dot, rest = key.partition(".")
        if not dot:
            out[key] = value
        elif name == family:
            out[rest] = value
    return out


def definition(args: argparse.Namespace, family: str) -> dict[str, Any]:
    """What makes a family's worlds: the arguments of ``wolfnav generate``."""
    return {
        "family": family,
        "count": args.count,
        "seed": args.world_seed,
        "unreachable": args.unreachable,
        "options": family_options(args.option, family),
    }


def generate_argv(spec: dict[str, Any], folder: Path) -> list[str]:
    """The ``wolfnav generate`` command line of a definition."""
    argv = ["generate", spec["family"], "--count", str(spec["count"]), "--seed", str(spec["seed"])]
    argv += ["--unreachable", str(spec["unreachable"]), "--out", str(folder)]
    for key, value in spec["options"].items():
        argv += ["--option", f"{key}={value}"]
    return argv


def read_generation(folder: Path) -> dict[str, Any] | None:
    """A family folder's ``generation.json``, None when there is none."""
    path = folder / "generation.json"
    return json.loads(path.read_text()) if path.is_file() else None


def read_index(folder: Path) -> list[dict[str, str]]:
    """The rows of a family folder's ``index.csv``."""
    with (folder / "index.csv").open(newline="", encoding="utf-8") as f:
        return list(csv.DictReader(f))


def up_to_date(folder: Path, spec: dict[str, Any]) -> bool:
    """Whether ``folder`` already holds the worlds of ``spec``, every file present."""
    done = read_generation(folder)
    if (
        done is None
        or {k: done.get(k) for k in spec} != spec
        or not (folder / "index.csv").is_file()
    ):
        return False
    return all((folder / row["file"]).is_file() for row in read_index(folder))


def _generate(spec: dict[str, Any], folder: Path, in_process: bool) -> tuple[int, str]:
    """Run ``wolfnav generate`` for one family (here or in a child process): status, output."""
    for old in folder.glob("*.yaml"):  # a run of another count leaves no stray world
        old.unlink()
    argv = generate_argv(spec, folder)
    if not in_process:
        done = subprocess.run(
            [sys.executable, "-m", "wolfnav.cli.main", *argv],
            capture_output=True,
            text=True,
            check=False,
        )
        return done.returncode, done.stdout + done.stderr
    buffer = io.StringIO()
    with contextlib.redirect_stdout(buffer), contextlib.redirect_stderr(buffer):
        status = wolfnav_main(argv)
    return status, buffer.getvalue()


def generate_worlds(args: argparse.Namespace, worlds: Path) -> None:
    """Generate every family not yet up to date (``--workers`` at a time), then record each
    world's scenario hash in its family's ``generation.json``."""
    todo = []
    for family in args.families:
        spec = definition(args, family)
        folder = worlds / family
        if up_to_date(folder, spec):
            print(f"generalisation: {family}: {spec['count']} worlds already in {folder}")
        else:
            folder.mkdir(parents=True, exist_ok=True)
            (folder / "generation.json").unlink(missing_ok=True)
            todo.append((spec, folder))
    if not todo:
        return
    print(f"generalisation: generating {', '.join(s['family'] for s, _ in todo)} ...", flush=True)

    def one(item: tuple[dict[str, Any], Path]) -> tuple[dict[str, Any], Path, int, str, float]:
        spec, folder = item
        began = time.perf_counter()
        status, text = _generate(spec, folder, in_process=args.workers == 1)
        return spec, folder, status, text, time.perf_counter() - began

    # Child processes run side by side; one worker generates here, one family after another
    # (its output captured while no other thread prints).
    with ThreadPoolExecutor(max_workers=args.workers) as pool:
        done = map(one, todo) if args.workers == 1 else pool.map(one, todo)
        for spec, folder, status, text, seconds in done:
            (folder / "generate.log").write_text(text)
            if status not in (0, 1):
                raise SystemExit(
                    f"generalisation: wolfnav generate {spec['family']} failed:\n{text}"
                )
            if status == 1:
                print(f"generalisation: {spec['family']}: the oracle disagrees on a world ({text})")
            hashes = {
                row["name"]: scenario_hash(load_scenario(folder / row["file"]))
                for row in read_index(folder)
            }
            record = {**spec, "command": "wolfnav " + " ".join(generate_argv(spec, folder))}
            record["scenario_hash"] = hashes
            (folder / "generation.json").write_text(json.dumps(record, indent=1) + "\n")
            print(f"generalisation: {spec['family']}: {spec['count']} worlds in {seconds:.1f} s")


def load_families(worlds: Path, families: list[str]) -> list[Family]:
    """The generated families found in ``worlds`` (those of ``families`` that exist)."""
    out = []
    for family in families:
        folder = worlds / family
        spec = read_generation(folder)
        if spec is None:
            continue
        out.append(Family(family, folder, spec, read_index(folder)))
    return out


def parse_args(argv: list[str] | None) -> argparse.Namespace:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--results", type=Path, default=Path("results/generated"))
    parser.add_argument("--doc", type=Path, default=Path("docs/generalisation.md"))
    parser.add_argument("--families", default=",".join(FAMILIES), help="comma-separated")
    parser.add_argument("--count", type=int, default=COUNT, help="worlds per family")
    parser.add_argument("--world-seed", type=int, default=WORLD_SEED, help="first world seed")
    parser.add_argument("--unreachable", type=float, default=UNREACHABLE, help="share")
    parser.add_argument(
        "--option",
        action="append",
        default=[],
        metavar="[FAMILY.]KEY=VALUE",
        help="a family option for wolfnav generate (FAMILY. for one family), repeatable",
    )
    parser.add_argument("--planners", default=PLANNERS)
    parser.add_argument(
        "--seeds", default=SEEDS, help="planner seeds, wolfnav bench syntax: 0,1 or 0-4; one: 0-0"
    )
    parser.add_argument("--workers", type=int, default=2)
    parser.add_argument("--summarize-only", action="store_true", help="doc and figures only")
    parser.add_argument("--no-progress", action="store_true")
    args = parser.parse_args(argv)
    args.families = [f.strip() for f in args.families.split(",") if f.strip()]
    unknown = sorted(set(args.families) - set(FAMILIES))
    if unknown:
        parser.error(f"unknown families {', '.join(unknown)}; known: {', '.join(FAMILIES)}")
    if args.workers < 1 or args.count < 1:
        parser.error("--workers and --count must be at least 1")
    return args


def main(argv: list[str] | None = None) -> int:
    try:
        return run(parse_args(argv))
    except WolfnavError as exc:
        print(f"generalisation: error: {exc}", file=sys.stderr)
        return 2
    except KeyboardInterrupt as exc:
        notes = getattr(exc, "__notes__", None) or ["run the same command again to resume"]
        print("; ".join(["generalisation: interrupted", *notes]), file=sys.stderr)
        return 130


def run(args: argparse.Namespace) -> int:
    """Generate, sweep and write the document (or only the document)."""
    worlds = args.results / "worlds"
    status = 0
    if not args.summarize_only:
        generate_worlds(args, worlds)
        outcome = sweep(
            [worlds / f for f in args.families],
            args.planners,
            args.seeds,
            out=args.results,
            workers=args.workers,
            progress=not args.no_progress,
            figures=False,
        )
        print(
            f"generalisation: {outcome.total} episodes: {outcome.ran} run now, "
            f"{outcome.repeated} repeated from another seed, {outcome.already_done} already "
            f"done, {outcome.errors} errors; {outcome.seconds:.0f} s"
        )
        status = 1 if outcome.errors else 0
    families = load_families(worlds, args.families)
    if not families:
        raise SystemExit(
            f"generalisation: no generated worlds in {worlds}; run without --summarize-only"
        )
    write_doc(args.doc, args.results, families, progress=not args.no_progress)
    print(f"generalisation: wrote {args.doc}")
    return status


if __name__ == "__main__":
    sys.exit(main())
