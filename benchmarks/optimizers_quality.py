"""Solution quality of the seven optimizers: the ablation the paper skips.

F1 (sphere), F5 (Rosenbrock), F9 (Rastrigin), F10 (Ackley), each plain and shifted,
30-D, 30 agents x 500 iterations, 30 seeds. Seed s gives every algorithm
``numpy.random.default_rng(s)``, hence the same initial pack, so the comparison with
``gwo`` is paired: Wilcoxon signed-rank test over the 30 seeds.

Writes its section of docs/optimizers.md (between the ``quality`` markers, leaving the
speed section alone) and prints the same table.

    .venv/bin/python benchmarks/optimizers_quality.py [--seeds 30] [--iterations 500]
"""

from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path

import numpy as np
from _doc_sections import write_section
from scipy.stats import wilcoxon

from wolfnav.optim import available, make
from wolfnav.optim.functions import get_function

DOC = Path(__file__).resolve().parents[1] / "docs" / "optimizers.md"
FUNCS = ("F1", "F5", "F9", "F10")
# GWO means reported by Mirjalili et al. (2014), Table 5 (30-D, 30 agents, 500 iterations,
# 30 runs); second-hand values as given in the project brief.
PAPER_GWO = {"F1": 6.59e-28, "F5": 26.81, "F9": 0.3105, "F10": 1.06e-13}
ALPHA = 0.05


def paired_p(a: np.ndarray, b: np.ndarray) -> float:
    """Two-sided Wilcoxon signed-rank p-value; 1.0 when every pair is equal."""
    if np.array_equal(a, b):
        return 1.0
    return float(wilcoxon(a, b).pvalue)


def run(dim: int, agents: int, iters: int, seeds: int) -> dict:
    algs = available()
    opts = {a: make(a) for a in algs}
    problems = [(k, s) for k in FUNCS for s in (False, True)]
    res: dict = {}
    total = len(problems) * len(algs) * seeds
    done = 0
    t_start = time.perf_counter()
    for key, shifted in problems:
        fn = get_function(key, dim, shifted=shifted)
        for a in algs:
            finals = np.empty(seeds)
            t0 = time.perf_counter()
            for s in range(seeds):
                r = opts[a].minimize(
                    fn, fn.lower, fn.upper, n_agents=agents, n_iter=iters,
                    rng=np.random.default_rng(s),
                )  # fmt: skip
                finals[s] = r.fun
                done += 1
            res[(key, shifted, a)] = (finals, (time.perf_counter() - t0) / seeds)
            el = time.perf_counter() - t_start
            print(
                f"[{done}/{total}] {fn.label} {a}: mean {finals.mean():.3e} ({el:.0f} s)",
                file=sys.stderr,
            )
    return res


def fmt(x: float) -> str:
    if x == 0:
        return "0"
    return f"{x:.3g}" if 1e-3 <= abs(x) < 1e4 else f"{x:.2e}"


def classify(finals: np.ndarray, ref: np.ndarray) -> tuple[str, float]:
    """'better' / 'worse' / 'same' than gwo (paired, p < ALPHA), by the median difference."""
    p = paired_p(finals, ref)
    if p >= ALPHA:
        return "same", p
    return ("better" if np.median(finals - ref) < 0 else "worse"), p


WHAT = {
    "mgwo-a": "the cosine control parameter alone (eq 15)",
    "mgwo-w": "the variable weights alone (eqs 16-22)",
    "mgwo": "both together, the paper's method",
}


def _ranks(res: dict, algs: tuple[str, ...], shifted: bool) -> dict[str, float]:
    """Mean rank (1 = lowest mean final cost) over the four functions."""
    ranks: dict[str, list[int]] = {a: [] for a in algs}
    for key in FUNCS:
        order = sorted(algs, key=lambda a: res[(key, shifted, a)][0].mean())
        for i, a in enumerate(order):
            ranks[a].append(i + 1)
    return {a: float(np.mean(v)) for a, v in ranks.items()}


