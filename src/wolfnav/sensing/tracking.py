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
from dataclasses import dataclass

import numpy as np

from wolfnav.sensing.lidar import Scan
from wolfnav.sensing.memory import OccupancyMemory


@dataclass(frozen=True)
class TrackedScan:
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
        self.gap = gap
        self.max_speed = max_speed
        self.min_speed = min_speed
        self.smoothing = smoothing
        self.reset()

    def reset(self) -> None:
        """Forget every track."""
        self._centroids = np.empty((0, 2))
        self._velocities = np.empty((0, 2))
        self._moving = np.empty(0, dtype=bool)
        self._time: float | None = None

    def update(self, scan: Scan, memory: OccupancyMemory, time: float) -> TrackedScan:
        """Classify the hits of ``scan`` (before it is folded into ``memory``)."""
        static = scan.hits.copy()
        beams = np.flatnonzero(scan.hits)
        if beams.size == 0:
            self.reset()
            self._time = time
            return TrackedScan(static, np.empty((0, 2)), np.empty((0, 2)))
        points = scan.origin + scan.ranges[beams, None] * np.stack(
            [np.cos(scan.angles[beams]), np.sin(scan.angles[beams])], axis=1
        )
        jump = np.linalg.norm(np.diff(points, axis=0), axis=1) > self.gap
        breaks = (np.diff(beams) > 1) | jump
        labels = np.concatenate([[0], np.cumsum(breaks)])
        n_beams = scan.ranges.size
        spacing = abs(math.remainder(float(scan.angles[1] - scan.angles[0]), 2 * math.pi))
        full_circle = n_beams > 1 and spacing * n_beams >= 2 * math.pi - 1e-6
        if (
            full_circle
            and labels[-1] > 0
            and beams[0] == 0
            and beams[-1] == n_beams - 1
            and np.linalg.norm(points[0] - points[-1]) <= self.gap
        ):
            labels[labels == labels[-1]] = 0
            labels = np.unique(labels, return_inverse=True)[1]
        n_clusters = int(labels.max()) + 1

        angles = scan.angles[beams]
        row, col, void = memory.hit_cells(points, np.cos(angles), np.sin(angles))
        suspicious = ~void & (
            memory.appeared[row, col]
            | (memory.seen_free[row, col] & (memory.evidence[row, col] == 0))
        )
        count = np.bincount(labels, minlength=n_clusters)
        frac = np.bincount(labels, weights=suspicious, minlength=n_clusters) / count
        centroids = (
            np.stack(
                [
                    np.bincount(labels, weights=points[:, 0], minlength=n_clusters),
                    np.bincount(labels, weights=points[:, 1], minlength=n_clusters),
                ],
                axis=1,
            )
            / count[:, None]
        )

        velocities = np.zeros((n_clusters, 2))
        was_moving = np.zeros(n_clusters, dtype=bool)
        dt = None if self._time is None else time - self._time
        if dt is not None and dt > 0 and self._centroids.shape[0]:
            predicted = self._centroids + self._velocities * dt
            dist = np.linalg.norm(centroids[:, None, :] - predicted[None, :, :], axis=2)
            nearest = dist.argmin(axis=1)
            matched = dist[np.arange(n_clusters), nearest] <= self.max_speed * dt + self.gap
            raw = (centroids - self._centroids[nearest]) / dt
            blended = self.smoothing * raw + (1 - self.smoothing) * self._velocities[nearest]
            velocities[matched] = blended[matched]
            was_moving[matched] = self._moving[nearest][matched]
        speed = np.linalg.norm(velocities, axis=1)
        moving = ((frac >= 0.5) | was_moving) & (speed >= self.min_speed)

        self._centroids = centroids
        self._velocities = velocities
        self._moving = moving
        self._time = time
        moving_hit = moving[labels]
        static[beams[moving_hit]] = False
        return TrackedScan(static, points[moving_hit], velocities[labels[moving_hit]])
