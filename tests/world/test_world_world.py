"""World: clearance against shapely, primitives with walls and moving obstacles at time t."""

from __future__ import annotations

import numpy as np
import pytest
import shapely
from hypothesis import given, settings
from hypothesis import strategies as st

from wolfnav.errors import ParameterError
from wolfnav.world import (
    Circle,
    LinearMotion,
    Obstacle,
    Polygon,
    Rectangle,
    WaypointMotion,
    World,
)

BOUNDS = (-5.0, -5.0, 25.0, 20.0)
CUP = Polygon([[10, 0], [16, 0], [16, 6], [14, 6], [14, 2], [12, 2], [12, 6], [10, 6]])
STATIC = [Circle([2.0, 3.0], 1.5), Rectangle([4.0, 10.0], [9.0, 12.0]), CUP]


def reference_clearance(shapes, pts: np.ndarray) -> np.ndarray:
    """Per-shape signed distance with analytic circles and shapely polygons, plus the walls."""
    xmin, ymin, xmax, ymax = BOUNDS
    walls = np.minimum.reduce(
        [pts[:, 0] - xmin, xmax - pts[:, 0], pts[:, 1] - ymin, ymax - pts[:, 1]]
    )
    out = walls
    for shape in shapes:
        if isinstance(shape, Circle):
            d = np.linalg.norm(pts - shape.center, axis=1) - shape.radius
        else:
            geom = shape.to_shapely()
            d = np.array(
                [
                    -geom.exterior.distance(shapely.Point(p))
                    if geom.contains(shapely.Point(p))
                    else geom.distance(shapely.Point(p))
                    for p in pts
                ]
            )
        out = np.minimum(out, d)
    return out


@settings(max_examples=50, deadline=None)
@given(st.integers(min_value=0, max_value=2**32 - 1))
def test_static_clearance_matches_shapely_on_random_points(seed: int) -> None:
    world = World(BOUNDS, STATIC)
    pts = np.random.default_rng(seed).uniform([-5, -5], [25, 20], size=(60, 2))
    np.testing.assert_allclose(world.clearance(pts), reference_clearance(STATIC, pts), atol=1e-9)
    np.testing.assert_allclose(world.static_clearance(pts), world.clearance(pts, 7.0))


@settings(max_examples=30, deadline=None)
@given(st.integers(min_value=0, max_value=2**32 - 1))
def test_free_space_clearance_matches_shapely_union(seed: int) -> None:
    world = World(BOUNDS, STATIC)
    union = shapely.union_all(world.static_shapely())
    frame = shapely.box(*BOUNDS).exterior
    pts = np.random.default_rng(seed).uniform([-5, -5], [25, 20], size=(60, 2))
    clear = world.clearance(pts)
    free = clear > 0
    expected = np.array(
        [min(union.distance(shapely.Point(p)), frame.distance(shapely.Point(p))) for p in pts]
    )
    # Circles become 16-gons circumscribed about them (the oracle's convention): a point is
    # never farther from the polygon than from the circle, and at most r (1/cos(pi/16) - 1)
    # nearer (r <= 1.5 here).
    slack = 1.5 * (1 / np.cos(np.pi / 16) - 1)
    assert np.all(expected[free] <= clear[free] + 1e-9)
    assert np.all(clear[free] - expected[free] <= slack + 1e-9)
    inside = np.array([union.contains(shapely.Point(p)) for p in pts])
    assert np.all(clear[inside] <= slack)


def test_clearance_is_negative_outside_the_bounds() -> None:
    world = World(BOUNDS, [])
    np.testing.assert_allclose(
        world.clearance([[-6, 0], [30, 25], [0, 0]]), [-1.0, -np.hypot(5, 5), 5]
    )
    assert world.clearance(np.zeros((4, 3, 2))).shape == (4, 3)


def test_primitives_include_walls_and_cached_static_part() -> None:
    world = World(BOUNDS, STATIC)
    prims = world.primitives(0.0)
    assert prims.circles.shape == (1, 3)
    assert prims.segments.shape == (4 + 8 + 4, 4)
    walls = {tuple(s) for s in Rectangle(BOUNDS[:2], BOUNDS[2:]).segments()}
    assert walls <= {tuple(s) for s in prims.segments}
    assert world.primitives(5.0) is prims
    assert not prims.segments.flags.writeable


