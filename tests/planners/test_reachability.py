"""The unreachability proof: sound (never claims a passable world closed), and it finds
closed rings, walled-in targets and worlds cut in two."""

from __future__ import annotations

import math

import numpy as np
import pytest

from wolfnav.planners.reachability import open_cells, proves_unreachable, reaches
from wolfnav.sensing.memory import OccupancyMemory

BOUNDS = (0.0, 0.0, 20.0, 20.0)


def remember(memory: OccupancyMemory, points: np.ndarray) -> None:
    """Mark each point as a hit in its cell, as a scan would."""
    for p in points:
        r, c = memory.cell_of(p)
        memory.evidence[r, c] = 1
        memory.points[r, c] = p


def ring(centre, radius, spacing, gap=0.0):
    """Points every ``spacing`` on a circle, leaving out an arc of chord ``gap`` at angle 0."""
    n = max(8, math.ceil(2 * math.pi * radius / spacing))
    t = np.linspace(0, 2 * math.pi, n, endpoint=False)
    pts = np.c_[centre[0] + radius * np.cos(t), centre[1] + radius * np.sin(t)]
    if gap > 0:
        half = math.asin(min(gap / (2 * radius), 1.0))
        keep = np.abs(np.angle(np.exp(1j * t))) > half
        pts = pts[keep]
    return pts


def memory(cell=0.25):
    return OccupancyMemory(BOUNDS, cell, 0.5)


def test_an_empty_memory_proves_nothing():
    assert not proves_unreachable(memory(), BOUNDS, 0.5, np.r_[2, 2], np.r_[18, 18], 0.5)


def test_a_closed_ring_around_the_target_is_proved():
    m = memory()
    remember(m, ring((12, 12), 3.0, 0.2))
    assert proves_unreachable(m, BOUNDS, 0.5, np.r_[2, 2], np.r_[12, 12], 0.5)
    # ... and from inside the ring, the outside is unreachable too.
    assert proves_unreachable(m, BOUNDS, 0.5, np.r_[12, 12], np.r_[2, 2], 0.5)


@pytest.mark.parametrize("gap", [1.3, 2.0, 3.0])
def test_a_ring_with_a_gap_the_robot_fits_through_is_never_claimed(gap):
    m = memory()
    remember(m, ring((12, 12), 3.0, 0.2, gap=gap + 0.2))  # a chord of gap between points
    assert not proves_unreachable(m, BOUNDS, 0.5, np.r_[2, 2], np.r_[12, 12], 0.5)


def test_a_gap_narrower_than_the_robot_is_closed():
    m = memory()
    remember(m, ring((12, 12), 3.0, 0.2, gap=0.45))
    assert proves_unreachable(m, BOUNDS, 0.5, np.r_[2, 2], np.r_[12, 12], 0.5)


def test_a_wall_across_the_arena_cuts_it_in_two():
    m = memory()
    wall = np.c_[np.full(101, 10.0), np.linspace(0.0, 20.0, 101)]
    remember(m, wall)
    assert proves_unreachable(m, BOUNDS, 0.5, np.r_[2, 10], np.r_[18, 10], 0.5)
    # A wall that stops 1.5 m short of the bounds leaves a way round it.
    m = memory()
    remember(m, wall[wall[:, 1] <= 18.5])
    assert not proves_unreachable(m, BOUNDS, 0.5, np.r_[2, 10], np.r_[18, 10], 0.5)


def test_a_wall_short_of_the_bounds_by_less_than_the_diameter_closes():
    m = memory()
    wall = np.c_[np.full(101, 10.0), np.linspace(0.0, 20.0, 101)]
    remember(m, wall[wall[:, 1] <= 19.6])  # 0.4 m to the top wall: the robot cannot pass
    assert proves_unreachable(m, BOUNDS, 0.5, np.r_[2, 10], np.r_[18, 10], 0.5)


def test_slack_for_noise_opens_a_barely_closed_gap():
    m = memory()
    remember(m, ring((12, 12), 3.0, 0.2, gap=0.45))
    assert not proves_unreachable(m, BOUNDS, 0.5, np.r_[2, 2], np.r_[12, 12], 0.5, slack=0.3)


def test_the_target_disc_reaching_outside_the_ring_is_reachable():
    m = memory()
    remember(m, ring((12, 12), 1.0, 0.1))
    assert proves_unreachable(m, BOUNDS, 0.5, np.r_[2, 2], np.r_[12, 12], 0.5)
    assert not proves_unreachable(m, BOUNDS, 0.5, np.r_[2, 2], np.r_[12, 12], 2.0)


def brute_open(free_shape, points, cell, radius, bounds, samples=9):
    """Reference: a cell is closed when every one of samples x samples points in it is
    within radius of one single obstacle point covering all of them, or of the bounds."""
    height, width = free_shape
    out = np.ones(free_shape, dtype=bool)
    u = np.linspace(0, 1, samples)
    for r in range(height):
        for c in range(width):
            xs = (c + u) * cell
            ys = (r + u) * cell
            q = np.array([(x, y) for x in xs for y in ys])
            near_bound = (
                (q[:, 0] <= bounds[0] + radius)
                | (q[:, 0] >= bounds[2] - radius)
                | (q[:, 1] <= bounds[1] + radius)
                | (q[:, 1] >= bounds[3] - radius)
            )
            if near_bound.all() and (
                xs.max() <= bounds[0] + radius
                or xs.min() >= bounds[2] - radius
                or ys.max() <= bounds[1] + radius
                or ys.min() >= bounds[3] - radius
            ):
                out[r, c] = False
                continue
            for p in points:
                if (np.hypot(*(q - p).T) <= radius + 1e-12).all():
                    out[r, c] = False
                    break
    return out


def test_open_cells_match_a_brute_force_reference():
    rng = np.random.default_rng(3)
    m = OccupancyMemory((0.0, 0.0, 5.0, 5.0), 0.25, 0.5)
    remember(m, rng.uniform(0, 5, (25, 2)))
    pts = m.points[m.evidence > 0]
    got = open_cells(m.evidence, m.points, False, m.origin, m.cell, np.r_[0.0, 0, 5, 5], 0.5)
    want = brute_open(got.shape, pts, 0.25, 0.5, (0, 0, 5, 5))
    assert (got == want).all()


def test_reaches_is_a_four_connected_flood_fill():
    free = np.array([[1, 0, 1], [0, 1, 1], [1, 1, 1]], dtype=bool)
    assert not reaches(free, 0, np.array([8]))  # (0, 0) touches the rest by a corner only
    assert reaches(free, 4, np.array([2, 6]))


def test_an_aligned_memory_closes_by_whole_occupied_cells():
    m = OccupancyMemory(BOUNDS, 1.0, 0.4, aligned=True, map_cell=1.0)
    for r in range(20):
        if r != 7:  # one free map cell in the wall: a 1 m door for a robot 0.8 m wide
            m.evidence[r, 10] = 1
            m.points[r, 10] = (10.5, r + 0.01)  # a hit on the cell's face, nudged inside
    assert not proves_unreachable(m, BOUNDS, 0.4, np.r_[2.5, 2.5], np.r_[17.5, 2.5], 0.3)
    m.evidence[7, 10] = 1
    assert proves_unreachable(m, BOUNDS, 0.4, np.r_[2.5, 2.5], np.r_[17.5, 2.5], 0.3)
