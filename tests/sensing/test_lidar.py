"""Tests of the range sensor: analytic scenes, a shapely reference, the Lidar wrapper."""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest
from hypothesis import assume, given, settings
from hypothesis import strategies as st
from shapely.geometry import LineString, Point

from wolfnav.errors import ParameterError
from wolfnav.sensing import Lidar, Scan, cast_rays

NO_CIRCLES = np.empty((0, 3))
NO_SEGMENTS = np.empty((0, 4))


def rect_segments(x0: float, y0: float, x1: float, y1: float) -> np.ndarray:
    """The four edges of an axis-aligned rectangle, counter-clockwise."""
    return np.array([[x0, y0, x1, y0], [x1, y0, x1, y1], [x1, y1, x0, y1], [x0, y1, x0, y0]])


# --- a slow, independent reference -------------------------------------------------------


def reference_ranges(origin, angles, max_range, circles, segments):
    """Per-beam ranges by shapely (segments) and scalar closed forms (circles).

    Also returns a mask of the beams that are well conditioned (far from grazing an
    endpoint, a tangent, a near-parallel segment or the end of the range), where two
    correct implementations must agree to rounding.
    """
    ox, oy = float(origin[0]), float(origin[1])
    ranges, ok = [], []
    for a in angles:
        dx, dy = math.cos(a), math.sin(a)
        best, good = math.inf, True
        reach = max_range + 1.0
        ray = LineString([(ox, oy), (ox + reach * dx, oy + reach * dy)])
        for x1, y1, x2, y2 in segments:
            inter = ray.intersection(LineString([(x1, y1), (x2, y2)]))
            if not inter.is_empty:
                best = min(best, Point(ox, oy).distance(inter))
                sx, sy = x2 - x1, y2 - y1
                if abs(dx * sy - dy * sx) < 1e-6 * math.hypot(sx, sy):
                    good = False  # a grazing hit: t is ill-conditioned
            for ex, ey in ((x1, y1), (x2, y2)):
                along = dx * (ex - ox) + dy * (ey - oy)
                if abs(dx * (ey - oy) - dy * (ex - ox)) < 1e-6 and -1e-6 < along < reach:
                    good = False  # hit or miss decided at an endpoint
        for cx, cy, r in circles:
            fx, fy = cx - ox, cy - oy
            along = fx * dx + fy * dy
            h = dx * fy - dy * fx
            if abs(abs(h) - r) < 1e-6:
                good = False
            if abs(h) <= r:
                t = along - math.sqrt(r * r - h * h)
                if t >= 0.0:
                    best = min(best, t)
        if abs(best - max_range) < 1e-6:
            good = False  # a hit at the very end of the range
        ranges.append(min(best, max_range))
        ok.append(good)
    return np.array(ranges), np.array(ok)


def clearance(origin, circles, segments) -> float:
    """Distance from the origin to the nearest obstacle (negative inside a circle)."""
    p = Point(float(origin[0]), float(origin[1]))
    d = math.inf
    for x1, y1, x2, y2 in segments:
        d = min(d, p.distance(LineString([(x1, y1), (x2, y2)])))
    for cx, cy, r in circles:
        d = min(d, math.hypot(cx - origin[0], cy - origin[1]) - r)
    return d


coord = st.floats(-10.0, 10.0, allow_nan=False, allow_infinity=False)
segment_st = st.tuples(coord, coord, coord, coord).filter(
    lambda s: math.hypot(s[2] - s[0], s[3] - s[1]) > 1e-3
)
circle_st = st.tuples(coord, coord, st.floats(0.05, 3.0))


@settings(max_examples=150, deadline=None)
@given(
    origin=st.tuples(st.floats(-5, 5), st.floats(-5, 5)),
    segments=st.lists(segment_st, max_size=10),
    circles=st.lists(circle_st, max_size=5),
    angles=st.lists(st.floats(-math.pi, math.pi), min_size=1, max_size=24),
    max_range=st.floats(1.0, 20.0),
)
def test_matches_reference_on_random_scenes(origin, segments, circles, angles, max_range):
    assume(clearance(origin, circles, segments) > 1e-3)
    segs = np.array(segments, dtype=float).reshape(-1, 4)
    circ = np.array(circles, dtype=float).reshape(-1, 3)
    got = cast_rays(origin, angles, max_range, circ, segs)
    want, ok = reference_ranges(origin, angles, max_range, circ, segs)
    np.testing.assert_allclose(got[ok], want[ok], rtol=1e-9, atol=0.0)


