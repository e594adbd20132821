"""``wolfnav optimize --suite bbob``: the optimizers on COCO's 24 noiseless BBOB functions.

Example (the ablation of ``docs/optimizers.md``)::

    wolfnav optimize --suite bbob --optimizers gwo,mgwo-a,mgwo-w,mgwo \\
        --dims 2,5,10,20 --instances 1-15 --budget 1000 --agents 30 \\
        --out results/bbob --postprocess

writes ``OUT/data/NAME`` (one COCO result folder per optimizer, for ``cocopp``),
``OUT/summary.md`` and ``OUT/summary.json`` (the fraction of (function, instance, target)
triples solved within the budget), and with ``--postprocess`` cocopp's ECDFs in
``OUT/ppdata`` with the summary ones copied to ``OUT/ecdf``. The experiment itself (budget
rule, restarts, seeds) is described in :mod:`wolfnav.bench.coco`.
"""

from __future__ import annotations

import argparse
import json
import sys
import time
from pathlib import Path

from wolfnav.bench import coco
from wolfnav.errors import ParameterError

__all__ = ["add_arguments", "refuse_suite_options", "run"]

DEFAULTS = {
    "dims": "2,5,10,20",
    "functions": f"1-{coco.N_FUNCTIONS}",
    "instances": f"1-{coco.N_INSTANCES}",
    "budget": 1000,
    "runs": 1,
    "seed": 0,
}
# Options of the built-in functions that mean nothing on the suite.
FUNCTION_ONLY = ("function", "dim", "iterations", "seeds", "plot")


def add_arguments(p: argparse.ArgumentParser) -> None:
    """The ``--suite`` options of ``wolfnav optimize``."""
    g = p.add_argument_group("COCO/BBOB suite (needs the coco extra: pip install 'wolfnav[coco]')")
    g.add_argument(
        "--suite", choices=["bbob"], help="run on COCO's 24 noiseless BBOB functions instead"
    )
    g.add_argument("--dims", help=f"dimensions, of 2,3,5,10,20,40 (default: {DEFAULTS['dims']})")
    g.add_argument("--functions", help=f"function numbers (default: {DEFAULTS['functions']})")
    g.add_argument("--instances", help=f"instance numbers (default: {DEFAULTS['instances']})")
    g.add_argument(
        "--budget",
        type=int,
        help=f"evaluations per dimension of a problem (default: {DEFAULTS['budget']})",
    )
    g.add_argument(
        "--runs",
        type=int,
        help="independent runs sharing a problem's budget, until the final target is hit "
        f"(default: {DEFAULTS['runs']})",
    )
    g.add_argument(
        "--seed", type=int, help=f"base of the per-problem seeds (default: {DEFAULTS['seed']})"
    )
    g.add_argument("--out", metavar="DIR", help="output folder (required with --suite)")
    g.add_argument(
        "--postprocess", action="store_true", help="run cocopp on the data: ECDFs in DIR"
    )


def refuse_suite_options(args: argparse.Namespace) -> None:
    """Without ``--suite``, a suite option is a mistake: say so in one line."""
    given = [k for k in (*DEFAULTS, "out") if getattr(args, k) is not None]
    if args.postprocess:
        given.append("postprocess")
    if given:
        raise ParameterError(f"--{given[0]} needs --suite bbob")


def _experiment(args: argparse.Namespace, optimizers: list[str]) -> coco.Experiment:
    """The experiment the arguments ask for (validated)."""
    given = [k for k in FUNCTION_ONLY if getattr(args, k) is not None]
    if args.shifted or args.json:
        given.append("shifted" if args.shifted else "json")
    if given:
        raise ParameterError(f"--{given[0]} is an option of the built-in functions, not --suite")
    if not args.out:
        raise ParameterError("--suite bbob needs --out DIR (where the COCO data go)")
    value = {k: DEFAULTS[k] if getattr(args, k) is None else getattr(args, k) for k in DEFAULTS}
    dims = coco.parse_indices(value["dims"], "--dims", 2, 40)
    bad = [d for d in dims if d not in coco.DIMENSIONS]
    if bad:
        raise ParameterError(
            f"--dims: bbob has dimensions {','.join(map(str, coco.DIMENSIONS))}, got {bad[0]}"
        )
    return coco.Experiment(
        optimizers=tuple(optimizers),
        functions=coco.parse_indices(value["functions"], "--functions", 1, coco.N_FUNCTIONS),
        dims=dims,
        instances=coco.parse_indices(value["instances"], "--instances", 1, coco.N_INSTANCES),
        budget=value["budget"],
        agents=args.agents,
        out=Path(args.out),
        runs=value["runs"],
        seed=value["seed"],
    )


def run(args: argparse.Namespace, optimizers: list[str]) -> int:
    """Run the experiment, write the summary (and the ECDFs); returns the exit status."""
    exp = _experiment(args, optimizers)
    t0, c0 = time.perf_counter(), time.process_time()
    folders = coco.run_experiment(exp, progress=sys.stderr.isatty())
    seconds, cpu = time.perf_counter() - t0, time.process_time() - c0
    hits = {name: coco.run_hits(exp, name) for name in exp.optimizers}
    fractions = coco.solved_fractions(hits, exp)
    paired = coco.paired_comparison(hits, exp)
    table = coco.summary_table(exp, fractions, paired)
    doc = {
        "suite": "bbob",
        "optimizers": list(exp.optimizers),
        "functions": list(exp.functions),
        "dims": list(exp.dims),
        "instances": list(exp.instances),
        "budget_per_dim": exp.budget,
        "agents": exp.agents,
        "runs": exp.runs,
        "seed": exp.seed,
        "iterations": {d: exp.iterations(d) for d in exp.dims},
        "seconds": round(seconds, 1),
        "cpu_seconds": round(cpu, 1),
        "solved_fraction": fractions,
        "paired": paired,
    }
    (exp.out / "summary.json").write_text(json.dumps(doc, indent=1) + "\n")
    (exp.out / "summary.md").write_text(table)
    print(
        f"{len(exp.optimizers)} optimizers x {exp.problems()} problems in {seconds:.0f} s "
        f"({cpu:.0f} s of CPU); COCO data in {exp.out / 'data'}"
    )
    print(table, end="")
    if args.postprocess:
        t0 = time.perf_counter()
        written = coco.postprocess(exp, list(folders.values()))
        print(
            f"cocopp: {len(written)} ECDF figures in {exp.out / 'ecdf'} "
            f"({time.perf_counter() - t0:.0f} s; all of its output in {exp.out / 'ppdata'})"
        )
    sys.stdout.flush()
    return 0
