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


def covered(q, points, radius, bounds):
    """Reference: whether each sample point q is within radius of an obstacle point or of
    the bounds (the configuration-space obstacle of a disc among points)."""
    d = np.hypot(q[:, None, 0] - points[None, :, 0], q[:, None, 1] - points[None, :, 1])
    near = (d <= radius + 1e-9).any(axis=1) if points.size else np.zeros(len(q), bool)
    x, y = q[:, 0], q[:, 1]
    wall = np.minimum.reduce([x - bounds[0], bounds[2] - x, y - bounds[1], bounds[3] - y])
    return near | (wall <= radius + 1e-9)


@pytest.mark.parametrize(("seed", "refine"), [(s, k) for s in range(4) for k in (1, 4)])
def test_every_closed_cell_is_wholly_blocked(seed, refine):
    """Soundness, against a brute-force reference: 9 x 9 samples of every closed cell (the
    memory's cells split ``refine`` times each way) all lie in the configuration-space
    obstacle."""
    rng = np.random.default_rng(seed)
    m = OccupancyMemory((0.0, 0.0, 5.0, 5.0), 0.25, 0.5)
    centres = rng.uniform(0, 5, (4, 2))
    remember(m, (centres[:, None, :] + rng.normal(0, 0.4, (4, 12, 2))).reshape(-1, 2))
    pts = m.points[m.evidence > 0]
    bounds = np.r_[0.0, 0, 5, 5]
    none = np.empty((0, 2))
    free = open_cells(m.evidence, m.points, False, m.origin, m.cell, bounds, 0.5, refine, none)
    assert free.shape == (20 * refine, 20 * refine)
    sub = 0.25 / refine
    u = np.linspace(0, 1, 9)
    for r, c in zip(*np.nonzero(~free), strict=True):
        q = np.array([((c + a) * sub, (r + b) * sub) for a in u for b in u])
        assert covered(q, pts, 0.5, (0, 0, 5, 5)).all(), (r, c)


@pytest.mark.parametrize("gap", [0.7, 0.9, 0.97])
def test_a_gap_just_narrower_than_the_robot_in_a_straight_wall_is_closed(gap):
    # A wall across the world with one gap narrower than the robot's 1.0 m, both its ends
    # remembered: the relaxed problem's cells of an eighth of the radius close it (the
    # memory's own 0.25 m cells left every gap wider than about 0.7 m open; the discs of the
    # ends alone close gaps up to about 0.82 m, the segment between them the rest).
    m = OccupancyMemory((0.0, 0.0, 20.0, 20.0), 0.25, 0.6)
    xs = np.r_[np.arange(0.05, 10.0, 0.2), 10.0, 10.0 + gap, np.arange(10.0 + gap, 20.0, 0.2)]
    remember(m, np.column_stack([np.unique(xs), np.full(np.unique(xs).size, 10.02)]))
    assert proves_unreachable(m, BOUNDS, 0.5, np.r_[10.0, 5.0], np.r_[10.0, 15.0], 0.5)
    wide = OccupancyMemory((0.0, 0.0, 20.0, 20.0), 0.25, 0.6)
    xs = np.r_[np.arange(0.05, 10.0, 0.2), 10.0, 11.05, np.arange(11.05, 20.0, 0.2)]
    remember(wide, np.column_stack([np.unique(xs), np.full(np.unique(xs).size, 10.02)]))
    assert not proves_unreachable(wide, BOUNDS, 0.5, np.r_[10.0, 5.0], np.r_[10.0, 15.0], 0.5)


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
    start, goal = np.r_[2.5, 2.5], np.r_[17.5, 2.5]
    assert not proves_unreachable(m, BOUNDS, 0.4, start, goal, 0.3, whole_cells=True)
    m.evidence[7, 10] = 1
    m.points[7, 10] = (10.5, 7.01)
    assert proves_unreachable(m, BOUNDS, 0.4, start, goal, 0.3, whole_cells=True)
    # Without whole cells the hit points alone, 1 m apart, leave room for a 0.8 m robot.
    assert not proves_unreachable(m, BOUNDS, 0.4, start, goal, 0.3)


def test_the_claim_waits_until_the_proof_has_held_for_the_hold_time():
    from wolfnav.planners.base import PlannerSpec
    from wolfnav.planners.reachability import PROOF_HOLD, PROOF_PERIOD, Unreachability

    spec = PlannerSpec(BOUNDS, 0.5, 1.0, 3.0, 0.1, 6.0, 6.28, 120, 0.5)
    closed, empty = memory(), memory()
    remember(closed, ring((12, 12), 3.0, 0.2))
    start, goal = np.r_[2.0, 2.0], np.r_[12.0, 12.0]
    verdict = Unreachability(spec)
    assert not verdict.claim(empty, start, goal, 0.0)
    assert not verdict.claim(closed, start, goal, 0.5)  # not due: a period after the last
    times = np.arange(1.0, 1.0 + PROOF_HOLD + 0.05, 0.1)
    said = [verdict.claim(closed, start, goal, t) for t in times]
    assert not any(said[:-1]) and said[-1]
    # A try that fails, or a gap longer than a period and a step, starts the wait again.
    assert not verdict.claim(empty, start, goal, 10.0)
    assert not verdict.claim(closed, start, goal, 11.0)
    assert not verdict.claim(closed, start, goal, 11.0 + PROOF_PERIOD + 0.5)
    moving = Unreachability(
        PlannerSpec(BOUNDS, 0.5, 1.0, 3.0, 0.1, 6.0, 6.28, 120, 0.5, target_moves=True)
    )
    assert not any(moving.claim(closed, start, goal, t) for t in np.arange(0, 5, 0.1))


def test_the_scans_hits_stay_in_the_proof_while_their_cells_are_remembered():
    # A wall across the arena with a door; the memory keeps one point per cell, and the
    # points it kept in the two jambs' cells are 1.23 m apart (open for a 1 m robot). One
    # scan saw the jambs 0.77 m apart in those same cells: the proof keeps them for later
    # tries (later scans may not see them), and drops them once the memory forgets a cell.
    from wolfnav.planners.base import PlannerSpec
    from wolfnav.planners.reachability import PROOF_HOLD, PROOF_PERIOD, Unreachability

    spec = PlannerSpec(BOUNDS, 0.5, 1.0, 3.0, 0.1, 6.0, 6.28, 120, 0.5)
    m = OccupancyMemory(BOUNDS, 0.25, 0.6)
    xs = np.r_[np.arange(0.01, 10.0, 0.2), 10.01, 11.24, np.arange(11.24, 20.0, 0.2)]
    remember(m, np.column_stack([np.unique(xs), np.full(np.unique(xs).size, 10.02)]))
    start, goal = np.r_[10.0, 5.0], np.r_[10.0, 15.0]
    assert not proves_unreachable(m, BOUNDS, 0.5, start, goal, 0.5)
    jambs = np.array([[10.24, 10.02], [11.01, 10.02]])
    verdict = Unreachability(spec)
    times = np.arange(1.0, 1.0 + PROOF_HOLD + 0.05, PROOF_PERIOD)
    none = np.empty((0, 2))
    said = [verdict.claim(m, start, goal, t, jambs if t == times[0] else none) for t in times]
    assert said[-1]
    r, c = m.cell_of(jambs[1])
    m.evidence[r, c] = 0
    assert not verdict.claim(m, start, goal, times[-1] + PROOF_PERIOD)
