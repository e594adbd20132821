"""Telling moving obstacles from static ones across scans, and estimating their velocity.

The scan's hits are split into clusters (runs of neighbouring beams whose hit points lie
close together). A hit is *suspicious* when it lands in a cell that earlier beams crossed
and found free: something arrived where there was nothing (the memory remembers which
occupied cells appeared in seen-free space). A cluster is matched to the nearest cluster
of the previous scan (gated by a maximum obstacle speed); its centroid displacement gives
a velocity, smoothed over scans.
A cluster is moving when it is mostly suspicious (or was moving before) and its smoothed
speed is above a threshold. Moving hits are kept out of the static memory and handed to
the planner with their velocities, so it can predict where they will be.
"""

from __future__ import annotations

import math
from typing import NamedTuple

import numpy as np

from wolfnav._jit import jit
from wolfnav.sensing.evidence import hit_cells
from wolfnav.sensing.lidar import Scan
from wolfnav.sensing.memory import OccupancyMemory
from wolfnav.world.geometry import segment_gap2

__all__ = ["MotionTracker", "TrackedScan", "cluster_hits"]


@jit
def cluster_labels(
    hits: np.ndarray, points: np.ndarray, gap: float, full_circle: bool, labels: np.ndarray
) -> int:
    """Write to ``labels`` (h,) the cluster of each hit ``points[i]`` (of the beams ``hits``,
    in beam order) and return the number of clusters: a cluster is a run of neighbouring
    beams whose hit points are at most ``gap`` apart; on a ``full_circle`` the run through
    the last beam continues into the first."""
    h = points.shape[0]
    if h == 0:
        return 0
    labels[0] = 0
    prev = -1
    first = -1
    i = 0
    for b in range(hits.shape[0]):
        if not hits[b]:
            continue
        if i == 0:
            first = b
        else:
            dx = points[i, 0] - points[i - 1, 0]
            dy = points[i, 1] - points[i - 1, 1]
            cut = b - prev > 1 or math.sqrt(dx * dx + dy * dy) > gap
            labels[i] = labels[i - 1] + (1 if cut else 0)
        prev = b
        i += 1
    last = labels[h - 1]
    if last > 0 and full_circle and first == 0 and prev == hits.shape[0] - 1:
        dx = points[h - 1, 0] - points[0, 0]
        dy = points[h - 1, 1] - points[0, 1]
        if math.sqrt(dx * dx + dy * dy) <= gap:
            for i in range(h):
                if labels[i] == last:
                    labels[i] = 0
            return last
    return last + 1


@jit
def _inside(x: float, y: float, walls: tuple[float, float, float, float, float]) -> bool:
    """Whether the point (x, y) lies off the arena's walls (farther than their tolerance)."""
    xmin, ymin, xmax, ymax, tol = walls
    return x - xmin > tol and xmax - x > tol and y - ymin > tol and ymax - y > tol


@jit
def _spans(labels: np.ndarray, k: int) -> np.ndarray:
    """The first and one past the last index of each of the ``k`` clusters in ``labels``,
    (k, 2): a cluster is a run of beams (the one through the last beam of a full circle
    also holds the first run, so its span is the whole scan)."""
    spans = np.empty((k, 2), dtype=np.intp)
    spans[:, 0] = labels.shape[0]
    spans[:, 1] = 0
    for j in range(labels.shape[0]):
        c = labels[j]
        spans[c, 0] = min(spans[c, 0], j)
        spans[c, 1] = max(spans[c, 1], j + 1)
    return spans


@jit
def _on_surface(
    x: float, y: float, points: np.ndarray, labels: np.ndarray, span: np.ndarray, tol: float
) -> bool:
    """Whether the point (x, y) lies within ``tol`` of the surface that a cluster of a scan
    traced: the polyline through its hits ``points`` (``labels`` their clusters, in beam
    order; ``span`` the cluster's :func:`_spans` row, whose first hit is the cluster's)."""
    tol2 = tol * tol
    cluster = labels[span[0]]
    last = -1
    for j in range(span[0], span[1]):
        if labels[j] != cluster:
            continue
        bx, by = points[j, 0], points[j, 1]
        ax, ay = (bx, by) if last < 0 else (points[last, 0], points[last, 1])
        if segment_gap2(x, y, ax, ay, bx, by) <= tol2:
            return True
        last = j
    return False


