"""COCO/BBOB experiments: wolfnav's optimizers on the 24 noiseless ``bbob`` functions.

The problems, the counting of evaluations and the data files are coco-experiment's
(``cocoex``): each optimizer writes through a ``bbob`` observer into its own result folder
``OUT/data/NAME`` (algorithm name = the wolfnav name), which ``cocopp`` post-processes as
any published COCO data set. Both packages form the optional ``coco`` extra and are
imported only when an experiment runs.

Budget: ``budget`` evaluations per dimension, so ``B = budget·d`` per problem. A problem
gets ``runs`` independent runs of equal length,
``n_iter = floor(B / (runs·n_agents)) − 1``, which keeps
``runs·n_agents·(n_iter + 1) ≤ B`` (a run costs ``n_agents·(n_iter + 1)`` evaluations,
``optim/base.py``). A run stops at the evaluation that hits COCO's final target
(``f − f_opt < 1e-8``), and then no further run starts. The optimizers' schedules (the
wolves' ``a(t, T)``, PSO's inertia) span the run's ``n_iter``, so the default is one run
that spends the whole budget, the setting the paper's methods were designed for.

Seeds: problem (function ``f``, dimension ``d``, instance ``i``) gets the generator
``numpy.random.default_rng([seed, f, d, i])`` for every optimizer, so on a problem all of
them start from the same initial pack (paired, as elsewhere in wolfnav); the runs after the
first continue drawing from that generator. Same command, same data.

COCO evaluates one point per call (``cocoex`` has no batch call): the cost function given to
the optimizers loops over the pack in Python; with the observer and the optimizer an
evaluation cost 3.9 µs of CPU in the committed run (``docs/optimizers.md``).
"""

from __future__ import annotations

import contextlib
import io
import shutil
import sys
import warnings
from collections.abc import Iterator, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from wolfnav.bench.progress import note, progress_bar
from wolfnav.bench.stats import paired_wilcoxon
from wolfnav.errors import ParameterError
from wolfnav.optim import Optimizer, make

__all__ = [
    "DIMENSIONS",
    "EXTRA",
    "GROUPS",
    "TARGETS",
    "Experiment",
    "cocoex_module",
    "cocopp_module",
    "paired_comparison",
    "parse_indices",
    "postprocess",
    "run_experiment",
    "run_hits",
    "solved_fractions",
    "summary_table",
]

EXTRA = "pip install 'wolfnav[coco]'"
DIMENSIONS = (2, 3, 5, 10, 20, 40)  # the dimensions of the bbob suite
N_FUNCTIONS = 24
N_INSTANCES = 15  # the instances of one year's bbob suite
GROUPS: dict[str, tuple[int, ...]] = {
    "separ": (1, 2, 3, 4, 5),
    "lcond": (6, 7, 8, 9),
    "hcond": (10, 11, 12, 13, 14),
    "multi": (15, 16, 17, 18, 19),
    "mult2": (20, 21, 22, 23, 24),
}
# The 51 targets of cocopp's ECDF over all functions: f − f_opt = 10^2 .. 10^-8.
TARGETS = 10.0 ** np.linspace(2.0, -8.0, 51)


def cocoex_module() -> Any:
    """The ``cocoex`` module, or a one-line error naming the extra."""
    try:
        import cocoex
    except ImportError:
        raise ParameterError(f"--suite bbob needs coco-experiment: {EXTRA}") from None
    return cocoex


def cocopp_module() -> Any:
    """The ``cocopp`` module (quiet: on import it warns that its online archive of
    published data sets cannot be reached), or a one-line error naming the extra."""
    import matplotlib

    matplotlib.use("Agg")
    try:
        with _quiet(io.StringIO()):
            import cocopp
    except ImportError:
        raise ParameterError(f"--suite bbob needs cocopp (and six): {EXTRA}") from None
    return cocopp


def parse_indices(spec: str, option: str, lo: int, hi: int) -> tuple[int, ...]:
    """``"1-5,7"`` as ``(1, 2, 3, 4, 5, 7)``: sorted, unique, each in ``[lo, hi]``."""
    out: set[int] = set()
    for part in spec.split(","):
        a, sep, b = part.strip().partition("-")
        try:
            first = int(a)
            last = int(b) if sep else first
        except ValueError:
            raise ParameterError(
                f"{option} must be numbers and ranges such as 1-5,7, got {spec!r}"
            ) from None
        if not lo <= first <= last <= hi:
            raise ParameterError(f"{option} must lie in {lo}-{hi} (ranges low-high), got {spec!r}")
        out.update(range(first, last + 1))
    return tuple(sorted(out))


