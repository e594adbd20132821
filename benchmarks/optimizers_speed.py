"""Speed of our optimizers against mealpy's OriginalGWO and niapy's GreyWolfOptimizer.

Measured in one run, blocks of solves interleaved round by round so that machine load
drifts hit every library alike:

(a) the planner's case: 1-D, 10 agents x 10 iterations, f(x) = (x - 1.3)^2 on [-5, 5],
    median time per solve (at least 200 solves each), including the 110 evaluations;
(b) 30-D sphere and Rastrigin, 30 agents x 500 iterations, median of a few solves.

mealpy and niapy run through wolfnav's adapters (``optim.make("mealpy:OriginalGWO")``,
``"niapy:GreyWolfOptimizer"``: docs/metaheuristics.md), as the planner calls them: ours
make one vectorised call of the cost per population, the adapters one call per agent
(that is those libraries' interface) with the adapter's evaluation counting. Logging is
off. Every optimizer runs the same number of evaluations: n x (T + 1).

Writes its section of docs/optimizers.md (between the ``speed`` markers, leaving the
quality section alone) and prints the same table.

    .venv/bin/python benchmarks/optimizers_speed.py [--solves 400] [--big-reps 5]
"""

from __future__ import annotations

import argparse
import os
import platform
import sys
import time
from collections.abc import Callable
from pathlib import Path

import numpy as np
from _doc_sections import write_section

from wolfnav.optim import available, make

DOC = Path(__file__).resolve().parents[1] / "docs" / "optimizers.md"
MEALPY = "mealpy:OriginalGWO"
NIAPY = "niapy:GreyWolfOptimizer"
NEVERGRAD = "nevergrad:CMA"  # asked in batches of the pack: 11 vectorised calls


def solver(name: str, f, lo, hi, n: int, T: int, x0=None) -> Callable[[int], float]:
    """One seeded solve of ``f`` by the optimizer ``name`` (ours or an adapter's)."""
    opt = make(name)

    def solve(seed: int) -> float:
        return opt.minimize(
            f, lo, hi, n_agents=n, n_iter=T, rng=np.random.default_rng(seed), x0=x0
        ).fun

    return solve


