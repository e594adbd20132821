"""Median wall time per call of ``Lidar.scan`` on random scenes and on a grid map.

Scenes are built so that the work is real: every obstacle lies within (or straddles) the
sensor range, the origin is clear of all of them, and about half the beams hit something.
The grid case casts 120 beams of 8 cells on the MovingAI ``maze512-1-0`` map (from
``../shared/data``, skipped when absent) from free cells, as the simulator does on that map.
Run: ``.venv/bin/python benchmarks/lidar_speed.py [--repeat N]``.
"""

from __future__ import annotations

import argparse
import math
import time
from pathlib import Path

import numpy as np

from wolfnav.sensing import Lidar
from wolfnav.world.maps import read_movingai_map

MAZE = (
    Path(__file__).resolve().parents[1] / ".." / "shared" / "data" / "movingai" / "maze"
) / "maze512-1-0.map"

MAX_RANGE = 6.0


def scene(
    n_circles: int, n_segments: int, rng: np.random.Generator, spread: float = MAX_RANGE
) -> tuple[np.ndarray, np.ndarray]:
    """Circles and segments scattered within ``spread`` of the origin, none touching it.

    With the default spread every obstacle is within sensor range (the worst case: no
    segment can be culled); a larger spread is a map the robot sees only part of.
    """
    rad = rng.uniform(0.2, 1.0, n_circles)
    dist = rng.uniform(rad + 0.5, MAX_RANGE, n_circles)
    ang = rng.uniform(-math.pi, math.pi, n_circles)
    circles = np.column_stack((dist * np.cos(ang), dist * np.sin(ang), rad))
    mid_d = rng.uniform(1.5, spread, n_segments)
    mid_a = rng.uniform(-math.pi, math.pi, n_segments)
    half = rng.uniform(0.2, 1.0, n_segments)
    tilt = rng.uniform(-math.pi, math.pi, n_segments)
    mx, my = mid_d * np.cos(mid_a), mid_d * np.sin(mid_a)
    dx, dy = half * np.cos(tilt), half * np.sin(tilt)
    segments = np.column_stack((mx - dx, my - dy, mx + dx, my + dy))
    return circles, segments


def timings_us(fn, repeat: int, number: int) -> tuple[float, float]:
    """(median, min) over ``repeat`` batches of ``number`` calls, in microseconds per call.

    Short batches and the minimum show the cost without other processes' interference;
    the median is the figure to quote on a quiet machine.
    """
    fn()
    times = []
    for _ in range(repeat):
        t0 = time.perf_counter()
        for _ in range(number):
            fn()
        times.append((time.perf_counter() - t0) / number)
    return float(np.median(times) * 1e6), float(np.min(times) * 1e6)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeat", type=int, default=200, help="batches (median taken)")
    parser.add_argument("--number", type=int, default=50, help="calls per batch")
    args = parser.parse_args()
    rng = np.random.default_rng(0)
    two = np.ones(2)
    med, best = timings_us(lambda: two * two, args.repeat, args.number)
    print(f"calibration: one small NumPy ufunc call  median {med:.2f} us  min {best:.2f} us")
    cases = ((120, 40, 4, MAX_RANGE), (360, 400, 20, MAX_RANGE), (360, 400, 20, 30.0))
    for beams, n_seg, n_circ, spread in cases:
        circles, segments = scene(n_circ, n_seg, rng, spread)
        lidar = Lidar(MAX_RANGE, 2 * math.pi, beams)
        pose = np.array([0.0, 0.0, 0.3])
        ranges = np.asarray(lidar.scan(pose, circles, segments).ranges)
        scan = timings_us(
            lambda p=pose, c=circles, s=segments, li=lidar: li.scan(p, c, s),
            args.repeat,
            args.number,
        )
        hit = float(np.mean(ranges < MAX_RANGE))
        print(
            f"beams={beams:4d} segments={n_seg:4d} (within {spread:4.1f} m) circles={n_circ:3d} "
            f"hit_fraction={hit:.2f}  "
            f"Lidar.scan median {scan[0]:7.1f} us (min {scan[1]:7.1f})"
        )
    grid_case(args.repeat, args.number, rng)


def grid_case(repeat: int, number: int, rng: np.random.Generator) -> None:
    """120 beams of 8 cells on maze512-1-0, each batch from another free cell."""
    if not MAZE.is_file():
        print(f"grid: {MAZE} not found, skipped")
        return
    grid = read_movingai_map(MAZE)
    free = np.argwhere(~grid.occupied)
    cells = free[rng.integers(len(free), size=64)]
    points = grid.center_of(cells[:, 0], cells[:, 1]) + rng.uniform(-0.3, 0.3, (64, 2))
    reach = 8.0 * grid.resolution
    lidar = Lidar(reach, 2 * math.pi, 120)
    x0, y0, x1, y1 = grid.bounds
    walls = np.array([[x0, y0, x1, y0], [x1, y0, x1, y1], [x1, y1, x0, y1], [x0, y1, x0, y0]])
    state = {"i": 0}

    def next_point() -> np.ndarray:
        state["i"] = (state["i"] + 1) % len(points)
        return points[state["i"]]

    scan = timings_us(
        lambda: lidar.scan(np.append(next_point(), 0.3), np.empty((0, 3)), walls, grid=grid),
        repeat,
        number,
    )
    ranges = np.array(
        [lidar.scan(np.append(p, 0.3), np.empty((0, 3)), walls, grid=grid).ranges for p in points]
    )
    print(
        f"grid maze512-1-0 beams= 120 range=8 cells hit_fraction={np.mean(ranges < reach):.2f}  "
        f"Lidar.scan(+4 walls, grid) median {scan[0]:7.1f} us (min {scan[1]:7.1f})"
    )


if __name__ == "__main__":
    main()