@dataclass(frozen=True)
class Experiment:
    """One experiment: which optimizers, problems and budget, and where its data go."""

    optimizers: tuple[str, ...]
    functions: tuple[int, ...]
    dims: tuple[int, ...]
    instances: tuple[int, ...]
    budget: int  # evaluations per dimension
    agents: int
    out: Path
    runs: int = 1
    seed: int = 0

    def evaluations(self, d: int) -> int:
        """The budget of evaluations of a problem of dimension ``d``."""
        return self.budget * d

    def iterations(self, d: int) -> int:
        """``n_iter`` of each run at dimension ``d``: the most that keeps all runs within
        the budget."""
        return self.evaluations(d) // (self.runs * self.agents) - 1

    def folder(self, name: str) -> Path:
        """The COCO result folder of optimizer ``name``."""
        return self.out / "data" / name

    def check(self) -> None:
        """One-line errors for an experiment that cannot run as asked."""
        for name in self.optimizers:
            need = make(name).min_agents
            if self.agents < need:
                raise ParameterError(f"--agents must be >= {need} for {name}, got {self.agents}")
        if self.budget < 1 or self.runs < 1:
            raise ParameterError(
                f"--budget and --runs must be >= 1, got {self.budget} and {self.runs}"
            )
        d = min(self.dims)
        if self.iterations(d) < 1:
            raise ParameterError(
                f"--budget {self.budget} gives {self.evaluations(d)} evaluations at d={d}, "
                f"fewer than {self.runs} run(s) of 2 packs of {self.agents} agents "
                f"({2 * self.runs * self.agents}); raise --budget or lower --agents/--runs"
            )
        if any(c.isspace() for c in str(self.out)):
            raise ParameterError(f"--out must not contain spaces (COCO's options), got {self.out}")
        for name in self.optimizers:
            if self.folder(name).exists():
                raise ParameterError(
                    f"{self.folder(name)} exists (COCO would write beside it under a new "
                    f"name); remove it or pick another --out"
                )

    def suite_options(self) -> str:
        """The ``cocoex.Suite`` options that select this experiment's problems."""
        return " ".join(
            f"{key}:{','.join(map(str, values))}"
            for key, values in (
                ("dimensions", self.dims),
                ("function_indices", self.functions),
                ("instance_indices", self.instances),
            )
        )

    def problems(self) -> int:
        """How many problems each optimizer solves."""
        return len(self.functions) * len(self.dims) * len(self.instances)


class _Solved(Exception):
    """The run reached COCO's final target: stop it there."""


def _pack_cost(problem: Any) -> Any:
    """``problem`` as wolfnav's vectorised cost: one COCO evaluation per row, in order,
    stopping at the evaluation that hits the final target."""

    def cost(X: np.ndarray) -> np.ndarray:
        out = np.empty(X.shape[0])
        for i in range(X.shape[0]):
            out[i] = problem(X[i])
            if problem.final_target_hit:
                raise _Solved
        return out

    return cost


def solve(problem: Any, opt: Optimizer, exp: Experiment, observer: Any) -> None:
    """Up to ``exp.runs`` independent runs of ``opt`` on ``problem`` (observed), within its
    budget, until the final target is hit."""
    d = problem.dimension
    rng = np.random.default_rng([exp.seed, problem.id_function, d, problem.id_instance])
    cost = _pack_cost(problem)
    lower, upper = np.array(problem.lower_bounds), np.array(problem.upper_bounds)
    for run in range(exp.runs):
        if run:
            observer.signal_restart(problem)
        try:
            opt.minimize(cost, lower, upper, n_agents=exp.agents, n_iter=exp.iterations(d), rng=rng)
        except _Solved:
            return