def measure(solvers: dict[str, Callable[[int], float]], counts: dict[str, int], rounds: int):
    """Median seconds per solve for each solver; blocks interleaved over ``rounds``."""
    times: dict[str, list[float]] = {k: [] for k in solvers}
    for s in solvers.values():  # warm-up (imports, caches)
        s(10_000)
    seed = 0
    for _ in range(rounds):
        for k, s in solvers.items():
            for _ in range(max(1, counts[k] // rounds)):
                seed += 1
                t0 = time.perf_counter()
                s(seed)
                times[k].append(time.perf_counter() - t0)
    return {k: (float(np.median(v)), len(v)) for k, v in times.items()}


def tiny_case(solves: int) -> tuple[dict, float]:
    n, T = 10, 10
    fvec = lambda X: (X[:, 0] - 1.3) ** 2  # noqa: E731
    lo, hi = [-5.0], [5.0]
    solvers: dict[str, Callable[[int], float]] = {}
    for name in available():
        solvers[f"wolfnav {name}"] = solver(name, fvec, -5.0, 5.0, n, T)
    solvers["wolfnav mgwo (array bounds + x0, as the planner calls it)"] = solver(
        "mgwo", fvec, np.array(lo), np.array(hi), n, T, x0=np.array([1.0])
    )
    for name in (MEALPY, NIAPY, NEVERGRAD):
        solvers[name] = solver(name, fvec, np.array(lo), np.array(hi), n, T)
    counts = {k: (solves if k.startswith("wolfnav") else max(200, solves // 2)) for k in solvers}
    counts["wolfnav gwo"] = counts["wolfnav mgwo"] = 5 * solves
    fcall = np.zeros((n, 1))
    t0 = time.perf_counter()
    for _ in range(2000):
        fvec(fcall)
    f_us = (time.perf_counter() - t0) / 2000 * 1e6
    return measure(solvers, counts, rounds=10), f_us


def big_case(reps: int) -> dict:
    n, T, d = 30, 500, 30
    out = {}
    funcs = {
        "sphere": (lambda X: (X * X).sum(axis=1), 100.0),
        "rastrigin": (
            lambda X: (X * X - 10 * np.cos(2 * np.pi * X)).sum(axis=1) + 10 * X.shape[1],
            5.12,
        ),
    }
    for fname, (fvec, b) in funcs.items():
        lo, hi = [-b] * d, [b] * d
        solvers = {
            "wolfnav gwo": solver("gwo", fvec, np.array(lo), np.array(hi), n, T),
            "wolfnav mgwo": solver("mgwo", fvec, np.array(lo), np.array(hi), n, T),
            MEALPY: solver(MEALPY, fvec, np.array(lo), np.array(hi), n, T),
            NIAPY: solver(NIAPY, fvec, np.array(lo), np.array(hi), n, T),
        }
        counts = {k: reps for k in solvers}
        for k, v in measure(solvers, counts, rounds=reps).items():
            out[(fname, k)] = v
    return out


def fmt_t(s: float) -> str:
    return f"{s * 1e6:.0f} µs" if s < 1e-2 else f"{s * 1e3:.1f} ms"


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--solves", type=int, default=400, help="1-D solves per optimizer")
    ap.add_argument("--big-reps", type=int, default=5, help="30-D solves per library")
    ap.add_argument("--no-write", action="store_true", help="print only")
    args = ap.parse_args()
    import mealpy
    import niapy

    tiny, f_us = tiny_case(args.solves)
    ref_m = tiny[MEALPY][0]
    ref_n = tiny[NIAPY][0]
    lines = [
        f"Measured by `benchmarks/optimizers_speed.py` on {platform.processor() or 'this CPU'} "
        f"({os.cpu_count()} cores, shared), Python {platform.python_version()}, numpy "
        f"{np.__version__}, mealpy {mealpy.__version__}, niapy {niapy.__version__}"
        f"{', OPENBLAS_CORETYPE=' + os.environ['OPENBLAS_CORETYPE'] if 'OPENBLAS_CORETYPE' in os.environ else ''}. "  # noqa: E501
        "Medians per solve; the libraries' blocks are interleaved in one run. The machine "
        "is shared, so absolute times drift by up to ~2x between runs; the ratios are "
        "measured side by side.",
        "",
        f"**(a) 1-D, 10 agents × 10 iterations, f(x) = (x − 1.3)², [−5, 5]** (110 evaluations; "
        f"one vectorised call of f alone costs {f_us:.1f} µs here, so 11 of them "
        f"{11 * f_us:.0f} µs of ours).",
        "",
        "| optimizer | median per solve | solves | mealpy / this | niapy / this |",
        "|---|---|---|---|---|",
    ]
    for k, (t, cnt) in tiny.items():
        lines.append(f"| {k} | {fmt_t(t)} | {cnt} | {ref_m / t:.1f}× | {ref_n / t:.1f}× |")
    big = big_case(args.big_reps)
    lines += [
        "",
        "**(b) 30-D, 30 agents × 500 iterations** (15 030 evaluations).",
        "",
        "| function | optimizer | median per solve | solves | mealpy / this | niapy / this |",
        "|---|---|---|---|---|---|",
    ]
    for fname in ("sphere", "rastrigin"):
        m = big[(fname, MEALPY)][0]
        nn = big[(fname, NIAPY)][0]
        for (fn2, k), (t, cnt) in big.items():
            if fn2 == fname:
                lines.append(
                    f"| {fname} | {k} | {fmt_t(t)} | {cnt} | {m / t:.1f}× | {nn / t:.1f}× |"
                )
    g = tiny["wolfnav gwo"][0]
    mg = tiny["wolfnav mgwo"][0]
    lines += [
        "",
        f"Headline: 1-D 10 × 10, gwo {fmt_t(g)} = {ref_m / g:.0f}× faster than mealpy, "
        f"mgwo {fmt_t(mg)} = {ref_m / mg:.0f}×; 30-D 30 × 500 Rastrigin gwo "
        f"{big[('rastrigin', MEALPY)][0] / big[('rastrigin', 'wolfnav gwo')][0]:.0f}×, "
        f"sphere {big[('sphere', MEALPY)][0] / big[('sphere', 'wolfnav gwo')][0]:.0f}×.",
    ]
    text = "\n".join(lines)
    print(text)
    if not args.no_write:
        write_section(DOC, "speed", text, "Optimizers")
        print(f"\nwrote the speed section of {DOC}", file=sys.stderr)
    return 0


if __name__ == "__main__":
    sys.exit(main())
