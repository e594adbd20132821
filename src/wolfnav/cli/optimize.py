"""``wolfnav optimize``: the optimizers alone, on the benchmark functions F1–F13.

Example::

    wolfnav optimize --algorithms gwo,mgwo,apso --function rastrigin --dim 30 \\
        --agents 30 --iterations 500 --seeds 10 --shifted --plot convergence.png

Seed ``s`` gives every algorithm the generator ``numpy.random.default_rng(s)``, so all of
them start from the same initial pack at that seed. Prints a table of the final costs
(best, mean, std, median, worst over the seeds) and the mean wall time per run, or one
JSON object with ``--json``.

``--suite bbob`` runs them on COCO's 24 noiseless BBOB functions instead
(:mod:`wolfnav.cli.bbob`).
"""

from __future__ import annotations

import argparse
import json
import math
import sys
import time
from typing import Any

import numpy as np

from wolfnav.cli import bbob
from wolfnav.errors import ParameterError
from wolfnav.optim import PATTERN, available, make
from wolfnav.optim.functions import BenchmarkFunction, get_function
from wolfnav.viz._common import output_path

__all__ = ["add_parser", "run", "run_benchmark"]

DEFAULT_ALGORITHMS = ",".join(available())
# The built-in functions' options (not used with --suite bbob).
FUNCTION_DEFAULTS: dict[str, Any] = {
    "function": "rastrigin",
    "dim": 30,
    "iterations": 500,
    "seeds": 10,
}


def add_parser(subparsers: argparse._SubParsersAction) -> argparse.ArgumentParser:
    """Register the ``optimize`` subcommand."""
    p = subparsers.add_parser(
        "optimize",
        help="run the optimizers on benchmark functions (F1-F13 of the GWO paper)",
        description="Run population optimizers on a benchmark function over several seeds "
        "and report the final costs. Every algorithm gets the same initial pack at a seed.",
    )
    p.add_argument(
        "--algorithms",
        "--optimizers",
        default=DEFAULT_ALGORITHMS,
        help=f"comma-separated optimizer names, or {PATTERN} (default: all: {DEFAULT_ALGORITHMS})",
    )
    p.add_argument(
        "--function", help=f"benchmark name or F1..F13 (default: {FUNCTION_DEFAULTS['function']})"
    )
    p.add_argument("--dim", type=int, help=f"dimension (default: {FUNCTION_DEFAULTS['dim']})")
    p.add_argument("--agents", type=int, default=30, help="population size (default: 30)")
    p.add_argument(
        "--iterations", type=int, help=f"iterations (default: {FUNCTION_DEFAULTS['iterations']})"
    )
    p.add_argument(
        "--seeds", type=int, help=f"runs, seeds 0..N-1 (default: {FUNCTION_DEFAULTS['seeds']})"
    )
    p.add_argument(
        "--shifted", action="store_true", help="move the optimum away from the box centre"
    )
    p.add_argument("--shift-seed", type=int, default=0, help="seed of the shift (default: 0)")
    p.add_argument("--plot", metavar="PNG", help="write mean convergence curves to this file")
    p.add_argument("--json", action="store_true", help="print one JSON object")
    bbob.add_arguments(p)
    p.set_defaults(handler=run)
    return p


def _positive(name: str, value: int, minimum: int = 1) -> int:
    if value < minimum:
        raise ParameterError(f"--{name} must be >= {minimum}, got {value}")
    return value


def _key(text: str) -> str:
    """A native name in lower case; a ``library:CLASS`` name keeps its class's case."""
    library, colon, algorithm = text.strip().partition(":")
    return f"{library.lower()}:{algorithm}" if colon else text.strip().lower()


def _algorithms(spec: str) -> list[str]:
    names = [_key(s) for s in spec.split(",") if s.strip()]
    if not names:
        raise ParameterError(f"--algorithms is empty; pass some of {', '.join(available())}")
    for name in names:
        make(name)  # raises ParameterError with the valid names and a suggestion
    return list(dict.fromkeys(names))


def run_benchmark(
    algorithms: list[str],
    function: str,
    dim: int,
    agents: int,
    iterations: int,
    seeds: int,
    shifted: bool = False,
    shift_seed: int = 0,
    progress: bool = False,
) -> dict[str, Any]:
    """Run every algorithm on every seed; returns finals ``(seeds,)``, histories, times."""
    fn = get_function(function, dim, shifted=shifted, shift_seed=shift_seed, noise_rng=_noise(0))
    opts = {name: make(name) for name in algorithms}
    finals = {name: np.empty(seeds) for name in algorithms}
    hists = {name: np.empty((seeds, iterations)) for name in algorithms}
    times = {name: np.empty(seeds) for name in algorithms}
    bar = _progress(seeds * len(algorithms), progress)
    try:
        for s in range(seeds):
            for name, opt in opts.items():
                f: BenchmarkFunction = fn
                if fn.noise_rng is not None:
                    f = get_function(function, dim, shifted, shift_seed, noise_rng=_noise(s))
                t0 = time.perf_counter()
                res = opt.minimize(
                    f,
                    fn.lower,
                    fn.upper,
                    n_agents=agents,
                    n_iter=iterations,
                    rng=np.random.default_rng(s),
                )
                times[name][s] = time.perf_counter() - t0
                finals[name][s] = res.fun
                hists[name][s] = res.history
                if bar is not None:
                    bar.update(1)
    finally:
        if bar is not None:
            bar.close()
    return {"function": fn, "finals": finals, "histories": hists, "times": times}


