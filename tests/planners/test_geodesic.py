"""The geodesic cost-to-go over the memory grid and its carrot."""

from __future__ import annotations

import copy
import math

import numpy as np
import pytest

from wolfnav.errors import ParameterError
from wolfnav.planners import geodesic
from wolfnav.planners.field_kernel import search, whole_search
from wolfnav.planners.geodesic import CostToGo
from wolfnav.sensing.lidar import Lidar
from wolfnav.sensing.memory import OccupancyMemory


def field_of(free: np.ndarray, source: int) -> np.ndarray:
    """The cost-to-go's whole-grid search over a free grid (the outside blocked)."""
    h, w = free.shape
    counts = np.ones((h + 2, w + 2), dtype=np.int32)
    counts[1:-1, 1:-1] = ~free
    return whole_search(counts, 1, h, w, source)[0]


def test_empty_grid_distances_are_octile():
    dist = field_of(np.ones((7, 9), dtype=bool), 0)
    row, col = np.divmod(np.arange(63), 9)
    dx, dy = col, row
    octile = np.maximum(dx, dy) + (math.sqrt(2) - 1) * np.minimum(dx, dy)
    assert np.allclose(dist, octile)


def test_no_corner_cutting_and_blocked_cells_unreachable():
    free = np.ones((3, 3), dtype=bool)
    free[0, 1] = False
    free[1, 0] = False
    dist = field_of(free, 0)
    assert math.isinf(dist[4])
    assert math.isinf(dist[1]) and math.isinf(dist[3])


def memory_with_wall() -> OccupancyMemory:
    mem = OccupancyMemory((0, 0, 20, 20), 0.25, 0.6)
    lidar = Lidar(6.0, 2 * math.pi, 360)
    wall = np.array([[10.0, 2.0, 10.0, 14.0]])
    mem.update(lidar.scan(np.array([7.0, 8.0, 0.0]), np.empty((0, 3)), wall))
    return mem


def test_carrot_is_the_goal_in_plain_sight():
    mem = OccupancyMemory((0, 0, 20, 20), 0.25, 0.6)
    field = CostToGo(mem, lookahead=6.0)
    carrot, cost = field.carrot(np.array([2.0, 2.0]), np.array([15.0, 12.0]))
    assert np.allclose(carrot, [15.0, 12.0]) and cost == 0.0
    assert field.recomputes == 0


def test_carrot_leads_around_a_sensed_wall():
    mem = memory_with_wall()
    field = CostToGo(mem, lookahead=6.0)
    start, goal = np.array([7.0, 8.0]), np.array([14.0, 8.0])
    carrot, cost = field.carrot(start, goal)
    assert field.recomputes == 1
    seen = mem.occupied_points()
    assert seen[:, 1].min() > 1.0 and seen[:, 1].max() < 14.5
    # the wall is known from about y = 2 to y = 14 at x = 10: the carrot is off the
    # straight line, towards one of its ends, and the estimate is longer than straight
    assert abs(carrot[1] - 8.0) > 2.0
    assert np.linalg.norm(carrot - start) + cost > np.linalg.norm(goal - start) + 1.0
    assert mem.segments_clear(start, carrot[None, :])[0]


def test_a_robot_walled_in_beside_open_space_gets_no_way_through_the_wall():
    # A closed room; the robot close to its south wall (its cell blocked by the inflation),
    # open space connected to the goal just beyond the wall: the nearest reachable cell is
    # there, 1.1 m away, but the way out of a blocked cell may not cross the wall.
    mem = OccupancyMemory((0, 0, 20, 20), 0.25, 0.6)
    lidar = Lidar(6.0, 2 * math.pi, 720)
    room = np.array([[5, 5, 9, 5], [9, 5, 9, 9], [9, 9, 5, 9], [5, 9, 5, 5]], dtype=float)
    robot = np.array([7.0, 5.45])
    mem.update(lidar.scan(np.array([*robot, 0.0]), np.empty((0, 3)), room))
    assert mem.cell_blocked(mem.cell_of(robot)[0] * mem.width + mem.cell_of(robot)[1])
    _, cost = CostToGo(mem, lookahead=6.0).carrot(robot, np.array([15.0, 2.0]))
    assert math.isinf(cost)


