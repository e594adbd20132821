"""Time per control step of the swarm planner on every built-in scenario.

A control step is what the robot does between two motion commands: the lidar scan
(sensing), the tracker and memory update, the geodesic field, and the optimisation of
eq (5). For each built-in scenario this runs one ``mgwo`` episode and reports the median
and 99th percentile of (scan + planner) per step. Every ``--every``-th step, mealpy's
``OriginalGWO`` (through wolfnav's adapter, ``optim.make("mealpy:OriginalGWO")``) solves
the same cost function with the same budget (10 agents x 10 iterations) right before
ours, and the mealpy-driven step time is the step with mealpy's solve in place of ours.

    python benchmarks/optimizers_speed.py    # the optimizers alone
    python benchmarks/planner_step.py [--every N] [--out docs/planner-speed.md]

Needs mealpy (the ``bench`` or ``metaheuristics`` extra).
"""

from __future__ import annotations

import argparse
import platform
import sys
import time
from pathlib import Path

import numpy as np

from wolfnav import optim
from wolfnav.planners import SwarmPlanner
from wolfnav.sim import simulate
from wolfnav.world import list_scenarios, load_scenario


class Timed:
    """Runs wolfnav's optimizer for the planner and, on the same cost function at the same
    step, mealpy's (through the adapter), timing both: load on the shared machine
    then hits both sides alike. The robot follows wolfnav's answer."""

    def __init__(self, ours, theirs, compare_every: int) -> None:
        self.ours, self.theirs, self.every = ours, theirs, compare_every
        self.ours_s: list[float] = []
        self.theirs_s: list[float] = []
        self.calls = 0

    def minimize(self, f, lower, upper, *, n_agents, n_iter, rng, x0=None):
        if self.calls % self.every == 0:
            side = np.random.default_rng(self.calls)
            started = time.perf_counter()
            self.theirs.minimize(f, lower, upper, n_agents=n_agents, n_iter=n_iter, rng=side, x0=x0)
            self.theirs_s.append(time.perf_counter() - started)
        self.calls += 1
        started = time.perf_counter()
        res = self.ours.minimize(f, lower, upper, n_agents=n_agents, n_iter=n_iter, rng=rng, x0=x0)
        if (self.calls - 1) % self.every == 0:
            self.ours_s.append(time.perf_counter() - started)
        return res


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--every", type=int, default=10, help="compare with mealpy every N steps")
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--out", type=Path, default=None, help="write a Markdown table here")
    args = parser.parse_args(argv)

    rows = []
    for name, _ in list_scenarios():
        scenario = load_scenario(name)
        timed = Timed(optim.make("mgwo"), optim.make("mealpy:OriginalGWO"), args.every)
        result = simulate(scenario, SwarmPlanner(timed), seed=args.seed, oracle=False)
        ours = np.asarray(timed.ours_s) * 1e3
        theirs = np.asarray(timed.theirs_s) * 1e3
        # act() calls minimize once per step: take mealpy's side solves back out.
        plan = result.plan_seconds.copy()
        plan[:: args.every][: theirs.size] -= timed.theirs_s[: plan[:: args.every].size]
        step = (plan + result.sense_seconds) * 1e3
        # The mealpy-driven step: the same step with mealpy's solve in place of ours.
        median = float(np.median(step))
        swapped = median - float(np.median(ours)) + float(np.median(theirs))
        rows.append(
            (
                name,
                result.metrics.status,
                result.metrics.steps,
                median,
                float(np.percentile(step, 99)),
                float(np.median(result.sense_seconds) * 1e3),
                float(np.median(ours)),
                float(np.median(theirs)),
                swapped,
                swapped / median,
            )
        )
        r = rows[-1]
        print(
            f"{name:26s} {r[1]:8s} steps {r[2]:5d}  step median {r[3]:.3f} ms  p99 {r[4]:.2f}"
            f"  scan {r[5]:.3f}  solve ours {r[6]:.3f} / mealpy {r[7]:.2f} ms"
            f"  mealpy-driven step {r[8]:.2f} ms  ratio {r[9]:.1f}x",
            flush=True,
        )
    lines = [
        "| scenario | status | steps | median ms/step | p99 ms/step | of which scan | "
        "solve: wolfnav mgwo | solve: mealpy GWO | mealpy-driven step | ratio |",
        "|---|---|---|---|---|---|---|---|---|---|",
    ]
    for r in rows:
        lines.append(
            f"| {r[0]} | {r[1]} | {r[2]} | {r[3]:.3f} | {r[4]:.2f} | {r[5]:.3f} | "
            f"{r[6]:.3f} | {r[7]:.2f} | {r[8]:.2f} | {r[9]:.1f}x |"
        )
    lines += [
        "",
        f"Python {platform.python_version()}, NumPy {np.__version__}, {platform.machine()}, "
        f"seed {args.seed}. A control step is the scan plus the planner's decision (tracker, "
        "memory, geodesic field, optimisation). Both optimizers solve the same eq (5) at the "
        f"same step (every {args.every}th step), with the same budget (10 x 10) and warm start.",
    ]
    table = "\n".join(lines)
    print()
    print(table)
    if args.out is not None:
        args.out.write_text(table + "\n")
    return 0


if __name__ == "__main__":
    sys.exit(main())
