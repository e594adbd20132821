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

from wolfnav.sensing.lidar import Scan
from wolfnav.sensing.memory import OccupancyMemory
from wolfnav.sensing.sense_kernel import TRACK_AND_FOLD
from wolfnav.sensing.tracking_kernel import TRACK


class TrackedScan(NamedTuple):
    """A scan split into static hits and moving points with their estimated velocities."""

    static: np.ndarray
    moving_points: np.ndarray
    moving_velocities: np.ndarray


class MotionTracker:
    """Cluster-level tracker of moving obstacles from consecutive scans.

    Parameters: ``gap`` (m) splits clusters; ``max_speed`` (m/s) gates matches between
    scans; ``min_speed`` (m/s) is the speed above which a suspicious cluster counts as
    moving; ``smoothing`` in (0, 1] weighs the newest velocity in the running estimate.
    """

    def __init__(
        self,
        gap: float = 0.6,
        max_speed: float = 4.0,
        min_speed: float = 0.15,
        smoothing: float = 0.5,
    ) -> None:
        self.gap = float(gap)
        self.max_speed = float(max_speed)
        self.min_speed = float(min_speed)
        self.smoothing = float(smoothing)
        self.reset()

    def reset(self) -> None:
        """Forget every track."""
        self._centroids = np.empty((0, 2))
        self._velocities = np.empty((0, 2))
        self._moving = np.empty(0, dtype=bool)
        self._time: float | None = None

    def update(self, scan: Scan, memory: OccupancyMemory, time: float) -> TrackedScan:
        """Classify the hits of ``scan`` (before it is folded into ``memory``)."""
        if TRACK is not None and scan.points().shape[0]:
            return self._update_compiled(scan, memory, time)
        static = scan.hits.copy()
        beams, labels = cluster_hits(scan, self.gap)
        if beams.size == 0:
            self.reset()
            self._time = time
            return TrackedScan(static, np.empty((0, 2)), np.empty((0, 2)))
        points = scan.points()
        n_clusters = int(labels.max()) + 1

        row, col, void = memory.scan_hit_cells(scan)
        suspicious = ~void & (
            memory.appeared[row, col]
            | (memory.seen_free[row, col] & (memory.evidence[row, col] == 0))
        )
        count = np.bincount(labels, minlength=n_clusters)
        frac = np.bincount(labels, weights=suspicious, minlength=n_clusters) / count
        centroids = np.empty((n_clusters, 2))
        centroids[:, 0] = np.bincount(labels, weights=points[:, 0], minlength=n_clusters)
        centroids[:, 1] = np.bincount(labels, weights=points[:, 1], minlength=n_clusters)
        centroids /= count[:, None]

        velocities = np.zeros((n_clusters, 2))
        was_moving = np.zeros(n_clusters, dtype=bool)
        dt = None if self._time is None else time - self._time
        if dt is not None and dt > 0 and self._centroids.shape[0]:
            predicted = self._centroids + self._velocities * dt
            dx = centroids[:, 0, None] - predicted[None, :, 0]
            dy = centroids[:, 1, None] - predicted[None, :, 1]
            dist = np.sqrt(dx * dx + dy * dy)
            nearest = dist.argmin(axis=1)
            matched = dist[np.arange(n_clusters), nearest] <= self.max_speed * dt + self.gap
            raw = (centroids - self._centroids[nearest]) / dt
            blended = self.smoothing * raw + (1 - self.smoothing) * self._velocities[nearest]
            velocities[matched] = blended[matched]
            was_moving[matched] = self._moving[nearest][matched]
        vx, vy = velocities[:, 0], velocities[:, 1]
        speed = np.sqrt(vx * vx + vy * vy)
        moving = ((frac >= 0.5) | was_moving) & (speed >= self.min_speed)

        self._centroids = centroids
        self._velocities = velocities
        self._moving = moving
        self._time = time
        moving_hit = moving[labels]
        static[beams[moving_hit]] = False
        return TrackedScan(static, points[moving_hit], velocities[labels[moving_hit]])

    def update_and_fold(self, scan: Scan, memory: OccupancyMemory, time: float) -> TrackedScan:
        """:meth:`update`, then ``memory.update(scan, static)`` with the static hits: what
        the planners do with every scan, as one compiled call when it can be
        (:func:`~wolfnav.sensing.sense_kernel.track_and_fold_loops`, the same loops on the
        same arrays, so the same tracks and memory); a subclass that overrides either
        ``update`` has them called."""
        points = scan.points()
        overridden = type(self).update is not MotionTracker.update
        if (
            TRACK_AND_FOLD is None
            or overridden
            or type(memory).update is not OccupancyMemory.update
        ):
            tracked = self.update(scan, memory, time)
            memory.update(scan, tracked.static)
            return tracked
        dt, prm, join = self._track_inputs(scan, points, time)
        tracks = (self._centroids, self._velocities, self._moving)
        beams = (scan.ranges, scan.hits, scan.directions, points)
        done = TRACK_AND_FOLD(beams, tracks, dt, prm, join, *memory._fold_inputs(scan))
        static, _, centroids, velocities, moving, mpts, mvel, *changes = done
        self._centroids, self._velocities, self._moving = centroids, velocities, moving
        self._time = time
        memory._folded(*changes)
        return TrackedScan(static, mpts, mvel)

    def _track_inputs(
        self, scan: Scan, points: np.ndarray, time: float
    ) -> tuple[float, tuple[float, ...], bool]:
        """The compiled update's time since the last scan (-1 when none), parameters, and
        whether a full circle's first and last hits join (``math.dist``, whose rounding a
        loop would not reproduce)."""
        dt = -1.0 if self._time is None else time - self._time
        join = (
            points.shape[0] > 0
            and scan.full_circle
            and math.dist(points[0].tolist(), points[-1].tolist()) <= self.gap
        )
        prm = (self.gap, self.max_speed, self.smoothing, self.min_speed)
        return dt, prm, join

    def _update_compiled(self, scan: Scan, memory: OccupancyMemory, time: float) -> TrackedScan:
        """:meth:`update` of a scan with hits, as one compiled loop (``tracking_kernel``)."""
        points = scan.points()
        h = points.shape[0]
        row, col, void = memory.scan_hit_cells(scan)
        dt, prm, join = self._track_inputs(scan, points, time)
        static = np.empty(scan.hits.shape[0], dtype=bool)
        labels = np.empty(h, dtype=np.intp)
        centroids = np.empty((h, 2))
        velocities = np.empty((h, 2))
        moving = np.empty(h, dtype=bool)
        moving_hit = np.empty(h, dtype=bool)
        k = TRACK(
            scan.hits,
            points,
            row,
            col,
            void,
            memory.appeared,
            memory.seen_free,
            memory.evidence,
            self._centroids,
            self._velocities,
            self._moving,
            dt,
            prm,
            join,
            static,
            labels,
            centroids,
            velocities,
            moving,
            moving_hit,
        )
        self._centroids = centroids[:k]
        self._velocities = velocities[:k]
        self._moving = moving[:k]
        self._time = time
        return TrackedScan(static, points[moving_hit], velocities[labels[moving_hit]])


def cluster_hits(scan: Scan, gap: float) -> tuple[np.ndarray, np.ndarray]:
    """The hit beams of ``scan`` and their cluster labels ``0 .. k-1`` (in beam order).

    A cluster is a run of neighbouring beams whose hit points are at most ``gap`` apart; on
    a full circle the run through the last beam continues into the first.
    """
    beams = np.flatnonzero(scan.hits)
    if beams.size == 0:
        return beams, beams
    points = scan.points()
    step = np.diff(points, axis=0)
    dx, dy = step[:, 0], step[:, 1]
    breaks = (np.diff(beams) > 1) | (np.sqrt(dx * dx + dy * dy) > gap)
    labels = np.empty(beams.size, dtype=np.intp)
    labels[0] = 0
    np.cumsum(breaks, out=labels[1:])
    last = labels[-1]
    if (
        last > 0
        and scan.full_circle
        and beams[0] == 0
        and beams[-1] == scan.ranges.size - 1
        and math.dist(points[0], points[-1]) <= gap
    ):
        # The labels left are 0 .. last - 1, still contiguous.
        labels[labels == last] = 0
    return beams, labels
