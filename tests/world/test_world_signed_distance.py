"""The compiled signed distance against the analytic box distance and hand-made stacks
(each shape against shapely: ``test_world_geometry``, ``test_world_world``)."""

from __future__ import annotations

import numpy as np

from wolfnav.world import Circle, Polygon, Rectangle, World
from wolfnav.world.geometry import signed_distance

BOUNDS = (-5.0, -5.0, 25.0, 20.0)
CUP = Polygon([[10, 0], [16, 0], [16, 6], [14, 6], [14, 2], [12, 2], [12, 6], [10, 6]])
SHAPES = [Circle([2.0, 3.0], 1.5), Rectangle([4.0, 10.0], [9.0, 12.0]), CUP]


def _walls(p: np.ndarray) -> float:
    """Minus the box distance to the bounds: the distance to the nearest wall inside,
    minus the Euclidean distance to the box outside."""
    xmin, ymin, xmax, ymax = BOUNDS
    if xmin <= p[0] <= xmax and ymin <= p[1] <= ymax:
        return min(p[0] - xmin, xmax - p[0], p[1] - ymin, ymax - p[1])
    return -float(np.hypot(max(xmin - p[0], 0, p[0] - xmax), max(ymin - p[1], 0, p[1] - ymax)))


def _points(rng: np.random.Generator) -> np.ndarray:
    xmin, ymin, xmax, ymax = BOUNDS
    return np.vstack(
        [
            rng.uniform((xmin - 3, ymin - 3), (xmax + 3, ymax + 3), (300, 2)),
            rng.uniform((9, -1), (17, 7), (200, 2)),  # in and around the cup
            (CUP.points + np.roll(CUP.points, 1, axis=0)) / 2,  # on its edges
            [[13.0, 1.0], [13.0, 4.0], [2.0, 3.0]],
        ]
    )


def test_wall_clearance_is_the_box_distance():
    pts = _points(np.random.default_rng(4))
    walls = np.array([_walls(p) for p in pts])
    np.testing.assert_allclose(World(BOUNDS, SHAPES).wall_clearance(pts), walls, atol=1e-12)


def test_two_rings_and_a_disc_in_one_stack():
    """Inside one ring the distance is minus that ring's nearest edge; nothing is inf."""
    square = Rectangle([0.0, 0.0], [2.0, 2.0]).segments()
    far = Rectangle([10.0, 0.0], [11.0, 1.0]).segments()
    segments = np.ascontiguousarray(np.vstack([square, far]))
    starts = np.array([0, 4], dtype=np.intp)
    circles = np.array([[5.0, 5.0, 1.0]])
    pts = np.array([[0.5, 1.0], [10.5, 0.25], [5.0, 7.0], [3.0, 1.0]])
    got = signed_distance(pts, circles, segments, starts)
    np.testing.assert_array_equal(got, [-0.5, -0.25, 1.0, 1.0])
    assert signed_distance(np.array([[0.5, 1.0]])) == np.inf


def test_static_distance_inputs_are_copies():
    """What the simulator's compiled step takes of a world cannot change the world."""
    world = World(BOUNDS, SHAPES)
    before = world.static_clearance([[1.0, 1.0]])
    for arr in world.static_distance_inputs():
        arr[...] = 0
    assert world.static_clearance([[1.0, 1.0]]) == before