def test_matches_reference_on_a_big_seeded_scene():
    """Many beams and more segments than the culling threshold, most of them far away."""
    rng = np.random.default_rng(7)
    mids = rng.uniform(-30, 30, (150, 2))
    half = rng.uniform(-1.5, 1.5, (150, 2))
    segs = np.hstack((mids - half, mids + half))
    circ = np.column_stack((rng.uniform(-12, 12, (12, 2)), rng.uniform(0.2, 1.5, 12)))
    origin = np.array([0.3, -0.2])
    assert clearance(origin, circ, segs) > 1e-3
    angles = np.linspace(-math.pi, math.pi, 360, endpoint=False) + 1e-3
    got = cast_rays(origin, angles, 8.0, circ, segs)
    want, ok = reference_ranges(origin, angles, 8.0, circ, segs)
    assert ok.mean() > 0.9 and (want[ok] < 8.0).sum() > 50
    np.testing.assert_allclose(got[ok], want[ok], rtol=1e-9, atol=0.0)


def test_culling_does_not_change_results():
    rng = np.random.default_rng(3)
    near = np.array([[2.0, -1.0, 2.0, 1.0], [-3.0, 2.0, 1.0, 3.0], [-1, -4, -4, -1]], float)
    far = np.hstack((rng.uniform(40, 60, (80, 2)), rng.uniform(40, 60, (80, 2))))
    long_wall = np.array([[-100.0, 5.5, 100.0, 5.5]])
    angles = np.linspace(-math.pi, math.pi, 90, endpoint=False)
    few = cast_rays([0, 0], angles, 6.0, NO_CIRCLES, np.vstack((near, long_wall)))
    many = cast_rays([0, 0], angles, 6.0, NO_CIRCLES, np.vstack((far, near, long_wall, far)))
    np.testing.assert_array_equal(few, many)
    assert (few < 6.0).sum() > 30


# --- analytic scenes -------------------------------------------------------------------


def test_circle_straight_ahead():
    assert cast_rays([0, 0], [0.0], 10.0, [[5.0, 0.0, 1.0]], NO_SEGMENTS)[0] == 4.0
    o = np.array([1.0, 2.0])
    c = o + 7.0 * np.array([math.cos(0.7), math.sin(0.7)])
    got = cast_rays(o, [0.7], 10.0, [[c[0], c[1], 2.0]], NO_SEGMENTS)
    assert got[0] == pytest.approx(5.0, rel=1e-12)


def test_circle_off_axis_chord():
    # Beam along +x, circle centred at (6, 0.6), r = 1: hit at x = 6 − √(1 − 0.36) = 5.2.
    got = cast_rays([0, 0], [0.0], 10.0, [[6.0, 0.6, 1.0]], NO_SEGMENTS)
    assert got[0] == pytest.approx(5.2, rel=1e-12)


def test_wall_perpendicular():
    wall = [[3.0, -5.0, 3.0, 5.0]]
    angles = np.linspace(-1.0, 1.0, 41)
    got = cast_rays([0, 0], angles, 10.0, NO_CIRCLES, wall)
    np.testing.assert_allclose(got, 3.0 / np.cos(angles), rtol=1e-12)
    assert got[20] == 3.0


def test_wall_at_45_degrees():
    wall = [[4.0, -2.0, -2.0, 4.0]]  # the line x + y = 2
    angles = np.linspace(-0.4, math.pi / 2 + 0.4, 37)
    got = cast_rays([0, 0], angles, 10.0, NO_CIRCLES, wall)
    want = 2.0 / (np.cos(angles) + np.sin(angles))
    np.testing.assert_allclose(got, want, rtol=1e-12)
    assert cast_rays([0, 0], [math.pi / 4], 10.0, NO_CIRCLES, wall)[0] == pytest.approx(
        math.sqrt(2.0), rel=1e-14
    )


def test_room_from_inside():
    room = rect_segments(0.0, 0.0, 4.0, 3.0)
    o = np.array([1.0, 2.0])
    four = cast_rays(o, [0.0, math.pi / 2, math.pi, -math.pi / 2], 10.0, NO_CIRCLES, room)
    np.testing.assert_allclose(four, [3.0, 1.0, 1.0, 2.0], rtol=1e-14)
    angles = np.linspace(-math.pi, math.pi, 360, endpoint=False) + 0.01
    c, s = np.cos(angles), np.sin(angles)
    tx = np.where(c > 0, (4.0 - o[0]) / c, (0.0 - o[0]) / c)
    ty = np.where(s > 0, (3.0 - o[1]) / s, (0.0 - o[1]) / s)
    got = cast_rays(o, angles, 10.0, NO_CIRCLES, room)
    np.testing.assert_allclose(got, np.minimum(tx, ty), rtol=1e-12)
    assert got.max() < 10.0


