"""The compiled motions against hand-computed reflections and a walk along the path."""

from __future__ import annotations

import math

import numpy as np
import pytest

from wolfnav.world import Circle, LinearMotion, MotionGroup, Rectangle, WaypointMotion
from wolfnav.world.world import _ShapeSet

BOUNDS = (0.0, 0.0, 20.0, 10.0)


def test_free_linear_motion_is_v_times_t():
    mo = LinearMotion([0.3, -1.5])
    for t in (0.0, 2.5, 400.0, -3.0):
        np.testing.assert_allclose(mo.offset(t), [0.3 * t, -1.5 * t], rtol=1e-15)
        np.testing.assert_array_equal(mo.velocity(t), [0.3, -1.5])


def test_bouncing_point_reflects_off_the_walls():
    """A point at (2, 5) moving (3, 1.25) m/s in [0, 20] x [0, 10]: x meets 20 at t = 6, 0
    at t = 12 2/3 and 20 again at t = 19 1/3; y meets 10 at t = 4, 0 at t = 12, 10 at 20."""
    mo = LinearMotion([3.0, 1.25], bounce=True, bounds=BOUNDS, extent=(2.0, 5.0, 2.0, 5.0))
    cases = {
        1.0: ([5.0 - 2.0, 6.25 - 5.0], [3.0, 1.25]),
        6.0: ([18.0, 2.5], [-3.0, -1.25]),  # at a reflection: the velocity after it
        7.0: ([15.0, 1.25], [-3.0, -1.25]),
        13.0: ([-1.0, -3.75], [3.0, 1.25]),
        20.0: ([16.0, 5.0], [-3.0, -1.25]),  # (y reflects at t = 20)
    }
    for t, (off, vel) in cases.items():
        np.testing.assert_allclose(mo.offset(t), off, atol=1e-12)
        np.testing.assert_array_equal(mo.velocity(t), vel)


def test_bouncing_shape_stays_inside_and_a_full_width_axis_stays_put():
    mo = LinearMotion([1.5, -0.5], bounce=True, bounds=BOUNDS, extent=(0.0, 2.0, 20.0, 3.0))
    for t in np.linspace(0, 100, 101):
        off = mo.offset(float(t))
        assert off[0] == 0.0 and mo.velocity(float(t))[0] == 0.0
        assert -2.0 - 1e-12 <= off[1] <= 7.0 + 1e-12


def _walk(points: np.ndarray, speed: float, loop: bool, t: float) -> np.ndarray:
    """The reference: step along the polyline, one segment at a time."""
    ring = np.vstack([points, points[:1]]) if loop else points
    lengths = np.hypot(*np.diff(ring, axis=0).T)
    left = speed * t
    if loop:
        left %= lengths.sum()
    left = min(max(left, 0.0), lengths.sum())
    for k, length in enumerate(lengths):
        if left <= length or k == len(lengths) - 1:
            frac = 0.0 if length == 0 else min(left / length, 1.0)
            return ring[k] + frac * (ring[k + 1] - ring[k]) - points[0]
        left -= length
    raise AssertionError


@pytest.mark.parametrize("loop", [True, False])
def test_waypoints_follow_the_polyline(loop):
    rng = np.random.default_rng(3)
    pts = np.array([[1.0, 1.0], [1.0, 1.0], [4.0, 5.0], [9.0, 5.0], [9.0, 2.0]])
    mo = WaypointMotion(pts, speed=0.7, loop=loop)
    for t in np.concatenate([[0.0, 5.0 / 0.7, 1e-9, -2.0], rng.uniform(0, 80, 100)]):
        np.testing.assert_allclose(mo.offset(float(t)), _walk(pts, 0.7, loop, float(t)), atol=1e-9)
        speed = float(np.hypot(*mo.velocity(float(t))))
        moving = loop or 0 <= 0.7 * t < mo.path_length
        assert math.isclose(speed, 0.7 if moving else 0.0, abs_tol=1e-12)


def test_group_evaluates_in_input_order():
    motions = [
        WaypointMotion([[0.0, 0.0], [3.0, 4.0]], speed=1.0),
        LinearMotion([1.0, 0.0]),
        LinearMotion([0.5, 0.5], bounce=True, bounds=BOUNDS, extent=(1.0, 1.0, 2.0, 2.0)),
    ]
    offsets, velocities = MotionGroup(motions).evaluate(3)
    for i, mo in enumerate(motions):
        np.testing.assert_array_equal(offsets[i], mo.offset(3.0))
        np.testing.assert_array_equal(velocities[i], mo.velocity(3.0))


def test_moved_shapes_are_the_translated_shapes():
    rng = np.random.default_rng(8)
    shapes = [Circle(rng.uniform(0, 9, 2), 0.5), Rectangle([1.0, 1.0], [2.0, 3.0])]
    shapes += [Circle(rng.uniform(0, 9, 2), 1.2), Rectangle([4.0, 1.0], [5.5, 2.0])]
    offsets = rng.normal(0, 3, (len(shapes), 2))
    circles, segments = _ShapeSet(shapes).moved(offsets)
    moved = [s.translated(o) for s, o in zip(shapes, offsets, strict=True)]
    np.testing.assert_allclose(circles, [[*moved[0].center, 0.5], [*moved[2].center, 1.2]])
    np.testing.assert_allclose(segments, np.vstack([moved[1].segments(), moved[3].segments()]))
