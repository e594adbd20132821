"""One scan's tracking and folding as a single compiled call (see :mod:`wolfnav._jit`).

:func:`track_and_fold_loops` runs, in the order the planners call them, the hit cells of
:meth:`~wolfnav.sensing.memory.OccupancyMemory.scan_hit_cells`
(:func:`~wolfnav.sensing.memory_kernel.hit_cells_loops`), the tracker's update
(:func:`~wolfnav.sensing.tracking_kernel.track_loops`), the memory's fold of the static hits
(:func:`~wolfnav.sensing.memory_kernel.fold_scan_loops`) and the stamping of the cells that
became occupied or free (:func:`~wolfnav.sensing.memory_kernel.stamp_loops`): the same loops
on the same arrays, so the same answers, without the Python between them
(:meth:`wolfnav.sensing.tracking.MotionTracker.update_and_fold`). :data:`TRACK_AND_FOLD` is
it compiled, or ``None`` without Numba.
"""

from __future__ import annotations

import numpy as np

from wolfnav._jit import kernel
from wolfnav.sensing.memory_kernel import (
    FOLD_SCAN,
    HIT_CELLS,
    STAMP,
    fold_scan_loops,
    hit_cells_loops,
    stamp_loops,
)
from wolfnav.sensing.tracking_kernel import TRACK, track_loops

# What the loop calls: compiled when it is, plain Python in the tests' loops.
_hit_cells = HIT_CELLS if HIT_CELLS is not None else hit_cells_loops
_track = TRACK if TRACK is not None else track_loops
_fold = FOLD_SCAN if FOLD_SCAN is not None else fold_scan_loops
_stamp = STAMP if STAMP is not None else stamp_loops


def track_and_fold_loops(
    scan: tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray, np.ndarray],
    tracks: tuple[np.ndarray, np.ndarray, np.ndarray],
    dt: float,
    track_prm: np.ndarray,
    join: bool,
    grids: tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray, np.ndarray],
    hit_prm: np.ndarray,
    aligned: bool,
    fold_prm: np.ndarray,
    steps: np.ndarray,
    gain_loss_cap: np.ndarray,
    pad: int,
    stamp: np.ndarray,
) -> tuple:
    """Track and fold one scan.

    ``scan`` = (ranges, hits, directions, points): the beams, their directions ((2, b):
    ``cos``, ``sin``) and the ``h`` hit points (none: the tracker forgets its tracks, as
    its update does); ``tracks`` the previous clusters' centroids, velocities and moving
    flags, ``dt``, ``track_prm`` and ``join`` as :func:`track_loops` takes them;
    ``grids`` = (evidence, seen_free, appeared, points, blocked) the memory's grids
    (``blocked`` its padded counts), updated in place; ``hit_prm``, ``aligned``,
    ``fold_prm``, ``steps``, ``gain_loss_cap``, ``pad`` and ``stamp`` the memory's
    parameters for the loops.

    Returns the static flags (b,), the clusters (their count, centroids, velocities,
    moving flags), the moving hits' points and their cluster's velocities, the cells newly
    blocked by the stamping, the number of cells freed, and how many times the blocked
    grid was stamped (0 to 2). (The hit cells are not returned: boxing arrays for Python
    costs more than :meth:`~wolfnav.sensing.memory.OccupancyMemory.scan_hit_cells` asked
    again, which nothing on the planners' path does.)
    """
    ranges, hits, directions, points = scan
    cos = directions[0]
    sin = directions[1]
    evidence, seen_free, appeared, grid_points, blocked = grids
    height, width = evidence.shape
    h = points.shape[0]
    hit_cos = np.empty(h)
    hit_sin = np.empty(h)
    j = 0
    for b in range(hits.shape[0]):
        if hits[b]:
            hit_cos[j] = cos[b]
            hit_sin[j] = sin[b]
            j += 1
    rows = np.empty(h, dtype=np.intp)
    cols = np.empty(h, dtype=np.intp)
    void = np.empty(h, dtype=np.bool_)
    _hit_cells(points, hit_cos, hit_sin, hit_prm, aligned, height, width, rows, cols, void)

    static = np.empty(hits.shape[0], dtype=np.bool_)
    labels = np.empty(h, dtype=np.intp)
    centroids = np.empty((h, 2))
    velocities = np.empty((h, 2))
    moving = np.empty(h, dtype=np.bool_)
    moving_hit = np.empty(h, dtype=np.bool_)
    prev_centroids, prev_velocities, prev_moving = tracks
    k = 0
    if h == 0:  # no clusters: every track is forgotten
        for b in range(hits.shape[0]):
            static[b] = False
    else:
        k = _track(
            hits,
            points,
            rows,
            cols,
            void,
            appeared,
            seen_free,
            evidence,
            prev_centroids,
            prev_velocities,
            prev_moving,
            dt,
            track_prm,
            join,
            static,
            labels,
            centroids,
            velocities,
            moving,
            moving_hit,
        )
    n_moving = 0
    for i in range(h):
        n_moving += moving_hit[i]
    moving_points = np.empty((n_moving, 2))
    moving_velocities = np.empty((n_moving, 2))
    m = 0
    for i in range(h):
        if moving_hit[i]:
            moving_points[m, 0] = points[i, 0]
            moving_points[m, 1] = points[i, 1]
            moving_velocities[m, 0] = velocities[labels[i], 0]
            moving_velocities[m, 1] = velocities[labels[i], 1]
            m += 1

    added, freed = _fold(
        ranges,
        hits,
        static,
        cos,
        sin,
        fold_prm,
        steps,
        points,
        rows,
        cols,
        void,
        evidence,
        seen_free,
        appeared,
        grid_points,
        gain_loss_cap,
    )
    stamps = 0
    fresh = np.empty(added.shape[0] * stamp.shape[0], dtype=np.intp)
    n_fresh = 0
    if added.shape[0]:
        stamps += 1
        n_fresh = _stamp(added, width, height, pad, stamp, blocked, 1, fresh)
    if freed.shape[0]:
        stamps += 1
        _stamp(freed, width, height, pad, stamp, blocked, -1, fresh[:0])
    return (
        static,
        k,
        centroids[:k].copy(),
        velocities[:k].copy(),
        moving[:k].copy(),
        moving_points,
        moving_velocities,
        fresh[:n_fresh].copy(),
        freed.shape[0],
        stamps,
    )


TRACK_AND_FOLD = kernel(track_and_fold_loops)