def test_a_robot_beside_a_door_narrower_than_it_gets_no_way_through_the_door():
    # A closed room with a 0.8 m door in its south wall; the robot (radius 0.5, its cell
    # blocked) stands inside by the door, open space joined to the goal beyond it. Driving
    # straight through the door keeps more than half a cell from its jambs (the old rule),
    # but not the robot's clearance: there is no way out of the room.
    mem = OccupancyMemory((0, 0, 20, 20), 0.25, 0.6)
    lidar = Lidar(6.0, 2 * math.pi, 720)
    room = np.array(
        [[5, 5, 6.6, 5], [7.4, 5, 9, 5], [9, 5, 9, 9], [9, 9, 5, 9], [5, 9, 5, 5]], dtype=float
    )
    robot = np.array([6.9, 5.45])
    mem.update(lidar.scan(np.array([*robot, 0.0]), np.empty((0, 3)), room))
    assert mem.cell_blocked(mem.cell_of(robot)[0] * mem.width + mem.cell_of(robot)[1])
    goal = np.array([15.0, 2.0])
    _, cost = CostToGo(mem, lookahead=6.0, clearance=0.55).carrot(robot, goal)
    assert math.isinf(cost)
    # A door wider than the robot's clearance is a way out.
    wide = room.copy()
    wide[0, 2], wide[1, 0] = 6.2, 7.5
    mem = OccupancyMemory((0, 0, 20, 20), 0.25, 0.6)
    mem.update(lidar.scan(np.array([*robot, 0.0]), np.empty((0, 3)), wide))
    _, cost = CostToGo(mem, lookahead=6.0, clearance=0.55).carrot(robot, goal)
    assert math.isfinite(cost)


def test_field_is_not_recomputed_when_nothing_changes():
    mem = memory_with_wall()
    field = CostToGo(mem, lookahead=6.0)
    goal = np.array([14.0, 8.0])
    field.carrot(np.array([7.0, 8.0]), goal)
    for y in np.linspace(8.0, 9.0, 5):
        field.carrot(np.array([7.0, y]), goal)
    assert field.recomputes == 1


def test_a_field_too_large_for_memory_is_refused_at_the_start(monkeypatch):
    """Refused when the planner is reset, with a cell size that fits, which then works."""
    monkeypatch.setattr(geodesic, "FIELD_BUDGET_BYTES", 1 << 20)
    mem = OccupancyMemory((0.0, 0.0, 100.0, 100.0), 0.1, 0.5)  # 10^6 cells
    with pytest.raises(ParameterError, match=r"1000 x 1000 memory grid .* at least") as err:
        CostToGo(mem, lookahead=5.0)
    suggested = float(str(err.value).split("at least ")[1].split(" m")[0])
    CostToGo(OccupancyMemory((0.0, 0.0, 100.0, 100.0), suggested, 0.5), lookahead=5.0)


@pytest.mark.parametrize("rewound", [False, True])
def test_a_settled_cell_skips_the_search_call_exactly_when_the_call_would_do_nothing(rewound):
    """``_Search._settled`` answers the search's own first test: where it says settled, a
    call leaves the state as it is; elsewhere (queues left) the call pops something. Also
    after the search was rewound to a memory with a new wall (the test's key is kept from
    the last call)."""
    memory = memory_with_wall()
    paused = 0

    def paused_search() -> geodesic._Search:
        s = geodesic._Search(memory, memory.width * 20 + 50, record=True)
        s.settle(memory.width * 30 + 10)
        if rewound:
            changed = copy.deepcopy(memory)
            blocked, pad = changed.padded_blocked
            blocked[pad + 24, pad + 30 : pad + 45] = 1
            s.rewind(changed)
            assert not s.done and s._at[6] > 0  # taken back, not to the start
        return s

    s = paused_search()
    for cell in range(0, memory.height * memory.width, 7):
        before = (s._at.copy(), s.dist.copy())
        settled = s._settled(cell)
        search(s._grid, s.dist, s.pred, s._queues, s._log, s._at, cell)
        unchanged = np.array_equal(before[0], s._at) and np.array_equal(before[1], s.dist)
        assert settled == unchanged, cell
        if not settled:  # back to the paused search for the next cell
            paused += 1
            s = paused_search()
    assert 0 < paused < memory.height * memory.width // 7
