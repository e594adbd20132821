"""The incremental repair of the cost-to-go on an aligned memory keeps the field exact."""

from __future__ import annotations

import math

import numpy as np
import pytest
from planners.grid_reference import octile_field

import wolfnav
from wolfnav.planners import geodesic, make
from wolfnav.planners.geodesic import CostToGo
from wolfnav.sensing.lidar import Lidar
from wolfnav.sensing.memory import OccupancyMemory
from wolfnav.world.maps import OccupancyGrid
from wolfnav.world.maps.scenarios import scenario_from_grid

SQRT2 = math.sqrt(2)
NO_CIRCLES = np.empty((0, 3))
NO_SEGMENTS = np.empty((0, 4))


def block(mem: OccupancyMemory, flat) -> None:
    """Mark cells occupied the way ``OccupancyMemory.update`` does (its own stamping, which
    also records the newly blocked cells for ``take_changes``)."""
    mem._stamp_cells(np.atleast_1d(np.asarray(flat, dtype=np.intp)), +1)


def fresh_field(size: int, inflation: float, goal_cell: int, cells=()) -> CostToGo:
    """A field on an aligned ``size`` x ``size`` memory (1 m cells), ``cells`` blocked first,
    computed for ``goal_cell``."""
    mem = OccupancyMemory((0.0, 0.0, float(size), float(size)), 1.0, inflation, aligned=True)
    if len(cells):
        block(mem, cells)
    mem.take_changes()
    field = CostToGo(mem, lookahead=8.0)
    assert field.incremental
    field._recompute(goal_cell)
    return field


def repair(field: CostToGo, goal_cell: int) -> np.ndarray:
    """Hand the memory's changes to the field as ``carrot`` does, and repair it."""
    blocked, freed = field.memory.take_changes()
    assert freed == 0
    if blocked.size:
        field._pending.append(blocked)
    field._repair(goal_cell)
    return blocked


def assert_exact(field: CostToGo, goal_cell: int) -> None:
    """``dist`` is a fresh whole-grid Dijkstra's, and ``pred`` a tree of shortest paths."""
    mem = field.memory
    h, w = mem.height, mem.width
    free = ~mem.blocked
    free.ravel()[goal_cell] = True
    want = octile_field(free, goal_cell)
    dist, pred = field.dist, field.pred
    reach = np.isfinite(want)
    assert np.array_equal(np.isfinite(dist), reach), "reachable sets differ"
    np.testing.assert_allclose(dist[reach], want[reach], rtol=0, atol=1e-9)
    assert dist[goal_cell] == 0.0 and pred[goal_cell] < 0
    assert (pred[~reach] < 0).all()
    # Follow pred from every reachable cell at once, checking every move.
    start = np.flatnonzero(reach & (np.arange(h * w) != goal_cell))
    assert (pred[start] >= 0).all()
    cur = start.copy()
    length = np.zeros(start.size)
    flat_free = free.ravel()
    for _ in range(h * w):
        moving = cur != goal_cell
        if not moving.any():
            break
        a = cur[moving]
        b = pred[a].astype(np.intp)
        assert (b >= 0).all(), "a path ends before the goal"
        ra, ca = np.divmod(a, w)
        rb, cb = np.divmod(b, w)
        dr, dc = rb - ra, cb - ca
        assert ((np.abs(dr) <= 1) & (np.abs(dc) <= 1) & ((dr != 0) | (dc != 0))).all()
        assert flat_free[a].all() and flat_free[b].all(), "a path runs through a blocked cell"
        diagonal = (dr != 0) & (dc != 0)
        sides = flat_free[ra * w + cb] & flat_free[rb * w + ca]
        assert sides[diagonal].all(), "a path cuts a blocked corner"
        length[moving] += np.where(diagonal, SQRT2, 1.0)
        cur[moving] = b
    assert (cur == goal_cell).all(), "a path does not reach the goal"
    np.testing.assert_allclose(length, dist[start], rtol=0, atol=1e-9)


