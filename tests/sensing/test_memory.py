"""The occupancy memory: hits remembered, crossed cells cleared, walls kept, inflation."""

from __future__ import annotations

import math

import numpy as np
import pytest

from wolfnav.errors import ParameterError
from wolfnav.sensing.lidar import Lidar
from wolfnav.sensing.memory import OccupancyMemory

BOUNDS = (0.0, 0.0, 20.0, 20.0)


def wall_segments(x: float, y0: float, y1: float) -> np.ndarray:
    return np.array([[x, y0, x, y1]])


def scan_of(pose, circles=None, segments=None, beams=180, rng=6.0):
    lidar = Lidar(rng, 2 * math.pi, beams)
    circles = np.empty((0, 3)) if circles is None else np.asarray(circles, float)
    segments = np.empty((0, 4)) if segments is None else np.asarray(segments, float)
    return lidar.scan(np.asarray(pose, float), circles, segments)


def test_hits_are_remembered_at_their_exact_points():
    mem = OccupancyMemory(BOUNDS, 0.25, 0.5)
    scan = scan_of([5, 5, 0], segments=wall_segments(8.0, 2.0, 8.0))
    mem.update(scan)
    pts = mem.occupied_points()
    assert pts.shape[0] > 10
    assert np.allclose(pts[:, 0], 8.0)
    assert pts[:, 1].min() >= 2.0 - 1e-9 and pts[:, 1].max() <= 8.0 + 1e-9


def test_a_place_a_moving_obstacle_left_is_cleared():
    mem = OccupancyMemory(BOUNDS, 0.25, 0.5)
    there = scan_of([5, 5, 0], circles=[[8.0, 5.0, 0.8]])
    for _ in range(3):
        mem.update(there)
    assert mem.points_near(np.array([8.0, 5.0]), 1.0).shape[0] > 0
    gone = scan_of([5, 5, 0])
    for _ in range(6):
        mem.update(gone)
    assert mem.points_near(np.array([8.0, 5.0]), 1.0).shape[0] == 0
    assert not mem.blocked.any()


def test_grazing_beams_do_not_erase_a_wall():
    mem = OccupancyMemory(BOUNDS, 0.25, 0.5)
    wall = np.array([[2.0, 8.0, 18.0, 8.0]])
    for x in np.linspace(3.0, 17.0, 60):
        mem.update(scan_of([x, 7.2, 0.0], segments=wall, beams=360))
    xs = mem.occupied_points()[:, 0]
    covered = np.histogram(xs, bins=np.arange(2.0, 18.01, 1.0))[0]
    assert (covered > 0).all()


def test_inflation_blocks_cells_within_the_radius_and_unblocks_on_clear():
    mem = OccupancyMemory(BOUNDS, 0.5, 1.0)
    scan = scan_of([5, 5, 0], circles=[[10.0, 5.0, 0.3]])
    mem.update(scan)
    centres = mem.centers(*np.nonzero(mem.blocked))
    assert centres.shape[0] > 0
    hits = mem.occupied_points()
    d = np.linalg.norm(centres[:, None, :] - hits[None], axis=2).min(axis=1)
    assert d.max() <= 1.0 + 0.5 * math.sqrt(2) * 0.5 + 1e-9
    assert not mem.segments_clear(np.array([5.0, 5.0]), np.array([[15.0, 5.0]]))[0]
    assert mem.segments_clear(np.array([5.0, 5.0]), np.array([[5.0, 15.0]]))[0]


def test_changes_are_reported_once():
    mem = OccupancyMemory(BOUNDS, 0.5, 0.5)
    mem.update(scan_of([5, 5, 0], segments=wall_segments(8.0, 2.0, 8.0)))
    blocked, freed = mem.take_changes()
    assert blocked.size > 0 and freed == 0
    blocked, freed = mem.take_changes()
    assert blocked.size == 0 and freed == 0


@pytest.mark.parametrize(
    ("cell", "inflation"), [(0.0, 0.5), (-1.0, 0.5), (math.nan, 0.5), (0.5, -1)]
)
def test_bad_parameters_raise(cell, inflation):
    with pytest.raises(ParameterError):
        OccupancyMemory(BOUNDS, cell, inflation)


def test_a_range_beyond_the_grid_folds_as_if_sampled_in_full():
    """A sensor range far beyond the grid's diagonal: the samples are cut to the scan's
    longest beam, which gives the memory of the full sampling (and no allocation of
    range / cell samples per beam)."""
    box = np.array([[0, 0, 20, 0], [20, 0, 20, 10], [20, 10, 0, 10], [0, 10, 0, 0]], float)
    walls = np.vstack([box, wall_segments(8.0, 2.0, 6.0)])
    cut = OccupancyMemory(BOUNDS, 0.25, 0.5)
    full = OccupancyMemory(BOUNDS, 0.25, 0.5)
    full._diagonal = math.inf  # sample every beam out to its full range
    for pose in ([5, 5, 0], [12, 3, 1.0], [3, 8, -2.0]):
        scan = scan_of(pose, segments=walls, rng=500.0)
        cut.update(scan)
        full.update(scan)
    assert cut._step_cache.size < 200 < full._step_cache.size
    for name in ("evidence", "points", "seen_free", "appeared", "_blocked"):
        assert np.array_equal(getattr(cut, name), getattr(full, name))
    huge = scan_of([5, 5, 0], segments=walls, rng=1e9)
    cut.update(huge)  # 4e9 samples per beam unless cut
    assert cut._step_cache.size < 200


def test_a_memory_too_large_is_a_clear_error():
    with pytest.raises(ParameterError, match=r"more than the 33554432 allowed.*cell_size"):
        OccupancyMemory((0.0, 0.0, 30.0, 20.0), 1e-3, 0.5)
    with pytest.raises(ParameterError, match="smaller world bounds"):
        OccupancyMemory((0.0, 0.0, 1e300, 1e300), 1e-300, 0.5)


def test_a_face_seen_head_on_keeps_its_points_when_later_beams_run_along_it():
    # A slab's face seen from in front, then from below: the beams that run up along the
    # face (to a wall far behind) pass within a few centimetres of its remembered points,
    # beside them, not through them, and must not erase them. A robot kept planning
    # through the holes this left in faces it had seen edge-on.
    mem = OccupancyMemory(BOUNDS, 0.25, 0.5)
    slab = np.array([[10.1, 10.0, 10.1, 12.0], [10.6, 10.0, 10.6, 12.0]])
    slab = np.vstack([slab, [[10.1, 10.0, 10.6, 10.0], [10.1, 12.0, 10.6, 12.0]]])
    world = np.vstack([slab, [[2.0, 18.0, 18.0, 18.0]]])
    mem.update(scan_of([7.0, 11.0, 0.0], segments=world, beams=360))
    face = mem.points_near(np.array([10.1, 11.0]), 0.9)
    assert face.shape[0] >= 5 and np.allclose(face[:, 0], 10.1)
    for _ in range(12):
        mem.update(scan_of([9.95, 5.0, 0.0], segments=world, beams=720, rng=15.0))
    kept = mem.points_near(np.array([10.1, 11.0]), 0.9)
    assert kept.shape[0] >= face.shape[0]
