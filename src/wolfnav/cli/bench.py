"""``wolfnav bench``: a sweep of scenarios x planners x seeds, resumable, with its summary."""

from __future__ import annotations

import argparse
import sys

from wolfnav.cli.arguments import step_limit
from wolfnav.cli.run import parse_params
from wolfnav.errors import ParameterError
from wolfnav.world.maps.scenarios import scen_scenarios

DEFAULT_OUT = "bench-results"


def add_parser(sub: argparse._SubParsersAction) -> None:
    """Register ``bench``."""
    p = sub.add_parser(
        "bench",
        help="run every scenario x planner x seed and summarise (resumable)",
        description="Run every scenario x planner x seed episode not yet in OUT/results.jsonl "
        "(one JSON line per episode), then write OUT/summary.md (SPL the headline score; "
        ".scen rows aggregated per map), OUT/summary.csv, OUT/maps.csv (with --scen), "
        "OUT/enhancement.csv (the paper's Table 3) and OUT/figures/. A repeated or "
        "interrupted run resumes: finished episodes are never run again. An episode that drew "
        "nothing from its seed (a deterministic planner, no sensor noise) is run for one seed "
        "and recorded for the others (--every-seed runs them all). Exit status: 0 when "
        "every episode ran, 1 when some raised (recorded with status 'error'; "
        "--retry-errors runs them again), 2 on bad input.",
    )
    p.add_argument(
        "--scenarios",
        nargs="+",
        default=None,
        metavar="SPEC",
        help="'paper' (the built-in paper-* scenarios), built-in names, scenario .yaml files "
        "or folders of them; comma-separated or several arguments (default: paper, unless "
        "--scen is given)",
    )
    maps = p.add_argument_group("MovingAI problems as scenarios")
    maps.add_argument(
        "--scen",
        nargs="+",
        default=[],
        metavar="FILE.scen",
        help="MovingAI .scen files; their map is found beside the file or in the folder above",
    )
    maps.add_argument(
        "--rows",
        type=int,
        default=None,
        metavar="N",
        help="problems per .scen file, spread evenly across its buckets (default: all)",
    )
    maps.add_argument(
        "--sample-seed",
        type=int,
        default=0,
        metavar="S",
        help="seed of the row sample within each bucket (default: 0)",
    )
    maps.add_argument("--map", metavar="FILE.map", help="the map of every --scen file")
    p.add_argument(
        "--planners",
        nargs="+",
        default=["all"],
        metavar="NAMES",
        help="'all' or planner names, comma-separated; mealpy:CLASS, niapy:CLASS and "
        "nevergrad:NAME run the swarm planner with that library's optimizer (default: all)",
    )
    p.add_argument(
        "--seeds",
        default="30",
        metavar="SEEDS",
        help="N for seeds 0..N-1, A-B for a range, or a list like 1,4,9 (default: 30)",
    )
    p.add_argument(
        "--workers", type=int, default=1, metavar="N", help="local worker processes (default: 1)"
    )
    p.add_argument(
        "--scheduler",
        metavar="ADDRESS",
        help="run on a Dask distributed cluster (e.g. tcp://host:8786; needs wolfnav[dask])",
    )
    p.add_argument(
        "--param",
        action="append",
        default=[],
        metavar="KEY=VALUE",
        help="parameter for every planner, repeatable (e.g. --param n_agents=20)",
    )
    p.add_argument("--max-steps", type=step_limit, default=None, help="override every step limit")
    p.add_argument(
        "--out", default=DEFAULT_OUT, metavar="DIR", help=f"results folder (default: {DEFAULT_OUT})"
    )
    p.add_argument(
        "--summarize-only",
        action="store_true",
        help="only rebuild the summaries and length-ratio plots from OUT/results.jsonl",
    )
    p.add_argument("--no-figures", action="store_true", help="do not draw figures")
    p.add_argument(
        "--row-figures",
        action="store_true",
        help="also draw a path and a length-ratio figure for every --scen row (by default "
        "the rows of a map share one length-ratio figure; a bar shows the figures written)",
    )
    p.add_argument(
        "--retry-errors", action="store_true", help="run episodes recorded as 'error' again"
    )
    p.add_argument(
        "--every-seed",
        action="store_true",
        help="run every seed, also of an episode that drew nothing from its seed (by default "
        "its record stands for the other seeds, marked same_as_seed: they would repeat it "
        "bit for bit)",
    )
    p.add_argument("--no-progress", action="store_true", help="no progress bar on stderr")
    p.set_defaults(handler=run)


def _summary_only(args: argparse.Namespace) -> int:
    # wolfnav.bench (with Matplotlib and SciPy's statistics) is imported only when a sweep or
    # summary is asked for: every subcommand's parser is built at start, and `wolfnav run`
    # should not pay for it.
    from wolfnav.bench import summarize

    summary = summarize(
        args.out,
        figures=not args.no_figures,
        row_figures=args.row_figures,
        progress=not args.no_progress,
    )
    episodes = sum(r["n"] for r in summary.rows)
    print(f"summarised {episodes} episodes of {args.out}/results.jsonl")
    for path in summary.files:
        print(f"  {path}")
    if summary.figures:
        print(f"  {len(summary.figures)} length-ratio plots in {summary.figures[0].parent}")
    return 0


def run(args: argparse.Namespace) -> int:
    """Execute ``wolfnav bench``; exit 0 when every episode ran, 1 when some raised (they are
    recorded with status ``error`` and the sweep went on)."""
    if args.summarize_only:
        return _summary_only(args)
    from wolfnav.bench import sweep  # see _summary_only

    if not args.scen and (args.rows is not None or args.map is not None):
        raise ParameterError("--rows and --map apply to --scen FILE.scen problems; add --scen")
    scenarios: list = list(args.scenarios or ([] if args.scen else ["paper"]))
    for scen in args.scen:
        scenarios.extend(
            scen_scenarios(scen, args.rows, sample_seed=args.sample_seed, map_path=args.map)
        )
    outcome = sweep(
        scenarios,
        args.planners,
        args.seeds,
        out=args.out,
        workers=args.workers,
        scheduler=args.scheduler,
        params=parse_params(args.param),
        max_steps=args.max_steps,
        progress=not args.no_progress,
        figures=not args.no_figures,
        retry_errors=args.retry_errors,
        every_seed=args.every_seed,
        row_figures=args.row_figures,
    )
    repeated = (
        f", {outcome.repeated} repeated from a seed that drew nothing" if outcome.repeated else ""
    )
    print(
        f"{outcome.total} episodes: {outcome.ran} run now ({outcome.errors} errors){repeated}, "
        f"{outcome.already_done} already done; {outcome.seconds:.1f} s"
    )
    print(f"  results  {outcome.out / 'results.jsonl'}")
    print(f"  summary  {outcome.out / 'summary.md'}, summary.csv, enhancement.csv")
    if outcome.figures:
        print(f"  figures  {len(outcome.figures)} in {outcome.out / 'figures'}")
    if outcome.errors:
        print(
            f"wolfnav bench: {outcome.errors} episodes raised an error; their messages are in "
            "results.jsonl (status 'error'), and --retry-errors runs them again",
            file=sys.stderr,
        )
        return 1
    return 0