def test_miss_and_beyond_range_return_max_range():
    got = cast_rays([0, 0], [math.pi, 0.0], 3.0, [[5.0, 0.0, 1.0]], [[-10, 5, 10, 5]])
    assert got.tolist() == [3.0, 3.0]
    got = cast_rays([0, 0], [0.0, math.pi / 2], 10.0, NO_CIRCLES, NO_SEGMENTS)
    assert got.tolist() == [10.0, 10.0]


def test_hit_just_inside_range():
    got = cast_rays([0, 0], [0.0], 4.0 + 1e-9, [[5.0, 0.0, 1.0]], NO_SEGMENTS)
    assert got[0] == 4.0


def test_nearest_obstacle_wins():
    circles = [[8.0, 0.0, 1.0], [4.0, 0.0, 0.5]]
    segments = [[6.0, -1.0, 6.0, 1.0], [2.0, 3.0, 2.0, 4.0]]
    assert cast_rays([0, 0], [0.0], 10.0, circles, segments)[0] == 3.5
    assert cast_rays([0, 0], [0.0], 10.0, circles[:1], segments)[0] == 6.0


def test_tangent_rays():
    circle = [[5.0, 1.0, 1.0]]  # touches the x axis at (5, 0)
    got = cast_rays([0, 0], [0.0, -1e-3, 1e-3], 10.0, circle, NO_SEGMENTS)
    assert got[0] == 5.0
    assert got[1] == 10.0
    assert got[2] < 5.0
    # A tangent in general position (inexact in floating point) still counts as a hit.
    d, r, phi = 7.0, 1.5, 0.9
    centre = [d * math.cos(phi), d * math.sin(phi), r]
    for side in (1.0, -1.0):
        a = phi + side * math.asin(r / d)
        got = cast_rays([0, 0], [a], 10.0, [centre], NO_SEGMENTS)[0]
        assert got == pytest.approx(math.sqrt(d * d - r * r), rel=1e-6)


def test_point_circle_is_hit_only_dead_on():
    got = cast_rays([0, 0], [0.0, 1e-9], 10.0, [[4.0, 0.0, 0.0]], NO_SEGMENTS)
    assert got.tolist() == [4.0, 10.0]


def test_origin_inside_or_on_a_circle_returns_zero():
    angles = np.linspace(-math.pi, math.pi, 16)
    for circle in ([0.5, 0.0, 1.0], [1.0, 0.0, 1.0], [3.0, 4.0, 5.0]):
        got = cast_rays([0, 0], angles, 10.0, [circle, [8.0, 0.0, 1.0]], [[2, -1, 2, 1]])
        np.testing.assert_array_equal(got, np.zeros(16))


def test_origin_on_a_segment_returns_zero():
    angles = np.linspace(-math.pi, math.pi, 16)
    for seg in ([-1.0, 0.0, 5.0, 0.0], [0.0, 0.0, 2.0, 3.0], [-1.0, -1.0, 1.0, 1.0]):
        got = cast_rays([0, 0], angles, 10.0, [[5.0, 5.0, 1.0]], [[2, -1, 2, 1], seg])
        np.testing.assert_array_equal(got, np.zeros(16))


def test_parallel_and_collinear_beams():
    seg = [[2.0, 1.0, 5.0, 1.0]]
    assert cast_rays([0, 0], [0.0, math.pi], 10.0, NO_CIRCLES, seg).tolist() == [10.0, 10.0]
    for s in ([2.0, 0.0, 5.0, 0.0], [5.0, 0.0, 2.0, 0.0]):
        # Along the segment: the first point of the overlap is the nearer endpoint.
        got = cast_rays([0, 0], [0.0, math.pi, 0.3], 10.0, NO_CIRCLES, [s])
        assert got.tolist() == [2.0, 10.0, 10.0]
    diag = [[1.0, 1.0, 3.0, 3.0]]
    got = cast_rays([0, 0], [math.pi / 4], 10.0, NO_CIRCLES, diag)[0]
    assert got == pytest.approx(math.sqrt(2.0), rel=1e-12)