def run_experiment(exp: Experiment, progress: bool = True) -> dict[str, Path]:
    """Run every optimizer on every problem; returns each optimizer's COCO result folder.

    Ctrl-C stops between two evaluations; the problems finished by then are in the data
    folders (the one under way is closed by COCO as a shorter run)."""
    exp.check()
    cocoex = cocoex_module()
    cocopp_module()  # fail before the run, not after it, if the post-processor is missing
    cocoex.log_level("warning")
    folders: dict[str, Path] = {}
    done = 0
    bar = progress_bar(len(exp.optimizers) * exp.problems(), progress, "problems", "problem")
    try:
        with bar:
            for name in exp.optimizers:
                opt = make(name)
                suite = cocoex.Suite("bbob", "", exp.suite_options())
                folder = exp.folder(name)
                folder.parent.mkdir(parents=True, exist_ok=True)
                observer = cocoex.Observer(
                    "bbob",
                    f"outer_folder: {folder.parent} result_folder: {name} "
                    f"algorithm_name: {name} algorithm_info: wolfnav_{name}_"
                    f"{exp.agents}_agents_{exp.runs}_runs",
                )
                for problem in suite:
                    bar.set_postfix_str(f"{name} {problem.id}", refresh=False)
                    problem.observe_with(observer)
                    try:
                        solve(problem, opt, exp, observer)
                    finally:
                        problem.free()
                    done += 1
                    bar.update(1)
                folders[name] = folder
    except KeyboardInterrupt as exc:
        exc.add_note(
            f"{done} of {len(exp.optimizers) * exp.problems()} problems finished, in "
            f"{exp.out / 'data'} (the one under way as a shorter run); a rerun needs a "
            f"fresh --out"
        )
        raise
    return folders


@contextlib.contextmanager
def _quiet(log: io.StringIO) -> Iterator[None]:
    """cocopp's prints and warnings into ``log`` (the warnings recorded: cocopp resets the
    warning filters itself)."""
    with (
        contextlib.redirect_stdout(log),
        contextlib.redirect_stderr(log),
        warnings.catch_warnings(record=True) as caught,
    ):
        try:
            yield
        finally:
            log.writelines(f"{w.category.__name__}: {w.message}\n" for w in caught)


def _load(cocopp: Any, folder: Path) -> Any:
    with _quiet(io.StringIO()):
        return cocopp.load(str(folder))


Hits = dict[tuple[int, int, int], float]
"""Per (function, dimension, instance): the fraction of :data:`TARGETS` a run reached."""


def run_hits(exp: Experiment, name: str) -> Hits:
    """The targets optimizer ``name`` reached within the budget, per problem, read from its
    COCO data with ``cocopp``'s loader (``f − f_opt`` at most the target)."""
    cocopp = cocopp_module()
    hits: Hits = {}
    for ds in _load(cocopp, exp.folder(name)):
        evals = np.array(ds.detEvals(TARGETS), dtype=float)  # (targets, runs), nan: missed
        with np.errstate(invalid="ignore"):
            reached = (evals <= exp.evaluations(ds.dim)).mean(axis=0)
        for instance, value in zip(ds.instancenumbers, reached, strict=True):
            hits[ds.funcId, ds.dim, int(instance)] = float(value)
    return hits


def solved_fractions(hits: dict[str, Hits], exp: Experiment) -> dict[str, dict[int, dict]]:
    """Per optimizer, dimension and function group (``"all"`` and :data:`GROUPS`): the
    fraction of (function, instance, target) triples solved within the budget, each
    function weighing the same. It is the value of cocopp's ECDF over those functions at
    the budget."""
    out: dict[str, dict[int, dict]] = {}
    for name, h in hits.items():
        out[name] = {}
        for d in exp.dims:
            by_function: dict[int, list[float]] = {}
            for (f, dim, _), value in h.items():
                if dim == d:
                    by_function.setdefault(f, []).append(value)
            per_function = {f: float(np.mean(v)) for f, v in by_function.items()}
            row = {}
            for group, fids in {"all": exp.functions, **GROUPS}.items():
                vals = [per_function[f] for f in fids if f in per_function]
                if vals:
                    row[group] = float(np.mean(vals))
            out[name][d] = row
    return out


