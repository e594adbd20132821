"""Ray casting against an occupancy grid, as compiled loops.

A beam's range is the distance to the first point of the *closed* occupied squares it meets
(the outside of the grid counts as occupied), the same as intersecting the ray with
``grid.blocked_geometry()``. Each beam walks its crossings with the vertical grid lines and,
separately, with the horizontal ones, in order; at a crossing the two cells on either side of
the crossed line are looked up, or all four when the crossing is a lattice point (within
``1e-9`` cell), and the first crossing that touches an occupied cell ends the walk. The
nearer of the two walks' ends is the range. Consequences: a beam running exactly along a
cell edge hits where it first touches an occupied cell, and a beam through the shared corner
of two diagonally touching occupied cells hits at that corner (MovingAI forbids cutting such
a corner and so does the oracle). An origin on or inside an occupied cell gives 0 on every
beam.
"""

from __future__ import annotations

import math

import numpy as np
from numpy.typing import ArrayLike, NDArray

from wolfnav._jit import jit
from wolfnav.errors import ParameterError
from wolfnav.sensing.rays import ray_inputs
from wolfnav.world.maps.grid import OccupancyGrid

__all__ = ["cast_grid", "cast_rays_grid"]

LATTICE_TOL = 1e-9


@jit
def _first_crossing(
    u: float,
    v: float,
    du: float,
    dv: float,
    reach: float,
    padded: np.ndarray,
    along_rows: bool,
) -> float:
    """Parameter of the beam's first crossing of a line ``u = const`` that touches an
    occupied cell, or inf. The beam starts at ``(u, v)`` (cell units) along the unit
    ``(du, dv)``; ``padded`` is the occupancy with an occupied ring; ``along_rows``: ``u`` is
    the row coordinate (the horizontal lines), else the column."""
    if du == 0.0:
        return math.inf
    ahead = du > 0.0
    first = math.floor(u) + 1.0 if ahead else math.ceil(u) - 1.0
    inv = 1.0 / du
    t0 = (first - u) * inv
    step = abs(inv)
    k = 0
    while True:
        t = t0 + k * step
        if not t <= reach:
            return math.inf
        line = int(first) + (k if ahead else -k)  # the padded cells line and line + 1
        across = (v + 1.0) + t * dv
        cell = math.floor(across)
        frac = across - cell
        lo = int(cell)
        hi = lo
        if frac < LATTICE_TOL:
            lo -= 1
        elif frac > 1.0 - LATTICE_TOL:
            hi += 1
        for c in range(lo, hi + 1):
            if along_rows:
                touch = padded[line, c] or padded[line + 1, c]
            else:
                touch = padded[c, line] or padded[c, line + 1]
            if touch:
                return t
        k += 1


@jit
def cast_grid(
    origin: np.ndarray,
    dirs: np.ndarray,
    max_range: float,
    padded: np.ndarray,
    grid_origin: np.ndarray,
    resolution: float,
    ranges: np.ndarray,
) -> None:
    """Write to ``ranges`` (b,) the range along each unit direction ``dirs[:, i]`` (2, b) from
    ``origin`` (world frame) to the first occupied cell of ``padded`` (the grid with an
    occupied ring, its lower-left corner at ``grid_origin``), at most ``max_range``."""
    h, w = padded.shape[0] - 2, padded.shape[1] - 2
    ox = (origin[0] - grid_origin[0]) / resolution
    oy = (origin[1] - grid_origin[1]) / resolution
    c0, c1 = math.floor(ox - LATTICE_TOL) + 1, math.floor(ox + LATTICE_TOL) + 1
    r0, r1 = math.floor(oy - LATTICE_TOL) + 1, math.floor(oy + LATTICE_TOL) + 1
    inside = c0 >= 1 and r0 >= 1 and c1 <= w and r1 <= h
    if not inside or padded[r0, c0] or padded[r0, c1] or padded[r1, c0] or padded[r1, c1]:
        ranges[:] = 0.0
        return
    for i in range(dirs.shape[1]):
        dx, dy = dirs[0, i], dirs[1, i]
        exit_x = (w - ox) / dx if dx > 0.0 else (-ox / dx if dx < 0.0 else math.inf)
        exit_y = (h - oy) / dy if dy > 0.0 else (-oy / dy if dy < 0.0 else math.inf)
        # The box exit, a hair beyond so that the crossing of the boundary line itself counts.
        reach = min(exit_x, exit_y) * (1.0 + 1e-12) + 1e-12
        reach = min(reach, max_range / resolution)
        t = math.inf
        for axis in range(2):  # the vertical lines, then the horizontal ones
            u, v, du, dv = (ox, oy, dx, dy) if axis == 0 else (oy, ox, dy, dx)
            t = min(t, _first_crossing(u, v, du, dv, reach, padded, axis == 1))
        ranges[i] = min(t * resolution, max_range)


def cast_rays_grid(
    origin: ArrayLike, angles: ArrayLike, max_range: float, grid: OccupancyGrid
) -> NDArray[np.float64]:
    """Range (b,) along each world-frame beam angle to the first occupied cell of ``grid``.

    Cells are closed squares and the grid's outside is occupied; a beam that meets nothing
    within ``max_range`` returns exactly ``max_range``; an origin on or inside an occupied cell
    (or off the grid) gives 0 everywhere. Exact up to the ``1e-9`` cell tolerance of the module
    docstring (corner and edge rule there).
    """
    if not isinstance(grid, OccupancyGrid):
        raise ParameterError(f"grid must be an OccupancyGrid, got {type(grid).__name__}")
    o, dirs, r = ray_inputs(origin, angles, max_range)
    ranges = np.empty(dirs.shape[1])
    cast_grid(o, dirs, r, grid.padded, np.array(grid.origin), grid.resolution, ranges)
    return ranges
