"""CPU time of the paper scenarios with two versions of the code, measured in the same period.

    git worktree add /tmp/before <commit>
    python benchmarks/compare_trees.py /tmp/before/src src [--seeds 0]

Runs every built-in scenario x every planner for the given seeds with the ``src`` folder of
each tree on ``PYTHONPATH`` (one process per scenario and tree, the trees alternating, so a
machine whose speed drifts slows both alike), after an untimed warm-up run of each tree (so
that no kernel is compiled inside a timed run) and one short episode of each planner that
loads the compiled kernels. Prints CPU microseconds per control step for each planner and
the ratio before / after. The two trees should give the same step counts: a difference is
reported (last-bit changes in the arithmetic may move a trajectory a little; a change of
outcome is a bug, checked separately).
"""

from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys
import time

CHUNK = """
import json, sys, time
from wolfnav.planners import available
from wolfnav.sim import simulate
from wolfnav.world import load_scenario

scenario = load_scenario(sys.argv[1])
seeds = [int(s) for s in sys.argv[2].split(",")]
for planner in available():
    simulate(scenario, planner, 0, max_steps=5)
if len(sys.argv) > 3:  # the warm-up run: long enough to reach every kernel, untimed
    for planner in available():
        simulate(scenario, planner, 0, max_steps=400)
    sys.exit(0)
out = {}
for planner in available():
    started = time.process_time()
    steps = sum(simulate(scenario, planner, s).metrics.steps for s in seeds)
    out[planner] = (time.process_time() - started, steps)
print(json.dumps(out))
"""


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("before", help="src folder of the old code")
    parser.add_argument("after", help="src folder of the new code")
    parser.add_argument("--seeds", default="0", help="comma list of seeds (default 0)")
    args = parser.parse_args(argv)

    from wolfnav.world import list_scenarios

    names = [name for name, _ in list_scenarios()]
    trees = {"before": args.before, "after": args.after}
    totals: dict[str, dict[str, list[float]]] = {label: {} for label in trees}
    started = time.perf_counter()
    # One untimed run of every tree first, so that kernels compiled on first use (and
    # written to Numba's cache) are not compiled inside a timed run.
    for src in trees.values():
        env = dict(os.environ, PYTHONPATH=os.path.abspath(src))
        for name in names:
            subprocess.run([sys.executable, "-c", CHUNK, name, "0", "warm"], env=env, check=True)
    for name in names:
        for label, src in trees.items():
            env = dict(os.environ, PYTHONPATH=os.path.abspath(src))
            done = subprocess.run(
                [sys.executable, "-c", CHUNK, name, args.seeds],
                env=env,
                capture_output=True,
                text=True,
                check=True,
            )
            for planner, (cpu, steps) in json.loads(done.stdout).items():
                acc = totals[label].setdefault(planner, [0.0, 0])
                acc[0] += cpu
                acc[1] += steps
        print(f"{name} done", file=sys.stderr, flush=True)
    before, after = totals["before"], totals["after"]
    for planner in before:
        b, a = before[planner], after[planner]
        steps = "" if b[1] == a[1] else f"   (steps {b[1]} before, {a[1]} after)"
        print(
            f"{planner:12s} before {1e6 * b[0] / b[1]:6.0f} us/step   "
            f"after {1e6 * a[0] / a[1]:6.0f} us/step   x{(b[0] / b[1]) / (a[0] / a[1]):.2f}"
            f"{steps}"
        )
    cpu_b = sum(v[0] for v in before.values())
    cpu_a = sum(v[0] for v in after.values())
    print(
        f"all          before {cpu_b:.1f} CPU-s   after {cpu_a:.1f} CPU-s   x{cpu_b / cpu_a:.2f}"
        f"   ({time.perf_counter() - started:.0f} s)"
    )
    return 0


if __name__ == "__main__":
    sys.exit(main())