@pytest.mark.parametrize("inflation", [0.0, 1.0, 1.5])
def test_random_blocks_repaired_exactly(inflation):
    rng = np.random.default_rng(3)
    size = 40
    goal = 17 * size + 23
    field = fresh_field(size, inflation, goal)
    assert_exact(field, goal)
    for count in (1, 3, 10, 25, 60, 60, 120):
        cells = rng.choice(size * size, count, replace=False)
        block(field.memory, cells[cells != goal])
        assert repair(field, goal).size > 0
        assert_exact(field, goal)
    assert field.repairs == 7 and field.recomputes == 1
    # The blocks did disconnect some free cells by now: inf where the fresh field is inf.
    free = ~field.memory.blocked
    assert (~np.isfinite(field.dist.reshape(size, size)) & free).any()


def test_walking_the_subtrees_and_labelling_the_forest_repair_alike(monkeypatch):
    """A repair finds its region by walking down the tree (small regions) or by labelling
    the whole forest (past ``WALK_LEVELS`` levels): the field comes out the same, bit for bit."""
    fields = []
    for levels in (0, 2, geodesic.WALK_LEVELS):
        monkeypatch.setattr(geodesic, "WALK_LEVELS", levels)
        rng = np.random.default_rng(5)
        size, goal = 40, 9 * 40 + 31
        field = fresh_field(size, 1.0, goal)
        for count in (1, 3, 10, 25, 60, 120):
            cells = rng.choice(size * size, count, replace=False)
            block(field.memory, cells[cells != goal])
            repair(field, goal)
        assert_exact(field, goal)
        fields.append(field)
    for field in fields[1:]:
        assert np.array_equal(field.dist, fields[0].dist)
        assert np.array_equal(field.pred, fields[0].pred)


def test_a_block_beside_a_diagonal_tree_edge_makes_it_illegal():
    size = 40
    goal = 20 * size + 20
    field = fresh_field(size, 0.0, goal)
    c, p = 25 * size + 25, 24 * size + 24
    # (25, 25) -> (24, 24) is on the only shortest path: along the diagonal.
    assert field.pred[c] == p and field.dist[c] == pytest.approx(5 * SQRT2)
    beyond = 30 * size + 30
    before = field.dist[beyond]
    block(field.memory, 25 * size + 24)  # beside the move, not on it
    repair(field, goal)
    assert_exact(field, goal)
    assert field.pred[c] != p
    assert field.dist[c] == pytest.approx(2 + 4 * SQRT2)
    assert field.dist[beyond] > before
    # The other side of the same move, on a fresh field, and of a move into the goal.
    field = fresh_field(size, 0.0, goal)
    block(field.memory, [24 * size + 25, 21 * size + 20])
    repair(field, goal)
    assert_exact(field, goal)
    assert field.pred[c] != p and field.pred[21 * size + 21] != goal


def test_a_block_that_disconnects_a_region_makes_it_unreachable():
    size = 40
    goal = 30 * size + 30
    ring = [
        r * size + c for r in range(5, 15) for c in range(5, 15) if r in (5, 14) or c in (5, 14)
    ]
    gap = 10 * size + 14
    ring.remove(gap)
    field = fresh_field(size, 0.0, goal, ring)
    inside = np.zeros((size, size), dtype=bool)
    inside[6:14, 6:14] = True
    dist = field.dist.reshape(size, size)
    assert np.isfinite(dist[inside]).all()
    assert_exact(field, goal)
    block(field.memory, gap)
    repair(field, goal)
    assert_exact(field, goal)
    dist = field.dist.reshape(size, size)
    assert np.isinf(dist[inside]).all() and np.isinf(dist[10, 14])
    assert np.isfinite(dist[~field.memory.blocked & ~inside]).all()
    assert field.recomputes == 1 and field.repairs == 1


def test_a_field_on_a_blocked_goal_cell_is_repaired_exactly():
    rng = np.random.default_rng(12)
    size = 30
    goal = 12 * size + 9
    field = fresh_field(size, 1.0, goal)
    block(field.memory, goal + 1)  # the inflation stamp covers the goal cell too
    assert field.memory.blocked.ravel()[goal]
    repair(field, goal)
    assert_exact(field, goal)
    for _ in range(4):
        block(field.memory, rng.choice(size * size, 30, replace=False))
        repair(field, goal)
        assert_exact(field, goal)


