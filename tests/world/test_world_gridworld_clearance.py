"""Worlds holding an occupancy grid: clearance against shapely, bounds, shapes, validation."""

from __future__ import annotations

import numpy as np
import pytest
import shapely
from hypothesis import assume, given, settings
from hypothesis import strategies as st
from hypothesis.extra.numpy import arrays

from wolfnav.errors import ParameterError, ScenarioError
from wolfnav.world import Circle, GoalSpec, RobotSpec, Scenario, SensorSpec, SimSpec, World
from wolfnav.world.maps import OccupancyGrid
from wolfnav.world.maps.grid import CLEARANCE_WINDOW


def reference(grid: OccupancyGrid, points: np.ndarray) -> np.ndarray:
    """Signed distance to the occupied squares plus the grid's outside, by shapely."""
    x0, y0, x1, y1 = grid.bounds
    far = 100.0
    outside = shapely.difference(
        shapely.box(x0 - far, y0 - far, x1 + far, y1 + far), shapely.box(x0, y0, x1, y1)
    )
    solid = shapely.union(grid.blocked_geometry(), outside)
    edge = solid.boundary
    out = []
    for p in points:
        pt = shapely.Point(p)
        inside = solid.covers(pt) and not edge.covers(pt)
        out.append(-pt.distance(edge) if inside else pt.distance(solid))
    return np.array(out)


@settings(max_examples=60, deadline=None)
@given(
    arrays(np.bool_, st.tuples(st.integers(1, 9), st.integers(1, 9))),
    st.sampled_from([1.0, 0.5, 0.3]),
    st.integers(0, 2**31 - 1),
)
def test_grid_distance_matches_shapely(occ: np.ndarray, res: float, seed: int) -> None:
    assume(not occ.all())  # inside a grid without free cells the value is only capped
    grid = OccupancyGrid(occ, res, (-1.0, 2.0))
    rng = np.random.default_rng(seed)
    x0, y0, x1, y1 = grid.bounds
    pts = rng.uniform([x0, y0], [x1, y1], (40, 2))
    # Points on grid lines and lattice points too.
    lattice = grid.center_of(rng.integers(0, occ.shape[0], 10), rng.integers(0, occ.shape[1], 10))
    pts = np.concatenate((pts, lattice + 0.5 * res, lattice - [0.5 * res, 0.0]))
    inside = (pts > [x0 + 1e-9, y0 + 1e-9]).all(axis=1) & (pts < [x1 - 1e-9, y1 - 1e-9]).all(axis=1)
    got = grid.distance(pts)
    np.testing.assert_allclose(got[inside], reference(grid, pts[inside]), rtol=0, atol=1e-9)
    assert np.all(got[~inside] <= 1e-9)


def test_distance_window_caps_far_values() -> None:
    occ = np.zeros((60, 60), dtype=bool)
    occ[0, 0] = True
    grid = OccupancyGrid(occ)
    near = grid.distance([[1.5, 1.5]])
    assert near[0] == pytest.approx(np.hypot(0.5, 0.5))
    far = grid.distance([[40.0, 40.0]])
    # 20 cells to the outside wall, farther than the window: reported as its reach.
    assert far[0] == pytest.approx(CLEARANCE_WINDOW - 1)


def test_world_bounds_default_to_the_grid_and_must_match() -> None:
    grid = OccupancyGrid(np.zeros((4, 6), dtype=bool), 0.5, (1.0, 1.0))
    world = World(grid=grid)
    assert world.bounds == (1.0, 1.0, 4.0, 3.0)
    assert World(grid.bounds, grid=grid) == world
    with pytest.raises(ParameterError, match="bounds: with a map"):
        World((0, 0, 10, 10), grid=grid)
    with pytest.raises(ParameterError, match="bounds"):
        World()


def test_clearance_combines_grid_shapes_and_walls() -> None:
    occ = np.zeros((10, 10), dtype=bool)
    occ[5, 5] = True  # the cell [5, 6] x [5, 6]
    grid = OccupancyGrid(occ)
    world = World(None, [Circle([2.0, 2.0], 0.5)], grid)
    pts = np.array([[5.5, 3.0], [2.0, 3.0], [0.2, 8.0], [5.5, 5.5], [7.0, 7.0]])
    got = world.static_clearance(pts)
    np.testing.assert_allclose(got[:3], [2.0, 0.5, 0.2])
    assert got[3] < 0
    assert got[4] == pytest.approx(np.hypot(1.0, 1.0))
    np.testing.assert_allclose(world.clearance(pts, 0.0), got)
    # The oracle gets the grid on its own: static_shapely holds the shapes only.
    assert len(world.static_shapely()) == 1
    assert world.grid is grid


def scenario(grid: OccupancyGrid, start, goal, radius: float = 0.25) -> Scenario:
    return Scenario(
        "g",
        World(None, (), grid),
        RobotSpec(start, radius=radius),
        SensorSpec(),
        GoalSpec(goal),
        SimSpec(),
        source="map.map",
    )


def test_start_and_goal_must_be_in_free_cells() -> None:
    occ = np.zeros((6, 6), dtype=bool)
    occ[2, 3] = True
    grid = OccupancyGrid(occ, source="maze.map")
    scenario(grid, (0.5, 0.5), (5.5, 5.5))
    with pytest.raises(ScenarioError, match=r"robot.start: expected free space.*row 2, col 3"):
        scenario(grid, (3.5, 2.5), (5.5, 5.5))
    with pytest.raises(ScenarioError, match=r"MovingAI \(x, y\) = \(3, 3\)"):
        scenario(grid, (3.5, 2.5), (5.5, 5.5))
    with pytest.raises(ScenarioError, match=r"at least robot.radius 0.25.*row 2, col 3"):
        scenario(grid, (2.9, 2.5), (5.5, 5.5))
    with pytest.raises(ScenarioError, match=r"goal.position: expected a point in a free cell"):
        scenario(grid, (0.5, 0.5), (3.2, 2.7))
