"""Fingerprints of a fixed set of episodes: what a change moved, and whether it changed outcomes.

Determinism is per machine: the same scenario, planner, seed and machine give the same
trajectory, bit for bit. A change that reorders arithmetic may move trajectories in their
last bits, which is allowed; a change of an episode's status is a bug, and path lengths
should stay essentially the same. This script runs a fixed set of episodes (the built-in
paper scenarios with eight planners and two seeds; when ``../shared/data`` is present, also
MovingAI rows of three 32 x 32 maps with six planners and long stretches of three large
maps) and prints, or writes, a hash of each trajectory with its status and path length. Run
it before and after a change, on one machine, and compare::

    .venv/bin/python benchmarks/trajectory_hashes.py --write /tmp/before.json
    # ... change the code ...
    .venv/bin/python benchmarks/trajectory_hashes.py --check /tmp/before.json

``--check`` counts the identical trajectories, lists every status change (and fails on
one) and prints the largest relative change of path length. The hashes depend on the
platform's floating point, so they are compared on one machine, not committed.
"""

from __future__ import annotations

import argparse
import dataclasses
import hashlib
import json
import sys
import time
from pathlib import Path

import numpy as np

import wolfnav as wn

DATA = Path(__file__).resolve().parents[1] / ".." / "shared" / "data" / "movingai"
PAPER_PLANNERS = ("mgwo", "apso", "wdo", "gwo", "dstar-lite", "tangent-bug", "dwa", "apf")
SMALL_PLANNERS = ("mgwo", "apf", "dwa", "tangent-bug", "dstar-lite", "pso")
SMALL = (
    ("mapf/maze-32-32-2.map", "mapf/scen-random/maze-32-32-2-random-1.scen", (3, 40)),
    ("mapf/room-32-32-4.map", "mapf/scen-random/room-32-32-4-random-1.scen", (10,)),
    ("mapf/random-32-32-10.map", "mapf/scen-random/random-32-32-10-random-1.scen", (25,)),
)
LARGE = (
    ("maze/maze512-1-0.map", 300, 1500),
    ("random/random512-10-0.map", 900, 1500),
    ("room/8room_000.map", 500, 800),
)


def fingerprint(result: wn.EpisodeResult) -> dict[str, object]:
    """Hash of the trajectory and the minimum clearance (bit for bit), the status and the
    path length."""
    digest = hashlib.sha1(result.trajectory.tobytes())
    digest.update(np.float64(result.metrics.min_clearance).tobytes())
    return {
        "hash": digest.hexdigest()[:16],
        "status": result.metrics.status,
        "path_length": float(result.metrics.path_length),
    }


def compare(before: dict[str, dict], after: dict[str, dict]) -> int:
    """Print what changed between two runs; 1 when a status changed or an episode is
    missing from one of them."""
    common = sorted(before.keys() & after.keys())
    moved = [k for k in common if before[k]["hash"] != after[k]["hash"]]
    status = [k for k in common if before[k]["status"] != after[k]["status"]]
    missing = sorted(before.keys() ^ after.keys())
    for key in status:
        print(f"status changed: {key}: {before[key]['status']} -> {after[key]['status']}")
    for key in missing:
        print(f"in one run only: {key}")
    worst, worst_key = 0.0, ""
    for key in moved:
        a, b = before[key]["path_length"], after[key]["path_length"]
        change = abs(b - a) / a if a > 0 else abs(b - a)
        if change > worst:
            worst, worst_key = change, key
    print(f"{len(common) - len(moved)} identical, {len(moved)} moved, {len(status)} status changes")
    if moved:
        print(f"largest path-length change {100 * worst:.3f} % ({worst_key})")
    return 1 if status or missing else 0


def episodes():
    """(key, scenario, planner, seed, max_steps) for every episode of the set."""
    for name, _ in wn.list_scenarios():
        for planner in PAPER_PLANNERS:
            for seed in (0, 1):
                yield f"{name}:{planner}:{seed}", name, planner, seed, 400
    if not DATA.is_dir():
        return
    for map_path, scen, rows in SMALL:
        for row in rows:
            scenario = wn.load_scenario(DATA / map_path, scen=DATA / scen, row=row)
            for planner in SMALL_PLANNERS:
                yield f"{map_path}:{row}:{planner}", scenario, planner, 0, 600
    for map_path, row, steps in LARGE:
        scenario = wn.load_scenario(DATA / map_path, scen=DATA / f"{map_path}.scen", row=row)
        for planner in ("mgwo", "dstar-lite"):
            yield f"{map_path}:{row}:{planner}", scenario, planner, 0, steps


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    group = parser.add_mutually_exclusive_group()
    group.add_argument("--write", type=Path, help="write the hashes to this JSON file")
    group.add_argument("--check", type=Path, help="compare with hashes written before")
    args = parser.parse_args()
    started = time.perf_counter()
    hashes = {}
    for key, scenario, planner, seed, steps in episodes():
        if isinstance(scenario, wn.Scenario):
            scenario = dataclasses.replace(
                scenario, sim=dataclasses.replace(scenario.sim, max_steps=steps)
            )
            steps = None
        result = wn.simulate(scenario, planner=planner, seed=seed, oracle=False, max_steps=steps)
        hashes[key] = fingerprint(result)
    seconds = time.perf_counter() - started
    print(f"{len(hashes)} episodes in {seconds:.0f} s")
    if args.write:
        args.write.write_text(json.dumps(hashes, indent=0, sort_keys=True))
        return 0
    if args.check:
        return compare(json.loads(args.check.read_text()), hashes)
    for key, value in hashes.items():
        print(f"{value['hash']}  {value['status']:11s} {value['path_length']:9.3f}  {key}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
