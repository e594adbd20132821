"""The swarm planner with 22 of mealpy's optimizers against ours, on the seven paper maps.

    python benchmarks/metaheuristics.py [--seeds 10] [--workers 2]      # run, then write
    python benchmarks/metaheuristics.py --doc-only                       # write only

Runs ``wolfnav bench`` (its library API) over ``--scenarios paper`` x the planners below x
the seeds into ``results/metaheuristics/`` (resumable: a repeated run does only the
episodes not yet recorded, seed by seed, so an interrupted sweep holds whole seeds for
every planner first), then writes ``docs/metaheuristics.md`` from the records alone
(:mod:`_metaheuristics_doc`). Every optimizer gets the budget of ours per control step
(10 agents x 10 iterations = 110 evaluations) and the planner's warm start.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

from _metaheuristics_doc import write_doc

from wolfnav.bench import sweep
from wolfnav.bench.config import resolve_scenarios

ROOT = Path(__file__).resolve().parents[1]
OUT = ROOT / "results" / "metaheuristics"
DOC = ROOT / "docs" / "metaheuristics.md"

NATIVE = ("mgwo", "gwo", "mgwo-a", "mgwo-w", "pso", "apso", "wdo")
# The classics, then recent popular ones (mealpy 3 class names). FA is left out: one of its
# epochs compares every pair of fireflies (about n^2 = 100 evaluations at 10 agents), so
# within 110 evaluations it never finishes its first epoch. The GA is BaseGA: mealpy
# 3.0.3's OriginalGA has no evolve step (it evaluates its initial pack and stops).
MEALPY = (
    "BaseGA",
    "OriginalDE",
    "OriginalPSO",
    "OriginalGWO",
    "OriginalWOA",
    "OriginalABC",
    "OriginalACOR",
    "CMA_ES",
    "OriginalSA",
    "OriginalTLO",
    "OriginalHS",
    "OriginalCSA",
    "OriginalBA",
    "OriginalHHO",
    "OriginalSMA",
    "OriginalAOA",
    "OriginalGJO",
    "OriginalMPA",
    "OriginalSSA",
    "OriginalEO",
    "OriginalAVOA",
    "OriginalGTO",
)
PLANNERS = NATIVE + tuple(f"mealpy:{name}" for name in MEALPY)


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--seeds", type=int, default=10, help="seeds 0..N-1 (default: 10)")
    parser.add_argument("--workers", type=int, default=2, help="worker processes (default: 2)")
    parser.add_argument("--out", type=Path, default=OUT, help="results folder")
    parser.add_argument("--doc", type=Path, default=DOC, help="the document to write")
    parser.add_argument("--doc-only", action="store_true", help="only write the document")
    parser.add_argument("--no-doc", action="store_true", help="only run the sweep")
    args = parser.parse_args(argv)
    if not args.doc_only:
        outcome = sweep(
            "paper",
            list(PLANNERS),
            args.seeds,
            out=args.out,
            workers=args.workers,
            figures=False,
        )
        print(
            f"{outcome.total} episodes: {outcome.ran} run now ({outcome.errors} errors), "
            f"{outcome.already_done} already done; {outcome.seconds:.0f} s",
            flush=True,
        )
    if not args.no_doc:
        write_doc(
            args.doc,
            args.out,
            scenarios=[s.name for s in resolve_scenarios("paper")],
            planners=PLANNERS,
            seeds=args.seeds,
            reference="mgwo",
        )
        print(f"wrote {args.doc}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