@pytest.mark.parametrize("seed", [0, 1])
def test_repairs_after_lidar_scans_of_a_grid_world_are_exact(seed):
    rng = np.random.default_rng(seed)
    size = 40
    occ = rng.random((size, size)) < 0.18
    occ[0, :] = occ[-1, :] = occ[:, 0] = occ[:, -1] = True
    occ[18:22, 18:22] = False
    grid = OccupancyGrid(occ)
    mem = OccupancyMemory(grid.bounds, 1.0, 0.3, aligned=True)
    field = CostToGo(mem, lookahead=8.0)
    goal = 20 * size + 20
    field._recompute(goal)
    lidar = Lidar(8.0, 2 * math.pi, 120)
    free = np.argwhere(~occ)
    repaired = 0
    for row, col in free[rng.choice(len(free), 12, replace=False)]:
        pose = np.r_[grid.center_of(row, col), 0.0]
        mem.update(lidar.scan(pose, NO_CIRCLES, NO_SEGMENTS, grid=grid))
        repaired += repair(field, goal).size > 0
        assert_exact(field, goal)
    assert repaired >= 10
    assert field.recomputes == 1


# --- end to end ------------------------------------------------------------------------

MAZE = [
    # The last line is grid row 0 (world y up); S start, G goal. The straight line from S
    # runs east into the closed end of the box S starts in; the way out is west.
    "########################",
    "#......................#",
    "#.###################..#",
    "#.#.................#..#",
    "#...S...............#G.#",
    "#.#.................#..#",
    "#.###################..#",
    "#......................#",
    "########################",
]


def maze_grid() -> tuple[OccupancyGrid, np.ndarray, np.ndarray]:
    lines = MAZE[::-1]
    occ = np.array([[ch == "#" for ch in line] for line in lines])
    (sr,), (sc,) = np.nonzero(np.array([[ch == "S" for ch in line] for line in lines]))
    (gr,), (gc,) = np.nonzero(np.array([[ch == "G" for ch in line] for line in lines]))
    grid = OccupancyGrid(occ, 0.5, (2.0, -1.0))
    return grid, grid.center_of(sr, sc), grid.center_of(gr, gc)


def test_repairs_made_by_carrot_leave_the_field_exact():
    grid, start, goal = maze_grid()
    res = grid.resolution
    mem = OccupancyMemory(grid.bounds, res, 0.3 * res, aligned=True)
    field = CostToGo(mem, lookahead=8 * res)
    lidar = Lidar(8 * res, 2 * math.pi, 120)
    goal_cell = field.memory.flat_of(goal)
    # Drive east into the dead end, then back out west, scanning and asking for the carrot.
    xs = np.r_[np.arange(0.0, 16.0), np.arange(15.0, -4.0, -1.0)]
    checked = 0
    for dx in xs:
        p = start + np.array([dx * res, 0.0])
        mem.update(lidar.scan(np.r_[p, 0.0], NO_CIRCLES, NO_SEGMENTS, grid=grid))
        before = (field.repairs, field.recomputes)
        carrot, cost = field.carrot(p, goal)
        if (field.repairs, field.recomputes) != before:
            assert_exact(field, goal_cell)
            checked += 1
    assert field.repairs >= 1 and checked >= 2
    # Out of the box, the carrot leads away from the goal, round the wall.
    assert math.isfinite(cost) and carrot[0] < p[0] + res
    assert np.linalg.norm(carrot - p) + cost > np.linalg.norm(goal - p) + 4 * res


def test_swarm_planner_escapes_a_dead_end_and_repeats_itself():
    grid, start, goal = maze_grid()
    scenario = scenario_from_grid(grid, start, goal, name="dead-end")
    assert grid.occupied_at(np.linspace(start, goal, 200)).any()
    planner = make("mgwo")
    first = wolfnav.simulate(scenario, planner=planner, seed=0)
    assert first.status == "reached"
    assert first.metrics.collisions == 0
    assert np.linalg.norm(first.trajectory[-1, :2] - goal) <= scenario.goal.tolerance
    assert planner.memory.aligned and planner.field.incremental
    assert planner.field.repairs >= 1
    # It drove into the box towards the goal, found its closed end and left the box
    # through its open west side, away from the goal.
    x = first.trajectory[:, 0]
    west = int(np.argmin(x))
    assert x[west] < start[0] - 1.0
    assert x[:west].max() > start[0] + 2.0
    second = wolfnav.simulate(scenario, planner=make("mgwo"), seed=0)
    assert np.array_equal(first.trajectory, second.trajectory)
