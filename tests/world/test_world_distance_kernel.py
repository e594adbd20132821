"""The compiled signed distance (``distance_kernel``) equals the NumPy distance bit for bit."""

from __future__ import annotations

import numpy as np
import pytest
from kernel_forms import forms

from wolfnav.world import (
    Circle,
    LinearMotion,
    Obstacle,
    Polygon,
    Rectangle,
    World,
    distance_kernel,
    load_scenario,
    scenario,
)

KERNELS = forms(distance_kernel.signed_distance_loops, distance_kernel.SIGNED_DISTANCE)

BOUNDS = (-5.0, -5.0, 25.0, 20.0)
CUP = Polygon([[10, 0], [16, 0], [16, 6], [14, 6], [14, 2], [12, 2], [12, 6], [10, 6]])


def _clearances(monkeypatch, kernel, world, pts, t):
    monkeypatch.setattr(scenario, "SIGNED_DISTANCE", kernel)
    return (
        world.static_clearance(pts),
        world.moving_clearance(pts, t),
        world.clearance(pts, t),
        world.wall_clearance(pts),
    )


def _worlds():
    shapes = [Circle([2.0, 3.0], 1.5), Rectangle([4.0, 10.0], [9.0, 12.0]), CUP]
    moving = [
        Obstacle(Circle([0.0, 0.0], 0.7), LinearMotion([0.3, 0.1])),
        Obstacle(Rectangle([15.0, 15.0], [16.0, 17.0]), LinearMotion([-0.2, 0.0])),
    ]
    yield World(BOUNDS, shapes)
    yield World(BOUNDS, [*shapes, *moving])
    yield World(BOUNDS, [Circle([2.0, 3.0], 1.5)])
    yield World(BOUNDS, [CUP])
    yield World(BOUNDS, [])
    for name in ("paper-map4-trap", "paper-map5-maze", "paper-dynamic-obstacles"):
        yield load_scenario(name).world


@pytest.mark.parametrize("kernel", KERNELS)
def test_clearance_equals_numpy(monkeypatch, kernel):
    """Random points, points on edges and vertices, inside shapes, outside the walls."""
    rng = np.random.default_rng(3)
    for world in _worlds():
        xmin, ymin, xmax, ymax = world.bounds
        pts = np.vstack(
            [
                rng.uniform((xmin - 3, ymin - 3), (xmax + 3, ymax + 3), (400, 2)),
                CUP.points,
                (CUP.points + np.roll(CUP.points, 1, axis=0)) / 2,
                [[xmin, 0.0], [xmax, ymax], [2.0, 3.0], [13.0, 1.0]],
            ]
        )
        for t in (0.0, 7.3):
            want = _clearances(monkeypatch, None, world, pts, t)
            got = _clearances(monkeypatch, kernel, world, pts, t)
            for a, b in zip(got, want, strict=True):
                assert a.dtype == b.dtype and np.array_equal(a, b)
            one = _clearances(monkeypatch, kernel, world, pts[:1], t)
            assert all(np.array_equal(a, b[:1]) for a, b in zip(one, want, strict=True))


@pytest.mark.parametrize("kernel", KERNELS)
def test_clearance_equals_numpy_with_non_finite_points(monkeypatch, kernel):
    world = World(BOUNDS, [Circle([2.0, 3.0], 1.5), CUP])
    pts = np.array([[np.nan, 1.0], [np.inf, 2.0], [1.0, -np.inf], [3.0, 4.0]])
    with np.errstate(invalid="ignore"):
        want = _clearances(monkeypatch, None, world, pts, 0.0)
        got = _clearances(monkeypatch, kernel, world, pts, 0.0)
    for a, b in zip(got, want, strict=True):
        assert np.array_equal(a, b, equal_nan=True)


def test_static_distance_inputs_are_read_only_copies():
    """What the simulator's compiled step takes of a world cannot change the world."""
    from wolfnav.world import load_scenario

    world = load_scenario("paper-map2-narrow").world
    inputs = world.static_distance_inputs()
    if inputs is None:
        pytest.skip("needs the compiled signed distance")
    before = world.static_clearance([[1.0, 1.0]])
    for arr in inputs:
        assert not arr.flags.writeable
        with pytest.raises(ValueError):
            arr[...] = 0.0
    assert world.static_clearance([[1.0, 1.0]]) == before
