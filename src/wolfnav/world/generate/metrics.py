"""The BARN difficulty metrics of a world (Perille, Truong, Xiao and Stone, "Benchmarking
Metric Ground Navigation", SSRR 2020), measured along a shortest path of the robot's
configuration space, in metres.

BARN computes them on its occupancy grid in cells; here the grid is the generators' raster
(:mod:`wolfnav.world.generate.raster`) and a cell is "blocked" where the robot's centre
cannot be (configuration-space obstacle), so every number is in metres and comparable
across families:

* ``closest_obstacle``: mean clearance of the robot's disc along the path (centre
  clearance minus the radius);
* ``visibility``: mean over the path of the mean free run along the 8 grid directions;
* ``dispersion``: mean over the path of the number of switches between "blocked within
  ``dispersion_radius``" and "open" around 16 directions (BARN's count of openings);
* ``characteristic_dimension``: mean over the path of the narrowest free chord through the
  point along 4 axes (horizontal, vertical, both diagonals);
* ``tortuosity``: path length over the straight start-goal distance.
"""

from __future__ import annotations

import math

import numpy as np

from wolfnav.world.generate.raster import Raster

__all__ = ["METRICS", "difficulty"]

METRICS = (
    "closest_obstacle",
    "visibility",
    "dispersion",
    "characteristic_dimension",
    "tortuosity",
)
_EIGHT = ((0, 1), (1, 1), (1, 0), (1, -1), (0, -1), (-1, -1), (-1, 0), (-1, 1))
# The 16 directions of BARN's dispersion, in order around the circle.
_SIXTEEN = (
    (0, 1), (1, 2), (1, 1), (2, 1), (1, 0), (2, -1), (1, -1), (1, -2),
    (0, -1), (-1, -2), (-1, -1), (-2, -1), (-1, 0), (-2, 1), (-1, 1), (-1, 2),
)  # fmt: skip
_SAMPLES = 300


def _runs(
    blocked: np.ndarray, rows: np.ndarray, cols: np.ndarray, steps: np.ndarray, limit: int
) -> np.ndarray:
    """For each point and direction (n, d): the number of unblocked steps (of ``steps``
    (d, 2) cells) before the first blocked cell or the grid's edge, at most ``limit``."""
    n_rows, n_cols = blocked.shape
    run = np.zeros((rows.size, steps.shape[0]), dtype=np.int64)
    alive = np.ones_like(run, dtype=bool)
    for k in range(1, limit + 1):
        r = rows[:, None] + k * steps[None, :, 0]
        c = cols[:, None] + k * steps[None, :, 1]
        inside = (r >= 0) & (r < n_rows) & (c >= 0) & (c < n_cols)
        hit = np.ones_like(alive)
        hit[inside] = blocked[r[inside], c[inside]]
        alive &= ~hit
        run += alive
        if not alive.any():
            break
    return run


def difficulty(raster: Raster, path: np.ndarray, dispersion_radius: float) -> dict[str, float]:
    """The metrics of :data:`METRICS` along ``path`` (k, 2), a shortest path on ``raster``
    (NaN for all of them without a path)."""
    if path.shape[0] < 2:
        return dict.fromkeys(METRICS, math.nan)
    h = raster.h
    length = float(np.hypot(*np.diff(path, axis=0).T).sum())
    chord = float(math.hypot(*(path[-1] - path[0])))
    pick = np.unique(np.linspace(0, path.shape[0] - 1, min(_SAMPLES, path.shape[0])).astype(int))
    cells = np.array([raster.cell_of(p) for p in path[pick]])
    rows, cols = cells[:, 0], cells[:, 1]
    blocked = ~raster.free
    limit = max(blocked.shape)
    eight = np.array(_EIGHT)
    unit = np.hypot(eight[:, 0], eight[:, 1]) * h
    runs = _runs(blocked, rows, cols, eight, limit)
    visibility = float((runs * unit).mean())
    axes = runs[:, :4] + runs[:, 4:]  # opposite directions: 0 with 4, 1 with 5, ...
    chords = (axes + 1) * unit[:4]
    characteristic = float(chords.min(axis=1).mean())
    sixteen = np.array(_SIXTEEN)
    span = np.hypot(sixteen[:, 0], sixteen[:, 1]) * h
    reach = np.maximum(1, np.floor(dispersion_radius / span)).astype(int)
    near = np.zeros((rows.size, sixteen.shape[0]), dtype=bool)
    for d in range(sixteen.shape[0]):
        run = _runs(blocked, rows, cols, sixteen[d : d + 1], int(reach[d]))[:, 0]
        near[:, d] = run < reach[d]
    switches = (near != np.roll(near, 1, axis=1)).sum(axis=1)
    clearance = raster.clearance[rows, cols] - raster.radius
    return {
        "closest_obstacle": float(clearance.mean()),
        "visibility": visibility,
        "dispersion": float(switches.mean()),
        "characteristic_dimension": characteristic,
        "tortuosity": length / chord if chord > 0 else math.nan,
    }
