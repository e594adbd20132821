"""Shapes: exact signed distances against analytic values and shapely, segments, translation."""

from __future__ import annotations

import math

import numpy as np
import pytest
import shapely
from hypothesis import given, settings
from hypothesis import strategies as st

from wolfnav.errors import ParameterError
from wolfnav.world import Circle, Polygon, Primitives, Rectangle

# A "U" cup opening upwards: concave, with a notch between x = 1 and x = 3 above y = 1.
CUP = [[0, 0], [4, 0], [4, 4], [3, 4], [3, 1], [1, 1], [1, 4], [0, 4]]


def reference_sdf(shape_geom: shapely.Geometry, pts: np.ndarray) -> np.ndarray:
    """Signed distance via shapely: distance outside, minus boundary distance inside."""
    out = []
    for x, y in pts:
        p = shapely.Point(x, y)
        if shape_geom.contains(p):
            out.append(-shape_geom.exterior.distance(p))
        else:
            out.append(shape_geom.distance(p))
    return np.array(out)


def test_circle_signed_distance_is_analytic() -> None:
    c = Circle([1.0, 2.0], 1.5)
    pts = np.array([[1.0, 2.0], [4.0, 2.0], [1.0, 3.5], [1.0, -1.0], [2.0, 3.0]])
    expected = np.array([-1.5, 1.5, 0.0, 1.5, math.sqrt(2) - 1.5])
    np.testing.assert_allclose(c.signed_distance(pts), expected, atol=1e-12)
    assert c.segments().shape == (0, 4)
    assert c.bbox() == (-0.5, 0.5, 2.5, 3.5)


def test_rectangle_signed_distance_is_analytic() -> None:
    r = Rectangle([0.0, 0.0], [4.0, 2.0])
    pts = np.array([[2.0, 1.0], [0.5, 1.0], [5.0, 1.0], [7.0, 6.0], [4.0, 2.0], [2.0, -3.0]])
    expected = np.array([-1.0, -0.5, 1.0, 5.0, 0.0, 3.0])
    np.testing.assert_allclose(r.signed_distance(pts), expected, atol=1e-12)
    assert r.bbox() == (0.0, 0.0, 4.0, 2.0)


def test_concave_polygon_signed_distance_analytic_points() -> None:
    cup = Polygon(CUP)
    pts = np.array(
        [
            [2.0, 3.0],  # in the notch: outside, 1 from both inner walls
            [2.0, 0.5],  # in the base: inside, 0.5 from the bottom and the notch floor
            [0.5, 3.0],  # in the left arm: inside, 0.5 from either side
            [-2.0, 2.0],  # left of the cup
            [5.0, 5.0],  # beyond the top-right corner
            [3.0, 1.0],  # on the inner corner vertex
        ]
    )
    expected = np.array([1.0, -0.5, -0.5, 2.0, math.sqrt(2), 0.0])
    np.testing.assert_allclose(cup.signed_distance(pts), expected, atol=1e-12)


@settings(max_examples=60, deadline=None)
@given(st.integers(min_value=0, max_value=2**32 - 1), st.booleans())
def test_polygon_signed_distance_matches_shapely(seed: int, reverse: bool) -> None:
    rng = np.random.default_rng(seed)
    points = CUP[::-1] if reverse else CUP
    cup = Polygon(points)
    pts = rng.uniform(-2.0, 6.0, size=(40, 2))
    np.testing.assert_allclose(
        cup.signed_distance(pts), reference_sdf(shapely.Polygon(CUP), pts), atol=1e-9
    )


@settings(max_examples=40, deadline=None)
@given(st.integers(min_value=0, max_value=2**32 - 1))
def test_rectangle_signed_distance_matches_shapely(seed: int) -> None:
    rng = np.random.default_rng(seed)
    lo = rng.uniform(-5, 5, size=2)
    hi = lo + rng.uniform(0.1, 5, size=2)
    rect = Rectangle(lo, hi)
    pts = rng.uniform(-8, 12, size=(40, 2))
    np.testing.assert_allclose(
        rect.signed_distance(pts), reference_sdf(rect.to_shapely(), pts), atol=1e-9
    )
    poly = Polygon(rect.corners())
    np.testing.assert_allclose(rect.signed_distance(pts), poly.signed_distance(pts), atol=1e-9)


def test_signed_distance_keeps_leading_shape() -> None:
    grid = np.stack(np.meshgrid(np.linspace(-1, 5, 4), np.linspace(-1, 5, 3)), axis=-1)
    for shape in (Circle([1, 1], 1), Rectangle([0, 0], [1, 2]), Polygon(CUP)):
        assert shape.signed_distance(grid).shape == (3, 4)
        assert shape.signed_distance([0.3, 0.2]).shape == ()
    with pytest.raises(ParameterError, match="points"):
        Circle([0, 0], 1).signed_distance(np.zeros((3, 3)))