@jit
def track(
    hits: np.ndarray,
    points: np.ndarray,
    dirs: np.ndarray,
    full_circle: bool,
    grids: tuple[np.ndarray, np.ndarray, np.ndarray],
    hit_prm: tuple[float, float, float, float, float, float],
    aligned: bool,
    previous: tuple[np.ndarray, np.ndarray, np.ndarray],
    previous_hits: tuple[np.ndarray, np.ndarray],
    dt: float,
    prm: tuple[float, float, float, float],
    walls: tuple[float, float, float, float, float],
) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """Classify the hits ``points`` (h, 2) of one scan (beams ``hits``, directions ``dirs``).

    ``grids`` = the memory's (evidence, seen_free, appeared), ``hit_prm`` and ``aligned`` as
    :func:`~wolfnav.sensing.evidence.hit_cells` takes them; ``previous`` = the last scan's
    cluster centroids, velocities and moving flags, ``previous_hits`` its hit points and their
    cluster labels; ``dt`` the time since it (≤ 0: nothing to match); ``prm`` = (gap,
    max_speed, smoothing, min_speed); ``walls`` = the arena's bounds (xmin, ymin, xmax,
    ymax) and a tolerance (the range noise's doubt): a hit that close to them is on the
    arena's wall, static and known, and neither makes its cluster suspicious nor moves its
    centroid (the visible stretch of a boundary wall slides along it as the robot drives,
    and its hits fall in cells beams had crossed: whole boundary walls were tracked as
    moving at up to 1.8 m/s). A matched cluster most of whose hits lie within half a
    minimum-speed step (plus that doubt) of the surface its match traced is still.
    Returns the static flags (b,), this scan's centroids, velocities, moving flags and hit
    labels, and the moving hits' points and their cluster's velocities.
    """
    gap, max_speed, smoothing, min_speed = prm
    evidence, seen_free, appeared = grids
    prev_centroids, prev_velocities, prev_moving = previous
    prev_points, prev_labels = previous_hits
    h = points.shape[0]
    rows = np.empty(h, dtype=np.intp)
    cols = np.empty(h, dtype=np.intp)
    void = np.empty(h, dtype=np.bool_)
    hit_cells(points, hits, dirs, hit_prm, aligned, evidence.shape, rows, cols, void)
    labels = np.empty(h, dtype=np.intp)
    k = cluster_labels(hits, points, gap, full_circle, labels)
    count = np.zeros(k, dtype=np.intp)
    suspicious = np.zeros(k)
    centroids = np.zeros((k, 2))
    xmin, ymin, xmax, ymax, tol = walls
    still = 0.5 * min_speed * max(dt, 0.0) + tol
    for i in range(h):
        x, y = points[i, 0], points[i, 1]
        if x - xmin <= tol or xmax - x <= tol or y - ymin <= tol or ymax - y <= tol:
            continue
        c = labels[i]
        count[c] += 1
        r, q = rows[i], cols[i]
        # Something arrived where beams had found nothing.
        if not void[i] and (appeared[r, q] or (seen_free[r, q] and evidence[r, q] == 0)):
            suspicious[c] += 1.0
        centroids[c, 0] += points[i, 0]
        centroids[c, 1] += points[i, 1]
    velocities = np.zeros((k, 2))
    moving = np.empty(k, dtype=np.bool_)
    m = prev_centroids.shape[0]
    spans = _spans(labels, k)
    prev_spans = _spans(prev_labels, m)
    for c in range(k):
        if count[c] == 0:  # the arena's wall alone
            moving[c] = False
            continue
        centroids[c, 0] /= count[c]
        centroids[c, 1] /= count[c]
        was_moving = False
        if dt > 0 and m > 0:
            nearest = 0
            best = math.inf
            for p in range(m):  # the nearest predicted centroid of the previous scan
                dx = centroids[c, 0] - (prev_centroids[p, 0] + prev_velocities[p, 0] * dt)
                dy = centroids[c, 1] - (prev_centroids[p, 1] + prev_velocities[p, 1] * dt)
                d = math.sqrt(dx * dx + dy * dy)
                if p == 0 or d < best:
                    nearest, best = p, d
            if best <= max_speed * dt + gap:
                # Most hits on the surface its match traced one scan ago: a static surface
                # whose visible stretch changed, not a mover (its centroid slides as the
                # robot drives; walls were tracked at up to 7 m/s).
                on = 0
                for i in range(spans[c, 0], spans[c, 1]):
                    if labels[i] == c and _on_surface(
                        points[i, 0],
                        points[i, 1],
                        prev_points,
                        prev_labels,
                        prev_spans[nearest],
                        still,
                    ):
                        on += 1
                keeps = 2 * on >= count[c]
                for a in range(2):
                    raw = 0.0 if keeps else (centroids[c, a] - prev_centroids[nearest, a]) / dt
                    velocities[c, a] = (
                        smoothing * raw + (1 - smoothing) * prev_velocities[nearest, a]
                    )
                was_moving = prev_moving[nearest] and not keeps
        vx, vy = velocities[c, 0], velocities[c, 1]
        speed = math.sqrt(vx * vx + vy * vy)
        moving[c] = (suspicious[c] / count[c] >= 0.5 or was_moving) and speed >= min_speed
    static = hits.copy()
    n_moving = 0
    for i in range(h):
        n_moving += moving[labels[i]] and _inside(points[i, 0], points[i, 1], walls)
    moving_points = np.empty((n_moving, 2))
    moving_velocities = np.empty((n_moving, 2))
    i = 0
    n = 0
    for b in range(hits.shape[0]):
        if not hits[b]:
            continue
        c = labels[i]
        if moving[c] and _inside(points[i, 0], points[i, 1], walls):
            static[b] = False
            moving_points[n, 0], moving_points[n, 1] = points[i, 0], points[i, 1]
            moving_velocities[n, 0], moving_velocities[n, 1] = velocities[c, 0], velocities[c, 1]
            n += 1
        i += 1
    return static, centroids, velocities, moving, labels, moving_points, moving_velocities