def test_primitives_move_the_moving_obstacles() -> None:
    mover = Obstacle(Circle([0.0, 0.0], 1.0), LinearMotion([1.0, 0.5]))
    patrol = Obstacle(
        Rectangle([10.0, 10.0], [11.0, 11.0]), WaypointMotion([[0, 0], [4, 0]], 2.0, loop=True)
    )
    world = World(BOUNDS, [*STATIC, mover, patrol])
    assert world.static_obstacles == tuple(Obstacle(s) for s in STATIC)
    assert world.moving_obstacles == (mover, patrol)
    prims = world.primitives(2.0)
    assert prims.circles.shape == (2, 3)
    np.testing.assert_allclose(prims.circles[1], [2.0, 1.0, 1.0])
    moved = Rectangle([14.0, 10.0], [15.0, 11.0]).segments()
    np.testing.assert_allclose(prims.segments[-4:], moved)
    np.testing.assert_allclose(world.primitives(0.0).circles[1], [0.0, 0.0, 1.0])
    np.testing.assert_allclose(world.moving_velocities(2.0), [[1.0, 0.5], [-2.0, 0.0]])


def test_clearance_with_moving_obstacles_equals_frozen_world() -> None:
    mover = Obstacle(Circle([0.0, 15.0], 1.0), LinearMotion([1.0, 0.0]))
    patrol = Obstacle(
        Polygon([[18, 10], [20, 10], [19, 12]]),
        WaypointMotion([[0, 0], [0, -6], [3, -6]], 1.5, loop=True),
    )
    world = World(BOUNDS, [*STATIC, mover, patrol])
    pts = np.random.default_rng(11).uniform([-5, -5], [25, 20], size=(300, 2))
    for t in (0.0, 3.0, 8.5, 40.0):
        frozen = World(BOUNDS, world.shapes_at(t))
        np.testing.assert_allclose(world.clearance(pts, t), frozen.clearance(pts), atol=1e-12)
        moving_only = World(BOUNDS, [o.shape_at(t) for o in world.moving_obstacles])
        expected = np.minimum(moving_only.clearance(pts), world.static_clearance(pts))
        np.testing.assert_allclose(world.clearance(pts, t), expected, atol=1e-12)
        assert np.all(world.moving_clearance(pts, t) >= world.clearance(pts, t))
    np.testing.assert_allclose(world.moving_clearance([[3.0, 15.0]], 3.0), [-1.0])
    assert np.isinf(World(BOUNDS, STATIC).moving_clearance([[0, 0]], 1.0)).all()


def test_overlapping_obstacles_are_inside_their_union() -> None:
    world = World(BOUNDS, [Rectangle([0, 0], [4, 4]), Rectangle([2, 2], [6, 6])])
    assert world.clearance([[3.0, 3.0]])[0] < 0
    assert world.clearance([[7.0, 6.0]])[0] == pytest.approx(1.0)


def test_world_rejects_bad_input() -> None:
    with pytest.raises(ParameterError, match="bounds: expected xmin < xmax"):
        World((0, 0, 0, 1))
    with pytest.raises(ParameterError, match=r"obstacles\[0\]"):
        World(BOUNDS, ["circle"])  # type: ignore[list-item]


def test_world_equality_and_static_shapely() -> None:
    a = World(BOUNDS, STATIC)
    assert a == World(list(BOUNDS), [Obstacle(s) for s in STATIC])
    assert a != World(BOUNDS, STATIC[:2])
    geoms = a.static_shapely()
    assert len(geoms) == 3
    assert geoms[1].equals(shapely.box(4, 10, 9, 12))


def test_moving_gap_is_the_moving_clearance() -> None:
    mover = Obstacle(Circle([0.0, 0.0], 1.0), LinearMotion([1.0, 0.5]))
    world = World(BOUNDS, [*STATIC, mover])
    rng = np.random.default_rng(5)
    for point in rng.uniform(-5, 25, (50, 2)):
        t = float(rng.uniform(0, 5))
        assert world.moving_gap(point, t) == float(world.moving_clearance(point[None], t)[0])