def verdict(res: dict, algs: tuple[str, ...]) -> str:
    """Plain-language findings generated from the numbers (nothing here is typed in)."""
    names = {False: "plain", True: "shifted"}
    lines = []
    n_better_total = 0
    worst_hit = {}
    for a in ("mgwo-a", "mgwo-w", "mgwo"):
        groups: dict[str, list[str]] = {"better": [], "worse": [], "same": []}
        for key in FUNCS:
            for sh in (False, True):
                mine, ref = res[(key, sh, a)][0], res[(key, sh, "gwo")][0]
                c, _ = classify(mine, ref)
                detail = (
                    ""
                    if c == "same"
                    else f": median {fmt(float(np.median(mine)))} vs "
                    f"{fmt(float(np.median(ref)))}, mean {fmt(mine.mean())} vs {fmt(ref.mean())}"
                )
                groups[c].append(f"{key} {names[sh]}{detail}")
        n_better_total += len(groups["better"])
        worst_hit[a] = len(groups["worse"])
        better = "; ".join(groups["better"]) or "none"
        worse = "; ".join(groups["worse"]) or "none"
        lines.append(
            f"- **{a}** ({WHAT[a]}) vs gwo: significantly better on "
            f"{len(groups['better'])} of 8 problems ({better}), significantly worse on "
            f"{len(groups['worse'])} ({worse}), no significant difference on "
            f"{len(groups['same'])}."
        )
    if n_better_total == 0:
        lines.append(
            "- **Neither modification helps here.** No variant beats classic gwo on any of "
            f"the 8 problems; the paper's method (mgwo) is significantly worse on "
            f"{worst_hit['mgwo']} of 8 and never better."
        )
    plain = _ranks(res, algs, False)
    shifted = _ranks(res, algs, True)
    best_plain = min(algs, key=lambda a: plain[a])
    best_shift = min(algs, key=lambda a: shifted[a])
    flatter = shifted["gwo"] >= plain["gwo"] + 1.0
    head = "**Origin-centred functions flatter GWO.** " if flatter else ""
    lines.append(
        f"- {head}Mean rank of 7 (1 = best) on the plain "
        "functions → on the shifted ones: "
        + ", ".join(f"{a} {plain[a]:.1f} → {shifted[a]:.1f}" for a in algs)
        + f". Best on plain: {best_plain}; best on shifted: {best_shift}."
    )
    gwo_shift = {k: res[(k, True, "gwo")][0].mean() for k in FUNCS}
    lines.append(
        "- With the optimum moved off the centre, gwo's mean final cost becomes "
        + ", ".join(f"{k} {fmt(gwo_shift[k])}" for k in FUNCS)
        + " (known optimum 0 everywhere): all four GWO variants then stall far from the "
        "optimum, and the modifications do not change that."
        if all(
            res[(k, True, a)][0].mean() > 1.0
            for k in FUNCS
            for a in ("gwo", "mgwo-a", "mgwo-w", "mgwo")
        )
        else "- gwo's mean on the shifted functions: "
        + ", ".join(f"{k} {fmt(gwo_shift[k])}" for k in FUNCS)
        + "."
    )
    cmp = []
    for k in FUNCS:
        ours = res[(k, False, "gwo")][0].mean()
        ratio = ours / PAPER_GWO[k]
        note = "" if 0.1 <= ratio <= 10 else (" (ours better)" if ratio < 1 else " (ours worse)")
        cmp.append(f"{k} {fmt(ours)} vs {fmt(PAPER_GWO[k])}{note}")
    lines.append(
        "- Our gwo against the GWO paper's reported means (plain functions): "
        + "; ".join(cmp)
        + ". Within a factor of 10 unless marked."
    )
    return "\n".join(lines)


def table(res: dict, algs: tuple[str, ...], seeds: int) -> str:
    out = []
    for key in FUNCS:
        for sh in (False, True):
            fn = get_function(key, 2, shifted=sh)
            title = f"{fn.key} {fn.name}" + (" — shifted" if sh else "")
            paper = f"; GWO paper mean: {fmt(PAPER_GWO[key])}" if not sh else ""
            out.append(f"#### {title}{paper}\n")
            out.append("| algorithm | mean | std | median | best | p vs gwo | vs gwo | s/run |")
            out.append("|---|---|---|---|---|---|---|---|")
            ref = res[(key, sh, "gwo")][0]
            for a in algs:
                finals, secs = res[(key, sh, a)]
                if a == "gwo":
                    p_s, c = "—", "—"
                else:
                    c, p = classify(finals, ref)
                    p_s = f"{p:.2g}"
                out.append(
                    f"| {a} | {fmt(finals.mean())} | {fmt(finals.std(ddof=1))} | "
                    f"{fmt(float(np.median(finals)))} | {fmt(finals.min())} | {p_s} | {c} | "
                    f"{secs:.3f} |"
                )
            out.append("")
    return "\n".join(out)


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--dim", type=int, default=30)
    ap.add_argument("--agents", type=int, default=30)
    ap.add_argument("--iterations", type=int, default=500)
    ap.add_argument("--seeds", type=int, default=30)
    ap.add_argument("--no-write", action="store_true", help="print only")
    args = ap.parse_args()
    t0 = time.perf_counter()
    res = run(args.dim, args.agents, args.iterations, args.seeds)
    algs = available()
    text = (
        f"Measured by `benchmarks/optimizers_quality.py`: d = {args.dim}, {args.agents} agents "
        f"x {args.iterations} iterations, {args.seeds} seeds (seed s = "
        f"`default_rng(s)` for every algorithm, so the packs start equal and the test vs "
        f'gwo is paired). Final best cost per run; "vs gwo" is the two-sided Wilcoxon '
        f"signed-rank test at p < {ALPHA} (direction from the median paired difference). "
        f"Whole run: {time.perf_counter() - t0:.0f} s.\n\n"
        "Generated summary:\n\n" + verdict(res, algs) + "\n\n" + table(res, algs, args.seeds)
    )
    print(text)
    if not args.no_write:
        write_section(DOC, "quality", text, "Optimizers")
        print(f"\nwrote the quality section of {DOC}", file=sys.stderr)
    return 0


if __name__ == "__main__":
    sys.exit(main())