def test_zero_length_segment_is_a_point():
    got = cast_rays([0, 0], [0.0, 0.1], 10.0, NO_CIRCLES, [[3.0, 0.0, 3.0, 0.0]])
    assert got.tolist() == [3.0, 10.0]


def test_hits_exactly_at_endpoints_and_vertices():
    for seg in ([3.0, 0.0, 3.0, 5.0], [3.0, -5.0, 3.0, 0.0], [3.0, 0.0, 6.0, -2.0]):
        assert cast_rays([0, 0], [0.0], 10.0, NO_CIRCLES, [seg])[0] == 3.0
    corner = [[2.0, 2.0, 4.0, 2.0], [2.0, 2.0, 2.0, 4.0]]
    got = cast_rays([0, 0], [math.pi / 4], 10.0, NO_CIRCLES, corner)[0]
    assert got == pytest.approx(2.0 * math.sqrt(2.0), rel=1e-12)
    a = math.atan2(1.0, 3.0)
    for seg in ([3.0, 1.0, 5.0, 1.0], [5.0, 1.0, 3.0, 1.0], [3.0, 1.0, 3.0, 4.0]):
        got = cast_rays([0, 0], [a], 10.0, NO_CIRCLES, [seg])[0]
        assert got == pytest.approx(math.sqrt(10.0), rel=1e-12)
    # Just past an endpoint (well beyond the 1e-10 tolerance) the beam misses.
    assert cast_rays([0, 0], [-1e-6], 10.0, NO_CIRCLES, [[3.0, 0.0, 3.0, 5.0]])[0] == 10.0


def test_empty_inputs_and_shapes():
    angles = np.linspace(0, 1, 5)
    for circles, segments in (([], []), (NO_CIRCLES, NO_SEGMENTS), (np.empty(0), None)):
        segs = [] if segments is None else segments
        got = cast_rays([0, 0], angles, 2.5, circles, segs)
        assert got.shape == (5,) and got.dtype == np.float64
        assert (got == 2.5).all()
    assert cast_rays([0, 0], [], 5.0, [[2, 0, 1]], [[1, -1, 1, 1]]).shape == (0,)
    only_circles = cast_rays([0, 0], [0.0], 9.0, [[3, 0, 1]], [])
    only_segments = cast_rays([0, 0], [0.0], 9.0, [], [[3, -1, 3, 1]])
    assert only_circles[0] == 2.0 and only_segments[0] == 3.0


def test_integer_inputs_are_accepted():
    got = cast_rays((0, 0), [0], 10, [(5, 0, 1)], [(3, -5, 3, 5)])
    assert got.tolist() == [3.0]


@pytest.mark.parametrize(
    "kwargs",
    [
        {"origin": [0, 0, 0]},
        {"origin": [np.nan, 0]},
        {"angles": [[0.0, 1.0]]},
        {"angles": [0.0, np.inf]},
        {"max_range": 0.0},
        {"max_range": -1.0},
        {"max_range": np.nan},
        {"max_range": np.inf},
        {"max_range": "far"},
        {"circles": [[1.0, 2.0]]},
        {"circles": [[1.0, 2.0, -0.5]]},
        {"circles": [[np.nan, 2.0, 0.5]]},
        {"segments": [[1.0, 2.0, 3.0]]},
        {"segments": [1.0, 2.0, 3.0, 4.0]},
        {"segments": [[1.0, 2.0, np.inf, 4.0]]},
    ],
)
def test_bad_inputs_raise(kwargs):
    args = {
        "origin": [0.0, 0.0],
        "angles": [0.0],
        "max_range": 5.0,
        "circles": [[3.0, 0.0, 1.0]],
        "segments": [[2.0, -1.0, 2.0, 1.0]],
    }
    args.update(kwargs)
    with pytest.raises(ParameterError):
        cast_rays(**args)


# --- Lidar and Scan --------------------------------------------------------------------


@pytest.mark.parametrize(
    "args",
    [
        (0.0, 1.0, 10),
        (-1.0, 1.0, 10),
        (math.inf, 1.0, 10),
        (math.nan, 1.0, 10),
        (5.0, 0.0, 10),
        (5.0, -1.0, 10),
        (5.0, 7.0, 10),
        (5.0, math.nan, 10),
        (5.0, 1.0, 0),
        (5.0, 1.0, -3),
        (5.0, 1.0, 2.5),
        (5.0, 1.0, True),
        (5.0, 1.0, "8"),
        (5.0, 1.0, 10, -0.1),
        (5.0, 1.0, 10, math.nan),
        (5.0, 1.0, 10, math.inf),
    ],
)
def test_lidar_validation(args):
    with pytest.raises(ParameterError):
        Lidar(*args)