class TrackedScan(NamedTuple):
    """A scan split into static hits and moving points with their estimated velocities."""

    static: np.ndarray
    moving_points: np.ndarray
    moving_velocities: np.ndarray


class MotionTracker:
    """Cluster-level tracker of moving obstacles from consecutive scans.

    Parameters: ``gap`` (m) splits clusters; ``max_speed`` (m/s) gates matches between
    scans; ``min_speed`` (m/s) is the speed above which a suspicious cluster counts as
    moving; ``smoothing`` in (0, 1] weighs the newest velocity in the running estimate;
    ``bounds`` (xmin, ymin, xmax, ymax) are the arena's walls, whose hits (within
    ``wall_tolerance``) are static.
    """

    def __init__(
        self,
        gap: float = 0.6,
        max_speed: float = 4.0,
        min_speed: float = 0.15,
        smoothing: float = 0.5,
        bounds: tuple[float, float, float, float] | None = None,
        wall_tolerance: float = 0.0,
    ) -> None:
        self.gap = float(gap)
        self.max_speed = float(max_speed)
        self.min_speed = float(min_speed)
        self.smoothing = float(smoothing)
        inf = math.inf
        xmin, ymin, xmax, ymax = (-inf, -inf, inf, inf) if bounds is None else bounds
        self._walls = (float(xmin), float(ymin), float(xmax), float(ymax), float(wall_tolerance))
        self.reset()

    def reset(self) -> None:
        """Forget every track."""
        self._centroids = np.empty((0, 2))
        self._velocities = np.empty((0, 2))
        self._moving = np.empty(0, dtype=bool)
        none = np.empty((0, 2))
        none.setflags(write=False)  # as a scan's points are: one compiled signature
        self._hits = (none, np.empty(0, dtype=np.intp))
        self._time: float | None = None

    def update(self, scan: Scan, memory: OccupancyMemory, time: float) -> TrackedScan:
        """Classify the hits of ``scan`` (before it is folded into ``memory``)."""
        dt = -1.0 if self._time is None else time - self._time
        points = scan.points()
        static, *tracks, labels, moving_points, moving_velocities = track(
            scan.hits,
            points,
            scan.directions,
            scan.full_circle,
            (memory.evidence, memory.seen_free, memory.appeared),
            memory._hit_prm,
            memory.aligned,
            (self._centroids, self._velocities, self._moving),
            self._hits,
            dt,
            (self.gap, self.max_speed, self.smoothing, self.min_speed),
            self._walls,
        )
        self._centroids, self._velocities, self._moving = tracks
        self._hits = (points, labels)
        self._time = time
        return TrackedScan(static, moving_points, moving_velocities)

    def update_and_fold(self, scan: Scan, memory: OccupancyMemory, time: float) -> TrackedScan:
        """:meth:`update`, then ``memory.update(scan, static)`` with the static hits: what
        the planners do with every scan."""
        tracked = self.update(scan, memory, time)
        memory.update(scan, tracked.static)
        return tracked


def cluster_hits(scan: Scan, gap: float) -> tuple[np.ndarray, np.ndarray]:
    """The hit beams of ``scan`` and their cluster labels ``0 .. k-1`` (in beam order).

    A cluster is a run of neighbouring beams whose hit points are at most ``gap`` apart; on
    a full circle the run through the last beam continues into the first.
    """
    points = scan.points()
    labels = np.empty(points.shape[0], dtype=np.intp)
    cluster_labels(scan.hits, points, float(gap), scan.full_circle, labels)
    return np.flatnonzero(scan.hits), labels
