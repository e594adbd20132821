"""One tracker update as a compiled loop (see :mod:`wolfnav._jit`).

:func:`track_loops` is the arithmetic of
:meth:`wolfnav.sensing.tracking.MotionTracker.update` after the hit cells are known
(clusters as :func:`~wolfnav.sensing.tracking.cluster_hits` forms them, suspicious hits,
centroids summed in hit order as ``numpy.bincount`` does, matching to the previous
clusters, smoothed velocities, the moving test), operation for operation and in the same
order; :data:`TRACK` is it compiled, or ``None`` without Numba. Whether the first and last
hits of a full circle are close enough to join is passed in (``math.dist``, whose rounding
a loop would not reproduce).
"""

from __future__ import annotations

import math

import numpy as np

from wolfnav._jit import kernel


def track_loops(
    hits: np.ndarray,
    points: np.ndarray,
    row: np.ndarray,
    col: np.ndarray,
    void: np.ndarray,
    appeared: np.ndarray,
    seen_free: np.ndarray,
    evidence: np.ndarray,
    prev_centroids: np.ndarray,
    prev_velocities: np.ndarray,
    prev_moving: np.ndarray,
    dt: float,
    prm: np.ndarray,
    join_ends: bool,
    static: np.ndarray,
    labels: np.ndarray,
    centroids: np.ndarray,
    velocities: np.ndarray,
    moving: np.ndarray,
    moving_hit: np.ndarray,
) -> int:
    """Classify the ``h`` hits of one scan; returns the number of clusters ``k``.

    ``hits`` (b,) marks the beams with a hit and ``points`` (h, 2) their hit points; ``row``,
    ``col``, ``void`` are the memory's hit cells; ``dt`` is the time since the previous
    scan, or a number <= 0 when there is nothing to match with; ``prm`` holds ``gap``,
    ``max_speed``, ``smoothing``, ``min_speed``; ``join_ends``: the scan is a full circle
    whose first and last hits lie within ``gap``. Writes ``static`` (b,), ``labels`` (h,)
    and the first ``k`` rows of ``centroids``, ``velocities`` (h, 2) and ``moving`` (h,), and
    ``moving_hit`` (h,): the hits of moving clusters.
    """
    gap, max_speed, smoothing, min_speed = prm[0], prm[1], prm[2], prm[3]
    n_beams = hits.shape[0]
    h = points.shape[0]
    beam = np.empty(h, dtype=np.intp)
    j = 0
    for b in range(n_beams):
        static[b] = hits[b]
        if hits[b]:
            beam[j] = b
            j += 1
    labels[0] = 0
    for i in range(1, h):
        dx = points[i, 0] - points[i - 1, 0]
        dy = points[i, 1] - points[i - 1, 1]
        cut = (beam[i] - beam[i - 1] > 1) or (math.sqrt(dx * dx + dy * dy) > gap)
        labels[i] = labels[i - 1] + (1 if cut else 0)
    last = labels[h - 1]
    if last > 0 and join_ends and beam[0] == 0 and beam[h - 1] == n_beams - 1:
        for i in range(h):
            if labels[i] == last:
                labels[i] = 0
    k = 0
    for i in range(h):
        k = max(k, labels[i] + 1)
    count = np.zeros(k, dtype=np.intp)
    suspicious = np.zeros(k)
    sum_x = np.zeros(k)
    sum_y = np.zeros(k)
    for i in range(h):
        c = labels[i]
        count[c] += 1
        r, q = row[i], col[i]
        if not void[i] and (appeared[r, q] or (seen_free[r, q] and evidence[r, q] == 0)):
            suspicious[c] += 1.0
        sum_x[c] += points[i, 0]
        sum_y[c] += points[i, 1]
    m = prev_centroids.shape[0]
    for c in range(k):
        centroids[c, 0] = sum_x[c] / count[c]
        centroids[c, 1] = sum_y[c] / count[c]
        velocities[c, 0] = 0.0
        velocities[c, 1] = 0.0
        was_moving = False
        if dt > 0 and m > 0:
            nearest = 0
            best = math.inf
            for p in range(m):
                px = prev_centroids[p, 0] + prev_velocities[p, 0] * dt
                py = prev_centroids[p, 1] + prev_velocities[p, 1] * dt
                dx = centroids[c, 0] - px
                dy = centroids[c, 1] - py
                d = math.sqrt(dx * dx + dy * dy)
                if d != d:  # numpy.argmin stops at the first NaN
                    nearest = p
                    best = d
                    break
                if p == 0 or d < best:
                    nearest = p
                    best = d
            if best <= max_speed * dt + gap:
                raw_x = (centroids[c, 0] - prev_centroids[nearest, 0]) / dt
                raw_y = (centroids[c, 1] - prev_centroids[nearest, 1]) / dt
                velocities[c, 0] = smoothing * raw_x + (1 - smoothing) * prev_velocities[nearest, 0]
                velocities[c, 1] = smoothing * raw_y + (1 - smoothing) * prev_velocities[nearest, 1]
                was_moving = prev_moving[nearest]
        vx, vy = velocities[c, 0], velocities[c, 1]
        speed = math.sqrt(vx * vx + vy * vy)
        moving[c] = (suspicious[c] / count[c] >= 0.5 or was_moving) and speed >= min_speed
    for i in range(h):
        moving_hit[i] = moving[labels[i]]
        if moving_hit[i]:
            static[beam[i]] = False
    return k


TRACK = kernel(track_loops)