def test_full_circle_beams_are_evenly_spaced_without_duplicate():
    for beams in (1, 2, 7, 120, 121):
        rel = Lidar(6.0, 2 * math.pi, beams).relative_angles
        assert rel.shape == (beams,)
        assert 0.0 in rel
        assert rel.min() > -math.pi and rel.max() <= math.pi
        gaps = np.diff(np.append(rel, rel[0] + 2 * math.pi))
        np.testing.assert_allclose(gaps, 2 * math.pi / beams, rtol=1e-12)
    # Four decimals of 2π, as written in a scenario file, is a full circle too.
    lidar = Lidar(6.0, 6.2832, 120)
    assert lidar.fov == 2 * math.pi
    np.testing.assert_array_equal(lidar.relative_angles, Lidar(6, 2 * math.pi, 120).relative_angles)


def test_partial_fov_is_centred_with_both_edges():
    rel = Lidar(5.0, math.pi, 5).relative_angles
    np.testing.assert_allclose(rel, [-math.pi / 2, -math.pi / 4, 0.0, math.pi / 4, math.pi / 2])
    np.testing.assert_array_equal(Lidar(5.0, 1.0, 1).relative_angles, [0.0])
    even = Lidar(5.0, 2.0, 4).relative_angles
    np.testing.assert_allclose(even, -even[::-1], atol=1e-15)
    with pytest.raises(ValueError):
        even[0] = 1.0


def test_scan_geometry_matches_cast_rays():
    lidar = Lidar(6.0, 2 * math.pi, 72)
    pose = np.array([1.0, -0.5, 3.0])
    circles = np.array([[4.0, -0.5, 1.0], [1.0, 3.0, 0.7]])
    segments = rect_segments(-3.0, -4.0, 7.0, 5.0)
    scan = lidar.scan(pose, circles, segments)
    assert isinstance(scan, Scan)
    np.testing.assert_array_equal(scan.origin, pose[:2])
    assert scan.max_range == 6.0
    turn = scan.angles - pose[2] - lidar.relative_angles
    np.testing.assert_allclose(np.cos(turn), 1.0, atol=1e-12)
    assert scan.angles.min() > -math.pi and scan.angles.max() <= math.pi
    expected = cast_rays(pose[:2], scan.angles, 6.0, circles, segments)
    np.testing.assert_array_equal(scan.ranges, expected)
    np.testing.assert_array_equal(scan.hits, expected < 6.0)
    assert 0 < scan.hits.sum() < 72


def test_scan_points_lie_on_the_obstacles():
    lidar = Lidar(10.0, 2 * math.pi, 90)
    circle = np.array([[3.0, 1.0, 1.5]])
    wall = np.array([[-4.0, -6.0, -4.0, 6.0]])
    scan = lidar.scan([0.0, 0.0, 0.2], circle, wall)
    pts = scan.points()
    assert pts.shape == (scan.hits.sum(), 2)
    on_circle = np.abs(np.hypot(pts[:, 0] - 3.0, pts[:, 1] - 1.0) - 1.5) < 1e-9
    on_wall = np.abs(pts[:, 0] + 4.0) < 1e-9
    assert (on_circle | on_wall).all()
    assert on_circle.any() and on_wall.any()
    empty = lidar.scan([0.0, 0.0, 0.0], NO_CIRCLES, NO_SEGMENTS)
    assert empty.points().shape == (0, 2) and not empty.hits.any()


def test_scan_is_immutable():
    scan = Lidar(5.0, 1.0, 3).scan([0, 0, 0], [[2, 0, 0.5]], [])
    with pytest.raises(dataclasses.FrozenInstanceError):
        scan.max_range = 3.0  # type: ignore[misc]
    for arr in (scan.origin, scan.angles, scan.ranges, scan.hits):
        with pytest.raises(ValueError):
            arr[0] = 0


def test_scan_rejects_bad_pose():
    lidar = Lidar(5.0, 1.0, 3)
    for pose in ([0.0, 0.0], [0.0, np.nan, 0.0], [[0, 0, 0]]):
        with pytest.raises(ParameterError):
            lidar.scan(pose, [], [])


