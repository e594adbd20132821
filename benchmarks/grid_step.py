"""Time per control step of the swarm planner on the 512 x 512 MovingAI maps, against D* Lite.

For each map, ``--rows`` problems spread over its ``.scen`` buckets are run with ``mgwo``
and with ``dstar-lite`` (the same sensing and memory, D* Lite's own incremental search) for
at most ``--steps`` control steps, in the same run, after one untimed short episode of each
(so that no kernel is compiled inside a timed one). Prints the median, mean and 99th
percentile of the planner's time per step (``act``: tracker, memory, field, optimiser), the
lidar scan's median, and the ratio of mgwo's times to dstar-lite's.

Run from the repository root (needs ``../shared/data``)::

    .venv/bin/python benchmarks/grid_step.py [--rows N] [--steps N] [--maps NAME ...]
"""

from __future__ import annotations

import argparse
from pathlib import Path

import numpy as np

import wolfnav as wn
from wolfnav.world.maps.scenarios import scen_scenarios

DATA = Path(__file__).resolve().parents[1] / ".." / "shared" / "data" / "movingai"
MAPS = {
    "maze512-1-0": "maze/maze512-1-0.map.scen",
    "random512-10-0": "random/random512-10-0.map.scen",
    "8room_000": "room/8room_000.map.scen",
    "Berlin_0_256": "street/Berlin_0_256.map.scen",
}
PLANNERS = ("mgwo", "dstar-lite")


def run(scenario: wn.Scenario, planner: str, steps: int) -> tuple[np.ndarray, np.ndarray, str]:
    """One episode: the planner's and the scan's seconds per step, and the status."""
    result = wn.simulate(scenario, planner=planner, seed=0, max_steps=steps, oracle=False)
    return result.plan_seconds, result.sense_seconds, result.metrics.status


def stats(seconds: np.ndarray) -> tuple[float, float, float]:
    """Median, mean and 99th percentile in milliseconds."""
    ms = seconds * 1e3
    return float(np.median(ms)), float(ms.mean()), float(np.percentile(ms, 99))


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--rows", type=int, default=3, help="problems per map (default 3)")
    parser.add_argument("--steps", type=int, default=3000, help="step cap (default 3000)")
    parser.add_argument(
        "--maps", nargs="*", default=["maze512-1-0", "random512-10-0"], choices=list(MAPS)
    )
    args = parser.parse_args()
    print(
        f"{'map':16s} {'planner':12s} {'steps':>6s} {'plan ms med':>11s} {'mean':>7s} "
        f"{'p99':>7s} {'scan ms med':>11s}"
    )
    for name in args.maps:
        scenarios = scen_scenarios(DATA / MAPS[name], args.rows + 2)[1:-1]
        for planner in PLANNERS:
            run(scenarios[0], planner, 5)  # compiles (or loads) the kernels, untimed
        summary = {}
        for planner in PLANNERS:
            plans, scans = [], []
            for scenario in scenarios:
                plan, sense, _ = run(scenario, planner, args.steps)
                plans.append(plan)
                scans.append(sense)
            plan = np.concatenate(plans)
            summary[planner] = stats(plan)
            med, mean, p99 = summary[planner]
            scan = float(np.median(np.concatenate(scans))) * 1e3
            print(
                f"{name:16s} {planner:12s} {plan.size:6d} {med:11.3f} {mean:7.3f} {p99:7.2f} "
                f"{scan:11.3f}"
            )
        ratio = [a / b for a, b in zip(summary["mgwo"], summary["dstar-lite"], strict=True)]
        print(
            f"{name:16s} {'mgwo/dstar':12s} {'':6s} {ratio[0]:10.2f}x {ratio[1]:6.2f}x "
            f"{ratio[2]:6.2f}x"
        )


if __name__ == "__main__":
    main()