def test_segments_form_closed_rings() -> None:
    rect = Rectangle([0, 0], [2, 1])
    segs = rect.segments()
    assert segs.shape == (4, 4)
    np.testing.assert_array_equal(segs[:, 2:], np.roll(segs[:, :2], -1, axis=0))
    assert {tuple(p) for p in segs[:, :2]} == {(0, 0), (2, 0), (2, 1), (0, 1)}
    cup = Polygon(CUP)
    segs = cup.segments()
    assert segs.shape == (8, 4)
    np.testing.assert_array_equal(segs[:, :2], np.array(CUP, dtype=float))
    np.testing.assert_array_equal(segs[-1], [0, 4, 0, 0])


def test_translated_moves_everything_and_keeps_type() -> None:
    offset = np.array([2.5, -1.0])
    pts = np.random.default_rng(0).uniform(-3, 7, size=(30, 2))
    for shape in (Circle([1, 1], 1), Rectangle([0, 0], [1, 2]), Polygon(CUP)):
        moved = shape.translated(offset)
        assert type(moved) is type(shape)
        np.testing.assert_allclose(
            moved.signed_distance(pts + offset), shape.signed_distance(pts), atol=1e-12
        )
        np.testing.assert_allclose(np.array(moved.bbox()), np.array(shape.bbox()) + [*offset] * 2)
        if not isinstance(shape, Circle):
            np.testing.assert_allclose(
                moved.segments(), shape.segments() + np.tile(offset, 2), atol=1e-12
            )
    assert Circle([0, 0], 1).translated([1, 1]) == Circle([1, 1], 1)


def test_to_shapely_matches_shape() -> None:
    assert Rectangle([0, 0], [2, 3]).to_shapely().area == pytest.approx(6.0)
    assert Polygon(CUP).to_shapely().area == pytest.approx(16 - 6)
    assert Circle([0, 0], 2).to_shapely().area == pytest.approx(4 * math.pi, rel=1e-3)


def test_polygon_accepts_either_orientation_and_drops_repeats() -> None:
    ccw = Polygon([[0, 0], [1, 0], [1, 1]])
    assert Polygon([[0, 0], [1, 0], [1, 1], [0, 0]]) == ccw
    assert Polygon([[0, 0], [0, 0], [1, 0], [1, 1]]) == ccw
    cw = Polygon([[1, 1], [1, 0], [0, 0]])
    pts = np.array([[0.7, 0.3], [2.0, 2.0]])
    np.testing.assert_allclose(cw.signed_distance(pts), ccw.signed_distance(pts))
    assert ccw.signed_distance([0.7, 0.3]) < 0


@pytest.mark.parametrize(
    ("make", "fragment"),
    [
        (lambda: Circle([0, 0], -1), "radius: expected a positive number, got -1"),
        (lambda: Circle([0, 0], 0), "radius: expected a positive number"),
        (lambda: Circle([np.nan, 0], 1), "center: expected finite coordinates"),
        (lambda: Circle([0, 0, 0], 1), "center: expected a point [x, y]"),
        (lambda: Rectangle([1, 0], [1, 2]), "max: expected greater than min"),
        (lambda: Polygon([[0, 0], [1, 0]]), "points: expected at least 3 points, got 2"),
        (lambda: Polygon([[0, 0], [1, 1], [2, 2]]), "positive area"),
        (lambda: Polygon([[0, 0], [1, 1], [1, 0], [0, 1]]), "self-intersecting"),
    ],
)
def test_invalid_shapes_raise_parameter_error(make, fragment: str) -> None:
    with pytest.raises(ParameterError) as info:
        make()
    assert fragment in str(info.value)


def test_primitives_distance_and_concat() -> None:
    prims = Primitives.concat(
        [Circle([0, 0], 1).primitives(), Rectangle([3, 0], [4, 1]).primitives()]
    )
    assert prims.circles.shape == (1, 3)
    assert prims.segments.shape == (4, 4)
    np.testing.assert_allclose(prims.distance([[0, 0], [2, 0.5], [3.5, 0.5]]), [-1.0, 1.0, 0.5])
    assert np.isinf(Primitives.empty().distance([[0, 0]])).all()
    assert Primitives.concat([]) == Primitives.empty()


def test_shapes_are_frozen_and_hashable() -> None:
    c = Circle([0, 0], 1)
    with pytest.raises(AttributeError):
        c.radius = 2.0  # type: ignore[misc]
    with pytest.raises(ValueError, match="read-only"):
        c.center[0] = 5.0
    assert len({c, Circle([0, 0], 1), Circle([0, 0], 2)}) == 2