def test_noise_is_deterministic_and_only_on_hits():
    lidar = Lidar(6.0, 2 * math.pi, 60, noise_std=0.05)
    circles = [[2.0, 0.0, 0.5]]
    segments = [[-3.0, -3.0, -3.0, 3.0]]
    clean = Lidar(6.0, 2 * math.pi, 60).scan([0, 0, 0], circles, segments)
    a = lidar.scan([0, 0, 0], circles, segments, rng=np.random.default_rng(42))
    b = lidar.scan([0, 0, 0], circles, segments, rng=np.random.default_rng(42))
    c = lidar.scan([0, 0, 0], circles, segments, rng=np.random.default_rng(43))
    np.testing.assert_array_equal(a.ranges, b.ranges)
    assert not np.array_equal(a.ranges, c.ranges)
    np.testing.assert_array_equal(a.hits, clean.hits)
    assert (a.ranges[~a.hits] == 6.0).all()
    assert (a.ranges[a.hits] != clean.ranges[a.hits]).all()
    assert (a.ranges >= 0.0).all() and (a.ranges[a.hits] < 6.0).all()
    # One draw per beam, so the noise equals the generator's own normal stream.
    draws = np.random.default_rng(42).normal(0.0, 0.05, 60)
    np.testing.assert_allclose(
        a.ranges[a.hits], np.clip(clean.ranges + draws, 0, 6.0)[a.hits], rtol=0, atol=1e-15
    )


def test_noise_is_clipped_to_the_range_interval():
    lidar = Lidar(3.0, 0.2, 5, noise_std=10.0)
    wall = [[2.9, -5.0, 2.9, 5.0]]
    scans = [lidar.scan([0, 0, 0], [], wall, rng=np.random.default_rng(s)) for s in range(20)]
    ranges = np.concatenate([s.ranges for s in scans])
    assert (ranges >= 0.0).all() and (ranges < 3.0).all()
    assert (ranges == 0.0).any()
    assert all(s.hits.all() for s in scans)


def test_noise_requires_a_generator():
    lidar = Lidar(5.0, 1.0, 3, noise_std=0.1)
    with pytest.raises(ParameterError):
        lidar.scan([0, 0, 0], [], [])
    with pytest.raises(ParameterError):
        lidar.scan([0, 0, 0], [], [], rng=42)  # type: ignore[arg-type]
    quiet = Lidar(5.0, 1.0, 3)
    assert quiet.scan([0, 0, 0], [[2, 0, 0.5]], [], rng=np.random.default_rng(0)).ranges[1] == 1.5


def test_a_scan_computes_its_directions_and_points_once_read_only():
    lidar = Lidar(5.0, 2 * math.pi, 72)
    scan = lidar.scan(np.array([0.5, -0.2, 0.3]), np.array([[2.0, 0.0, 0.5]]), np.empty((0, 4)))
    cos, sin = scan.directions
    assert np.array_equal(cos, np.cos(scan.angles)) and np.array_equal(sin, np.sin(scan.angles))
    pts = scan.points()
    assert pts is scan.points() and not pts.flags.writeable and not scan.directions.flags.writeable
    hit = scan.angles[scan.hits]
    want = scan.origin + scan.ranges[scan.hits, None] * np.stack([np.cos(hit), np.sin(hit)], 1)
    assert np.array_equal(pts, want)
    assert (
        scan.full_circle
        and not Lidar(5.0, math.pi, 72)
        .scan(np.zeros(3), np.empty((0, 3)), np.empty((0, 4)))
        .full_circle
    )


def test_read_is_scan_and_shares_its_directions():
    lidar = Lidar(6.0, 2 * math.pi, 120)
    circles = np.array([[2.0, 0.5, 0.7]])
    segments = np.array([[-3.0, -3.0, -3.0, 3.0], [1.0, -4.0, 4.0, -1.0]])
    pose = np.array([0.2, -0.1, 2.9])
    a = lidar.scan(pose, circles, segments)
    b = lidar.read(pose, circles, segments)
    assert a.ranges.tobytes() == b.ranges.tobytes() and a.angles.tobytes() == b.angles.tobytes()
    fresh = Scan(b.origin, b.angles, b.ranges, b.hits, b.max_range)
    assert b.directions.tobytes() == fresh.directions.tobytes()
    assert not b.directions.flags.writeable
