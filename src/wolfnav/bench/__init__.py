"""wolfnav.bench: sweeps over scenarios x planners x seeds, their statistics and figures.

::

    from wolfnav.bench import run_sweep, summarize, load_results
    run_sweep("paper", "all", 30, out="results/paper", workers=2)
    summary = summarize("results/paper")      # rebuilt from results.jsonl alone
"""

from __future__ import annotations

from wolfnav.bench.config import parse_seeds, resolve_planners, resolve_scenarios, scenario_hash
from wolfnav.bench.report import Summary, build_summary, summarize
from wolfnav.bench.results import load_results
from wolfnav.bench.runner import SweepOutcome, run_sweep, sweep
from wolfnav.bench.stats import barn_score, paired_wilcoxon, spl, spl_term

__all__ = [
    "Summary",
    "SweepOutcome",
    "barn_score",
    "build_summary",
    "load_results",
    "paired_wilcoxon",
    "parse_seeds",
    "resolve_planners",
    "resolve_scenarios",
    "run_sweep",
    "scenario_hash",
    "spl",
    "spl_term",
    "summarize",
    "sweep",
]
