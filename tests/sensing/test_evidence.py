"""The memory's and the tracker's compiled loops against hand-worked cases and brute force."""

from __future__ import annotations

import math

import numpy as np
import pytest

from wolfnav.sensing.lidar import Scan
from wolfnav.sensing.memory import HIT_GAIN, MISS_LOSS, OccupancyMemory
from wolfnav.sensing.sight import first_blocked
from wolfnav.sensing.tracking import cluster_hits


def one_beam(origin, angle, rng, max_range=5.0) -> Scan:
    hit = rng < max_range
    return Scan(
        np.array(origin, float), np.array([angle]), np.array([rng]), np.array([hit]), max_range
    )


def test_the_fold_of_one_beam_worked_by_hand():
    """Beam from (0.5, 1.5) along +x on 1 m cells: it crosses cells 1 and 2 of row 1 (samples
    one cell apart, short of the hit) and hits (4.0, 1.5), in cell 4; when the obstacle has
    gone, each beam through it takes MISS_LOSS until it is free again."""
    mem = OccupancyMemory((0.0, 0.0, 6.0, 3.0), 1.0, 0.0)
    mem.update(one_beam((0.5, 1.5), 0.0, 3.5))
    want = np.zeros((3, 6), dtype=np.int8)
    want[1, 4] = HIT_GAIN
    assert np.array_equal(mem.evidence, want)
    assert np.flatnonzero(mem.seen_free).tolist() == [7, 8]  # row 1, columns 1 and 2
    assert mem.points[1, 4].tolist() == [4.0, 1.5]
    assert not mem.appeared.any()  # cell 4 had not been seen free before
    assert mem.blocked.sum() == 1 and mem.blocked[1, 4]
    fresh, freed = mem.take_changes()
    assert fresh.tolist() == [10] and freed == 0
    for k in range(1, HIT_GAIN // MISS_LOSS + 1):
        mem.update(one_beam((0.5, 1.5), 0.0, 5.0))  # a miss: the beam runs through cell 4
        assert mem.evidence[1, 4] == HIT_GAIN - k * MISS_LOSS
    assert not mem.evidence.any() and not mem.blocked.any()
    assert np.flatnonzero(mem.seen_free).tolist() == [7, 8, 9]  # cell 4 was occupied
    fresh, freed = mem.take_changes()
    assert fresh.size == 0 and freed == 1
    # A hit in a cell seen free before has "appeared" there.
    mem.update(one_beam((0.5, 1.5), 0.0, 3.2))
    assert mem.evidence[1, 3] == HIT_GAIN and mem.appeared[1, 3]


def test_a_hit_kept_out_of_the_memory_leaves_no_evidence():
    mem = OccupancyMemory((0.0, 0.0, 6.0, 3.0), 1.0, 0.0)
    mem.update(one_beam((0.5, 1.5), 0.0, 3.5), keep=np.array([False]))
    assert not mem.evidence.any() and np.flatnonzero(mem.seen_free).tolist() == [7, 8]


@pytest.mark.parametrize(("cell", "inflation"), [(1.0, 0.0), (0.5, 1.2), (0.3, 0.95)])
def test_stamps_are_the_discs_of_the_inflation(cell, inflation):
    rng = np.random.default_rng(3)
    mem = OccupancyMemory((0.0, 0.0, 12 * cell, 10 * cell), cell, inflation)
    flat = rng.choice(mem.width * mem.height, 6, replace=False)
    mem._stamp_cells(flat, +1)
    rows, cols = np.mgrid[0 : mem.height, 0 : mem.width]
    want = np.zeros((mem.height, mem.width), dtype=bool)
    for r0, c0 in zip(*np.divmod(flat, mem.width), strict=True):
        want |= np.hypot(rows - r0, cols - c0) * cell <= inflation
    assert np.array_equal(mem.blocked, want)
    fresh, _ = mem.take_changes()
    assert fresh.tolist() == np.flatnonzero(want).tolist()
    mem._stamp_cells(flat[:3], -1)
    mem._stamp_cells(flat[3:], -1)
    assert not mem._blocked.any()


def test_hits_off_an_unaligned_memory_are_clipped_into_it():
    mem = OccupancyMemory((0.0, 0.0, 4.0, 4.0), 1.0, 0.0)
    pts = np.array([[-0.5, 1.5], [2.5, 4.0], [4.2, -1.0], [1.5, 2.5]])
    row, col, void = mem.hit_cells(pts, np.ones(4), np.zeros(4))
    assert row.tolist() == [1, 3, 0, 2] and col.tolist() == [0, 2, 3, 1]
    assert not void.any()


@pytest.mark.parametrize("aligned", [False, True])
def test_obstacles_near_are_the_points_within_reach(aligned):
    rng = np.random.default_rng(11)
    mem = OccupancyMemory((-2.0, 1.0, 8.0, 9.0), 0.5, 0.3, aligned=aligned)
    occupied = rng.random((mem.height, mem.width)) < 0.2
    mem.evidence[occupied] = 3
    rows, cols = np.nonzero(occupied)
    cells = np.stack([cols, rows], axis=1)
    mem.points[rows, cols] = mem.origin + (cells + rng.random((len(rows), 2))) * mem.cell
    extra = rng.uniform(-2.0, 8.0, (40, 2))
    take = rng.random(40) < 0.7
    center, reach, dense = np.array([3.1, 4.7]), 2.3, 1.4
    got = mem.obstacles_near(center, reach, reach * reach, extra, take, dense * dense)
    # Brute force: every remembered point, every corner of an occupied cell, every extra point.
    corners = np.concatenate([cells + off for off in ((0, 0), (1, 0), (0, 1), (1, 1))])
    corners = mem.origin + np.unique(corners, axis=0) * mem.cell
    near = [mem.points[rows, cols]] + ([corners] if aligned else [])
    within = [p[np.linalg.norm(p - center, axis=1) <= reach] for p in near]
    picked = extra[take & (np.linalg.norm(extra - center, axis=1) <= dense)]
    want = np.concatenate([*within, picked])
    assert got.shape == want.shape and want.shape[0] > 10
    assert np.array_equal(np.unique(got, axis=0), np.unique(want, axis=0))
    assert np.array_equal(got[-len(picked) :], picked)  # the extra points last, in order


def test_sampled_sight_is_the_first_blocked_sample():
    rng = np.random.default_rng(2)
    mem = OccupancyMemory((0.0, 0.0, 10.0, 10.0), 0.5, 0.6)
    mem._stamp_cells(rng.choice(400, 12, replace=False), +1)
    start = np.array([4.9, 5.2])
    ends = rng.uniform(0.0, 10.0, (50, 2))
    out = np.empty(50, dtype=np.intp)
    first_blocked(start, ends, mem.origin, mem.cell, mem._blocked, mem._pad, False, out)
    longest = np.linalg.norm(ends - start, axis=1).max()
    n = max(2, math.ceil(longest / (0.5 * mem.cell)) + 1)
    blocked = mem.blocked.ravel()
    for end, got in zip(ends, out, strict=True):
        row, col = mem.cells(start + np.linspace(0.0, 1.0, n)[:, None] * (end - start))
        cells = row * mem.width + col
        hit = cells[blocked[cells]]
        assert got == (hit[0] if hit.size else -1)
    assert (out >= 0).any() and (out < 0).any()
    assert mem.segment_clear(start, ends[0]) == (out[0] < 0)


def test_clusters_close_a_full_circle():
    """Eight beams 45° apart, all at range 1 (neighbouring hits 0.77 apart): hits on beams
    0, 1, 2, 4, 6, 7 form the runs {0, 1, 2}, {4} and {6, 7}, and the last run continues
    into the first across the full circle."""
    angles = np.arange(8) * (math.pi / 4)
    hits = np.isin(np.arange(8), [0, 1, 2, 4, 6, 7])
    ranges = np.where(hits, 1.0, 5.0)
    scan = Scan(np.zeros(2), angles, ranges, hits, 5.0)
    beams, labels = cluster_hits(scan, 1.0)
    assert beams.tolist() == [0, 1, 2, 4, 6, 7]
    assert labels.tolist() == [0, 0, 0, 1, 0, 0]
    _, labels = cluster_hits(scan, 0.5)  # every hit its own cluster, none joined
    assert labels.tolist() == [0, 1, 2, 3, 4, 5]
    fov = Scan(np.zeros(2), angles * 0.5, ranges, hits, 5.0)  # not a full circle: no join
    assert cluster_hits(fov, 1.0)[1].tolist() == [0, 0, 0, 1, 2, 2]
