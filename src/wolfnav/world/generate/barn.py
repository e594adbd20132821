"""The ``barn`` family: the cellular-automaton worlds of the BARN dataset (Perille, Truong,
Xiao and Stone, "Benchmarking Metric Ground Navigation", SSRR 2020), as obstacle
rectangles.

BARN fills each cell of a grid with a drawn probability, then smooths it a drawn number of
times: a cell with at least 5 filled neighbours (of 8) fills, one with at most 1 empties,
and the rows beyond the top and bottom count as filled (they are walls). The robot crosses
the field from a free strip on one side to a free strip on the other. Here the grid's
filled cells become rectangles (runs of a row merged with identical runs of the next
rows), and the world's walls close the top and bottom; BARN's regeneration of worlds
without a path is the generator's retry (:func:`wolfnav.world.generate.generate`).
"""

from __future__ import annotations

from typing import Any

import numpy as np
from scipy import ndimage

from wolfnav.world.generate.build import DIGITS, Layout, box
from wolfnav.world.geometry import Shape

__all__ = ["barn", "cellular_grid", "grid_rectangles"]

_NEIGHBOURS = np.array([[1, 1, 1], [1, 0, 1], [1, 1, 1]])


def cellular_grid(rng: np.random.Generator, n: int, fill: float, smooth: int) -> np.ndarray:
    """BARN's occupancy (n, n), row 0 at the bottom: a random fill, then ``smooth`` rounds."""
    grid = (rng.random((n, n)) < fill).astype(np.int64)
    for _ in range(smooth):
        padded = np.pad(grid, ((1, 1), (0, 0)), constant_values=1)
        count = ndimage.convolve(padded, _NEIGHBOURS, mode="constant", cval=0)[1:-1]
        grid = np.where(count >= 5, 1, np.where(count <= 1, 0, grid))
    return grid.astype(bool)


def grid_rectangles(grid: np.ndarray) -> list[tuple[int, int, int, int]]:
    """Filled cells as rectangles ``(row0, col0, row1, col1)`` (ends exclusive): the runs of
    each row, each merged with the same run of the rows above it."""
    done: list[tuple[int, int, int, int]] = []
    open_runs: dict[tuple[int, int], int] = {}
    for r in range(grid.shape[0] + 1):
        runs: set[tuple[int, int]] = set()
        if r < grid.shape[0]:
            row = np.concatenate([[False], grid[r], [False]]).astype(np.int8)
            edges = np.flatnonzero(np.diff(row))
            runs = {(int(a), int(b)) for a, b in zip(edges[::2], edges[1::2], strict=False)}
        for run, first in list(open_runs.items()):
            if run not in runs:
                done.append((first, run[0], r, run[1]))
                del open_runs[run]
        for run in runs:
            open_runs.setdefault(run, r)
    return sorted(done)


def barn(rng: np.random.Generator, radius: float, size: float, opts: dict[str, Any]) -> Layout:
    """One BARN field between two free strips; start in the left strip, goal in the right."""
    n, cell, margin = int(opts["cells"]), float(opts["cell"]), float(opts["margin"])
    fill = float(rng.uniform(opts["fill_min"], opts["fill_max"]))
    smooth = int(rng.integers(int(opts["smooth_min"]), int(opts["smooth_max"]) + 1))
    grid = cellular_grid(rng, n, fill, smooth)
    field = n * cell
    shapes: list[Shape] = [
        box((margin + c0 * cell, r0 * cell), (margin + c1 * cell, r1 * cell))
        for r0, c0, r1, c1 in grid_rectangles(grid)
    ]
    edge = radius + 0.5
    start = np.round([rng.uniform(edge, margin - edge), rng.uniform(edge, field - edge)], DIGITS)
    goal_x = margin + field + rng.uniform(edge, margin - edge)
    goal = np.round([goal_x, rng.uniform(edge, field - edge)], DIGITS)
    note = f"fill {fill:.2f}, {smooth} smoothing rounds, {int(grid.sum())} filled cells"
    return Layout((0.0, 0.0, field + 2 * margin, field), shapes, start, goal, note)
