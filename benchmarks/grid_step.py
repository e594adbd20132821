"""Time per control step of the swarm planner on the 512 x 512 MovingAI maps.

For each map, ``--rows`` problems spread over its ``.scen`` buckets are run with ``mgwo``
for at most ``--steps`` control steps, three times in the same run: as shipped (the
cost-to-go repaired incrementally, :mod:`wolfnav.planners.geodesic`, and the compiled
kernels of :mod:`wolfnav._jit` when Numba is installed), with NumPy alone, and with a
baseline whose every repair is a whole-map Dijkstra instead (same triggers, same
distances). All three drive the same trajectory. Prints the median, mean and 99th
percentile of the planner's time per step (``act``: tracker, memory, field, optimiser) and
of the lidar scan, and the ratios of the other two to the shipped one; then the same rows
with ``dstar-lite`` (the same sensing and memory, D* Lite's own incremental search) for
comparison.

Run from the repository root::

    .venv/bin/python benchmarks/grid_step.py [--rows N] [--steps N] [--maps NAME ...]
"""

from __future__ import annotations

import argparse
from pathlib import Path

import numpy as np

import wolfnav as wn
from wolfnav.optim import gwo, pso, wdo
from wolfnav.planners import dstar_kernel, dwa, geodesic, make, sensed, swarm
from wolfnav.planners.geodesic import CostToGo
from wolfnav.sensing import lidar, memory, tracking
from wolfnav.world import scenario as world_scenario
from wolfnav.world.maps.scenarios import scen_scenarios

DATA = Path(__file__).resolve().parents[1] / ".." / "shared" / "data" / "movingai"
MAPS = {
    "maze512-1-0": "maze/maze512-1-0.map.scen",
    "random512-10-0": "random/random512-10-0.map.scen",
    "8room_000": "room/8room_000.map.scen",
    "Berlin_0_256": "street/Berlin_0_256.map.scen",
}


# Where each compiled kernel is looked up at call time: (module, attribute).
KERNELS = [
    (swarm, "EQ5"),
    (swarm, "EQ5_FUSED"),
    (memory, "FIRST_BLOCKED"),
    (memory, "FIRST_BLOCKED_SAMPLED"),
    (memory, "FOLD_SCAN"),
    (tracking, "TRACK"),
    (sensed, "SEGMENT_MIN"),
    (geodesic, "CHAIN_BROKEN"),
    (geodesic, "GRID_DIJKSTRA"),
    (world_scenario, "SIGNED_DISTANCE"),
    (gwo, "PACK_MOVES"),
    (gwo, "CLIP"),
    (gwo, "MERGE_LEADERS"),
    (dwa, "ARC_NEAR"),
    (dwa, "ARC_ENTRY"),
    (dstar_kernel, "SEARCH"),
    (lidar, "SEGMENTS_INVERSE"),
    (lidar, "CIRCLES_INVERSE"),
    (pso, "SWARM_MOVE"),
    (pso, "PERSONAL_BEST"),
    (wdo, "WIND_MOVE"),
]


class WholeMapField(CostToGo):
    """The baseline: every repair recomputes the whole map."""

    def _repair(self, goal_cell: int) -> None:
        self.repairs += 1
        self._recompute(goal_cell)


def run(
    scenario, steps: int, variant: str = "shipped", name: str = "mgwo"
) -> tuple[np.ndarray, np.ndarray, str]:
    """One episode; ``variant`` is ``shipped``, ``numpy`` (without the compiled kernels)
    or ``whole-map`` (the baseline field)."""
    planner = make(name)
    kernels = [getattr(module, name) for module, name in KERNELS]
    if variant == "numpy":
        for module, name in KERNELS:
            setattr(module, name, None)
    if variant == "whole-map":
        reset = planner.reset

        def reset_whole(spec, rng):
            reset(spec, rng)
            planner.field = WholeMapField(planner.memory, lookahead=spec.sensor_range)

        planner.reset = reset_whole
    try:
        result = wn.simulate(scenario, planner=planner, seed=0, max_steps=steps, oracle=False)
    finally:
        for (module, name), kernel in zip(KERNELS, kernels, strict=True):
            setattr(module, name, kernel)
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
        f"{'map':16s} {'variant':12s} {'steps':>6s} {'plan ms med':>11s} {'mean':>7s} "
        f"{'p99':>7s} {'scan ms med':>11s}"
    )
    for name in args.maps:
        scenarios = scen_scenarios(DATA / MAPS[name], args.rows + 2)[1:-1]
        variants = ("shipped", "numpy", "whole-map")
        times: dict[str, list[np.ndarray]] = {v: [] for v in variants}
        scans: list[np.ndarray] = []
        for scenario in scenarios:
            for variant in variants:
                plan, sense, _ = run(scenario, args.steps, variant)
                times[variant].append(plan)
                if variant == "shipped":
                    scans.append(sense)
        summary = {}
        for variant in variants:
            plan = np.concatenate(times[variant])
            summary[variant] = stats(plan)
            med, mean, p99 = summary[variant]
            scan = f"{np.median(np.concatenate(scans)) * 1e3:11.3f}" if variant == "shipped" else ""
            print(
                f"{name:16s} {variant:12s} {plan.size:6d} {med:11.3f} {mean:7.3f} {p99:7.2f} {scan}"
            )
        for variant in variants[1:]:
            ratio = [b / a for a, b in zip(summary["shipped"], summary[variant], strict=True)]
            print(
                f"{name:16s} {'x ' + variant:12s} {'':6s} {ratio[0]:10.2f}x {ratio[1]:6.2f}x "
                f"{ratio[2]:6.2f}x"
            )
        other = np.concatenate([run(s, args.steps, name="dstar-lite")[0] for s in scenarios])
        med, mean, p99 = stats(other)
        print(f"{name:16s} {'dstar-lite':12s} {other.size:6d} {med:11.3f} {mean:7.3f} {p99:7.2f}")


if __name__ == "__main__":
    main()
