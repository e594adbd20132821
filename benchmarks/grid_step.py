"""Time per control step of the swarm planner on the 512 x 512 MovingAI maps.

For each map, ``--rows`` problems spread over its ``.scen`` buckets are run with ``mgwo``
for at most ``--steps`` control steps, twice in the same run: as shipped (the cost-to-go
repaired incrementally, :mod:`wolfnav.planners.geodesic`) and with a baseline whose every
repair is a whole-map Dijkstra instead (same triggers, same distances). Prints the median,
mean and 99th percentile of the planner's time per step (``act``: tracker, memory, field,
optimiser) and of the lidar scan, and the baseline-over-incremental ratios; then the same
rows with ``dstar-lite`` (the same sensing and memory, D* Lite's own incremental search) for
comparison.

Run from the repository root::

    .venv/bin/python benchmarks/grid_step.py [--rows N] [--steps N] [--maps NAME ...]
"""

from __future__ import annotations

import argparse
from pathlib import Path

import numpy as np

import wolfnav as wn
from wolfnav.planners import make
from wolfnav.planners.geodesic import CostToGo
from wolfnav.world.maps.scenarios import scen_scenarios

DATA = Path(__file__).resolve().parents[1] / ".." / "shared" / "data" / "movingai"
MAPS = {
    "maze512-1-0": "maze/maze512-1-0.map.scen",
    "random512-10-0": "random/random512-10-0.map.scen",
    "8room_000": "room/8room_000.map.scen",
    "Berlin_0_256": "street/Berlin_0_256.map.scen",
}


class WholeMapField(CostToGo):
    """The baseline: every repair recomputes the whole map."""

    def _repair(self, goal_cell: int) -> None:
        self.repairs += 1
        self._recompute(goal_cell)


def run(
    scenario, steps: int, whole_map: bool, name: str = "mgwo"
) -> tuple[np.ndarray, np.ndarray, str]:
    planner = make(name)
    if whole_map:
        reset = planner.reset

        def reset_whole(spec, rng):
            reset(spec, rng)
            planner.field = WholeMapField(planner.memory, lookahead=spec.sensor_range)

        planner.reset = reset_whole
    result = wn.simulate(scenario, planner=planner, seed=0, max_steps=steps, oracle=False)
    return result.plan_seconds, result.sense_seconds, result.status


def stats(seconds: np.ndarray) -> tuple[float, float, float]:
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
        f"{'map':16s} {'field':12s} {'steps':>6s} {'plan ms med':>11s} {'mean':>7s} "
        f"{'p99':>7s} {'scan ms med':>11s}"
    )
    for name in args.maps:
        scenarios = scen_scenarios(DATA / MAPS[name], args.rows + 2)[1:-1]
        times: dict[bool, list[np.ndarray]] = {False: [], True: []}
        scans: list[np.ndarray] = []
        for scenario in scenarios:
            for whole in (False, True):
                plan, sense, _ = run(scenario, args.steps, whole)
                times[whole].append(plan)
                if not whole:
                    scans.append(sense)
        summary = {}
        for whole in (False, True):
            plan = np.concatenate(times[whole])
            summary[whole] = stats(plan)
            med, mean, p99 = summary[whole]
            label = "whole-map" if whole else "incremental"
            scan = f"{np.median(np.concatenate(scans)) * 1e3:11.3f}" if not whole else ""
            print(
                f"{name:16s} {label:12s} {plan.size:6d} {med:11.3f} {mean:7.3f} {p99:7.2f} {scan}"
            )
        ratio = [b / a for a, b in zip(summary[False], summary[True], strict=True)]
        print(
            f"{name:16s} {'ratio':12s} {'':6s} {ratio[0]:10.2f}x {ratio[1]:6.2f}x {ratio[2]:6.2f}x"
        )
        other = np.concatenate([run(s, args.steps, False, "dstar-lite")[0] for s in scenarios])
        med, mean, p99 = stats(other)
        print(f"{name:16s} {'dstar-lite':12s} {other.size:6d} {med:11.3f} {mean:7.3f} {p99:7.2f}")


if __name__ == "__main__":
    main()
