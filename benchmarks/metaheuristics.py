"""The swarm planner with 22 of mealpy's optimizers against ours, on the seven paper maps.

    python benchmarks/metaheuristics.py [--seeds 10] [--workers 2]      # run, then write
    python benchmarks/metaheuristics.py --doc-only                       # write only
    python benchmarks/metaheuristics.py --adapters      # time one optimizer per adapter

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

from _doc_sections import write_section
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
# One optimizer per adapter beside ours, for the time per control step of each adapter.
ADAPTERS = (
    "mgwo",
    "gwo",
    "pso",
    "mealpy:OriginalGWO",
    "niapy:GreyWolfOptimizer",
    "nevergrad:CMA",
    "nevergrad:PSO",
)


def adapter_times(scenario: str, steps: int, rounds: int) -> str:
    """The planning time per control step of each of :data:`ADAPTERS` over the first
    ``steps`` steps of ``scenario`` (seed 0), the planners taking turns for ``rounds``
    rounds so that the load of the shared machine hits all alike; a Markdown table."""
    import os

    import numpy as np

    from wolfnav.sim import simulate

    load = os.getloadavg()[0]

    times: dict[str, list[np.ndarray]] = {name: [] for name in ADAPTERS}
    for _ in range(rounds):
        for name in ADAPTERS:
            result = simulate(scenario, name, seed=0, max_steps=steps, oracle=False)
            times[name].append(result.plan_seconds * 1e3)
    base = float(np.median(np.concatenate(times["mgwo"])))
    lines = [
        f"First {steps} control steps of `{scenario}` (seed 0), {rounds} rounds taking "
        "turns; the planning time per step (sensing excluded), measured by "
        f"`python benchmarks/metaheuristics.py --adapters` on {os.cpu_count()} cores (load "
        f"average {load:.1f} at the start, {os.getloadavg()[0]:.1f} at the end; above 1, other "
        "jobs shared the machine and the absolute times are slower): the ratios are measured "
        "side by side.",
        "",
        "| planner | median ms per step | p99 ms per step | / mgwo's |",
        "|---|---|---|---|",
    ]
    for name, runs in times.items():
        ms = np.concatenate(runs)
        med = float(np.median(ms))
        label = f"`{name}`" if ":" in name else f"**{name}** (ours)"
        lines.append(
            f"| {label} | {med:.3f} | {float(np.percentile(ms, 99)):.3f} | {med / base:.0f}x |"
        )
    return "\n".join(lines)


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--seeds", type=int, default=10, help="seeds 0..N-1 (default: 10)")
    parser.add_argument("--workers", type=int, default=2, help="worker processes (default: 2)")
    parser.add_argument("--out", type=Path, default=OUT, help="results folder")
    parser.add_argument("--doc", type=Path, default=DOC, help="the document to write")
    parser.add_argument("--doc-only", action="store_true", help="only write the document")
    parser.add_argument("--no-doc", action="store_true", help="only run the sweep")
    parser.add_argument(
        "--adapters",
        action="store_true",
        help="only time one optimizer of each adapter against ours (its own section)",
    )
    args = parser.parse_args(argv)
    if args.adapters:
        text = adapter_times("paper-dynamic-obstacles", steps=100, rounds=2)
        print(text)
        write_section(args.doc, "adapters", text, "Bring your own optimizer")
        return 0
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
