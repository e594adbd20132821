"""Where a control step's time goes, measured inside whole episodes.

    python benchmarks/step_breakdown.py [--scenario paper-map4-trap] [--planner mgwo]
                                        [--seeds 1,2]

Wraps the step's main parts (the lidar read, tracking and folding the scan, the cost-to-go,
the near obstacle points, the compiled path calculation or the optimiser through
``minimize``, the simulator's motion and collision checks) with a timer, runs the episodes
after an untimed warm-up one, and prints microseconds per control step for each part and
for the whole step. Timing parts inside episodes matters: the same Python lines run two to
three times faster in a loop of their own, where the interpreter's code and data stay in the
CPU's caches. Each wrapper adds a fraction of a microsecond per call. The machine's speed at
the time (one small NumPy call, ``wolfnav.bench.runner.numpy_call_ns``) is printed with the
figures, since it drifts.
"""

from __future__ import annotations

import argparse
import functools
import time
from collections import defaultdict

from wolfnav.bench.runner import numpy_call_ns
from wolfnav.optim.base import Optimizer
from wolfnav.planners import dwa, swarm
from wolfnav.planners.geodesic import CostToGo
from wolfnav.robot.kinematics import Unicycle
from wolfnav.sensing.lidar import Lidar
from wolfnav.sensing.memory import OccupancyMemory
from wolfnav.sensing.tracking import MotionTracker
from wolfnav.sim import episode, simulate
from wolfnav.world import load_scenario
from wolfnav.world.scenario import World

PARTS = (
    (Lidar, "read", "lidar read"),
    (MotionTracker, "update_and_fold", "tracking and memory fold"),
    (CostToGo, "carrot", "cost-to-go and carrot"),
    (OccupancyMemory, "obstacles_near", "near obstacle points"),
    (swarm.SwarmPlanner, "_compiled_run", "optimiser's run spec"),
    (swarm.SwarmPlanner, "_step_compiled", "path calculation (one compiled call)"),
    (Optimizer, "minimize", "optimiser through minimize"),
    (swarm.SwarmPlanner, "_command", "command (after minimize)"),
    (episode, "MOVE_AND_CHECK", "motion, static gap and stuck rule"),
    (World, "moving_gap", "moving obstacles' gap"),
    (World, "gaps", "collision check (grid worlds)"),
    (World, "primitives", "obstacles' primitives"),
    (Unicycle, "advance", "motion (grid worlds)"),
    (swarm.SwarmPlanner, "act", "planner step (tracker to command)"),
    (dwa.DWAPlanner, "act", "dwa planner step"),
)


def _timed(method, label: str, spent: dict[str, float]):
    @functools.wraps(method)
    def wrapper(*args, **kwargs):
        started = time.perf_counter()
        try:
            return method(*args, **kwargs)
        finally:
            spent[label] += time.perf_counter() - started

    return wrapper


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--scenario", default="paper-map4-trap")
    parser.add_argument("--planner", default="mgwo")
    parser.add_argument("--seeds", default="1,2", help="comma-separated seeds to time")
    args = parser.parse_args(argv)
    seeds = [int(s) for s in args.seeds.split(",")]
    scenario = load_scenario(args.scenario)
    simulate(scenario, args.planner, 0, oracle=False)  # compiles and warms up, untimed
    spent: dict[str, float] = defaultdict(float)
    for owner, name, label in PARTS:
        method = getattr(owner, name)
        if method is not None:  # (a kernel is None without Numba)
            setattr(owner, name, _timed(method, label, spent))
    speed = numpy_call_ns()
    steps = 0
    started = time.perf_counter()
    for seed in seeds:
        steps += simulate(scenario, args.planner, seed, oracle=False).metrics.steps
    total = time.perf_counter() - started
    print(
        f"{args.planner} on {args.scenario}, seeds {args.seeds}: {steps} steps, "
        f"{total / steps * 1e6:.0f} us a step in all (a 10-number NumPy add took "
        f"{speed / 1000:.2f} us before, {numpy_call_ns() / 1000:.2f} after)"
    )
    for label, seconds in sorted(spent.items(), key=lambda item: -item[1]):
        print(f"  {label:40s} {seconds / steps * 1e6:7.1f} us a step")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