def _noise(seed: int) -> np.random.Generator:
    return np.random.default_rng([seed, 7])


def _progress(total: int, enabled: bool) -> Any:
    if not enabled or not sys.stderr.isatty():
        return None
    from tqdm import tqdm

    return tqdm(total=total, desc="runs", unit="run", file=sys.stderr, leave=False)


def _num(x: float) -> float | None:
    return float(x) if math.isfinite(x) else None


def _summary(values: np.ndarray, seconds: np.ndarray) -> dict[str, Any]:
    return {
        "best": _num(values.min()),
        "mean": _num(values.mean()),
        "std": _num(values.std(ddof=1)) if values.size > 1 else 0.0,
        "median": _num(float(np.median(values))),
        "worst": _num(values.max()),
        "time_ms_mean": float(seconds.mean() * 1e3),
        "finals": [_num(v) for v in values],
    }


def _fmt(x: float | None) -> str:
    return "nan" if x is None else f"{x:.4g}"


def run(args: argparse.Namespace) -> int:
    """Handler of ``wolfnav optimize``; returns the exit status."""
    algorithms = _algorithms(args.algorithms)
    if args.suite is not None:
        return bbob.run(args, algorithms)
    bbob.refuse_suite_options(args)
    for key, value in FUNCTION_DEFAULTS.items():
        if getattr(args, key) is None:
            setattr(args, key, value)
    dim = _positive("dim", args.dim, 2)
    agents = _positive("agents", args.agents, 1)
    iterations = _positive("iterations", args.iterations, 1)
    seeds = _positive("seeds", args.seeds, 1)
    if args.plot:
        output_path(args.plot, {".png", ".svg", ".pdf"})
    for name in algorithms:
        need = make(name).min_agents
        if agents < need:
            raise ParameterError(f"--agents must be >= {need} for {name}, got {agents}")
    out = run_benchmark(
        algorithms,
        args.function,
        dim,
        agents,
        iterations,
        seeds,
        shifted=args.shifted,
        shift_seed=args.shift_seed,
        progress=not args.json,
    )
    fn: BenchmarkFunction = out["function"]
    summary = {name: _summary(out["finals"][name], out["times"][name]) for name in algorithms}
    if args.plot:
        _plot(args.plot, fn, out["histories"], iterations)
    if args.json:
        doc = {
            "function": fn.name,
            "key": fn.key,
            "shifted": fn.shift is not None,
            "dim": dim,
            "agents": agents,
            "iterations": iterations,
            "seeds": seeds,
            "optimum": fn.optimum,
            "results": summary,
        }
        if args.plot:
            doc["plot"] = args.plot
        print(json.dumps(doc))
        return 0
    opt = "unknown" if fn.optimum is None else f"{fn.optimum:.6g}"
    print(
        f"{fn.label}, d={dim}, {agents} agents x {iterations} iterations, {seeds} seeds "
        f"(known optimum {opt})"
    )
    header = f"{'algorithm':<10} {'best':>11} {'mean':>11} {'std':>11} {'median':>11} {'ms/run':>9}"
    print(header)
    print("-" * len(header))
    for name in algorithms:
        s = summary[name]
        print(
            f"{name:<10} {_fmt(s['best']):>11} {_fmt(s['mean']):>11} {_fmt(s['std']):>11} "
            f"{_fmt(s['median']):>11} {s['time_ms_mean']:>9.2f}"
        )
    if args.plot:
        print(f"convergence plot written to {args.plot}")
    return 0


def _plot(path: str, fn: BenchmarkFunction, hists: dict[str, np.ndarray], T: int) -> None:
    """Mean best-so-far cost per iteration, log y (the gap to the optimum when it is known)."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(7, 4.5))
    it = np.arange(1, T + 1)
    gap = fn.optimum is not None
    all_pos = True
    for name, H in hists.items():
        y = H.mean(axis=0) - (fn.optimum or 0.0) if gap else H.mean(axis=0)
        if gap:
            y = np.maximum(y, 1e-300)
        all_pos &= bool((y > 0).all())
        ax.plot(it, y, label=name)
    if all_pos:
        ax.set_yscale("log")
    ax.set_xlabel("iteration")
    ax.set_ylabel("mean best cost − optimum" if gap else "mean best cost")
    ax.set_title(f"{fn.label}, d={fn.dim}")
    ax.grid(True, which="both", alpha=0.3)
    ax.legend()
    fig.tight_layout()
    try:
        fig.savefig(path, dpi=120)
    except OSError as exc:
        raise ParameterError(f"cannot write the plot to {path!r}: {exc}") from None
    finally:
        plt.close(fig)