def paired_comparison(hits: dict[str, Hits], exp: Experiment) -> dict[str, dict[int, dict]]:
    """Each optimizer against the first one, per dimension, paired by problem (same
    initial pack): on how many problems it reached more targets, fewer, and the two-sided
    Wilcoxon signed-rank p-value of the differences in the fraction of targets reached."""
    ref_name = exp.optimizers[0]
    ref = hits[ref_name]
    out: dict[str, dict[int, dict]] = {}
    for name in exp.optimizers[1:]:
        out[name] = {}
        for d in exp.dims:
            keys = sorted(k for k in ref if k[1] == d and k in hits[name])
            a = np.array([hits[name][k] for k in keys])
            b = np.array([ref[k] for k in keys])
            p, why = paired_wilcoxon(a, b)
            out[name][d] = {
                "vs": ref_name,
                "problems": len(keys),
                "more": int((a > b).sum()),
                "fewer": int((a < b).sum()),
                "p": p,
                "p_note": why,
            }
    return out


def postprocess(exp: Experiment, folders: Sequence[Path]) -> list[Path]:
    """cocopp's ECDFs (``--rld-only``, PNG, cut at the budget) of ``folders`` into
    ``OUT/ppdata``; copies the ECDF over all functions and per group of each dimension to
    ``OUT/ecdf/ecdf_<d>D_<group>.png`` and returns those copies.

    cocopp estimates each ECDF by a bootstrap over the instances from numpy's unseeded
    global generator, so two post-processings of the same data differ by a few pixels;
    the exact fractions are :func:`solved_fractions`'."""
    cocopp = cocopp_module()
    pp = exp.out / "ppdata"
    settings = cocopp.genericsettings
    settings.figure_file_formats = ["png"]
    settings.xlimit_pprldmany = float(exp.budget)
    argv = ["--rld-only", "--no-rld-single-fcts", "--no-interactive", "-o", str(pp)]
    log = io.StringIO()
    try:
        with _quiet(log):
            cocopp.main([*argv, *map(str, folders)])
    except Exception as exc:
        sys.stderr.write(log.getvalue())
        raise ParameterError(f"cocopp failed on {pp}: {exc}") from exc
    (pp / "cocopp.log").write_text(log.getvalue())
    ecdf = exp.out / "ecdf"
    ecdf.mkdir(parents=True, exist_ok=True)
    written = []
    for d in exp.dims:
        for group in ("noiselessall", *GROUPS):
            found = sorted(pp.glob(f"*/pprldmany_{d:02d}D_{group}.png"), key=_mtime)
            if found:
                dest = ecdf / f"ecdf_{d:02d}D_{'all' if group == 'noiselessall' else group}.png"
                shutil.copyfile(found[-1], dest)
                written.append(dest)
    if not written:
        note(f"cocopp wrote no ECDF figure into {pp}; its log is {pp / 'cocopp.log'}")
    return written


def _mtime(path: Path) -> float:
    return path.stat().st_mtime


def summary_table(exp: Experiment, fractions: dict, paired: dict) -> str:
    """The solved fractions as a Markdown table (one row per dimension and optimizer) and
    the paired comparison with the first optimizer."""
    groups = ["all", *(g for g in GROUPS if any(f in exp.functions for f in GROUPS[g]))]
    lines = [
        f"Fraction of (function, instance, target) triples solved within {exp.budget}·d "
        f"evaluations ({len(TARGETS)} targets 1e2..1e-8, {len(exp.instances)} instances, "
        f"{exp.agents} agents, {exp.runs} run(s) per problem):",
        "",
        "| d | optimizer | " + " | ".join(groups) + " |",
        "|---|---|" + "---|" * len(groups),
    ]
    for d in exp.dims:
        for name in exp.optimizers:
            row = fractions[name][d]
            cells = " | ".join(f"{row[g]:.3f}" if g in row else "" for g in groups)
            lines.append(f"| {d} | {name} | {cells} |")
    if paired:
        lines += [
            "",
            f"Paired by problem against {exp.optimizers[0]} (same initial pack): problems "
            "where the optimizer reached more / fewer targets, and the two-sided Wilcoxon "
            "signed-rank p of the differences:",
            "",
            "| d | optimizer | problems | more | fewer | p |",
            "|---|---|---|---|---|---|",
        ]
        for d in exp.dims:
            for name, per_dim in paired.items():
                c = per_dim[d]
                p = f"{c['p']:.2g}" if c["p"] is not None else c["p_note"]
                lines.append(
                    f"| {d} | {name} | {c['problems']} | {c['more']} | {c['fewer']} | {p} |"
                )
    return "\n".join(lines) + "\n"
