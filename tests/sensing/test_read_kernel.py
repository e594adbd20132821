"""A lidar read among shapes in one compiled call (``read_kernel``) gives the scan the NumPy
read gives, bit for bit, and leaves to it what its parts leave to NumPy."""

from __future__ import annotations

import math

import numpy as np
import pytest
from kernel_forms import forms

from wolfnav.sensing import Lidar, lidar, read_kernel
from wolfnav.world import load_scenario

READ = read_kernel.READ_SHAPES
pytestmark = pytest.mark.skipif(
    READ is None, reason="needs Numba, and this machine's BLAS and cos/sin as the loops'"
)
FIELDS = ("origin", "angles", "ranges", "hits", "directions")


def _numpy_read(monkeypatch, sensor: Lidar, pose, prims):
    with monkeypatch.context() as m:
        m.setattr(lidar, "READ_SHAPES", None)
        return sensor.read(pose, prims.circles, prims.segments)


@pytest.mark.parametrize("kernel", forms(read_kernel.read_shapes_loops, READ))
@pytest.mark.parametrize("name", ["paper-map1-free", "paper-map5-maze", "paper-dynamic-obstacles"])
def test_the_read_is_the_numpy_read(monkeypatch, kernel, name):
    """Random poses (headings beyond a turn too) in walls, a maze and among two moving
    circles, with the scenario's lidar and one of 45 beams over 270 degrees."""
    scenario = load_scenario(name)
    world = scenario.world
    rng = np.random.default_rng(7)
    xmin, ymin, xmax, ymax = world.bounds
    sensors = [Lidar(scenario.sensor.range, scenario.sensor.fov, scenario.sensor.beams)]
    sensors.append(Lidar(4.0, 1.5 * math.pi, 45))
    monkeypatch.setattr(lidar, "READ_SHAPES", kernel)
    answered = 0
    for i in range(120):
        pose = np.array([rng.uniform(xmin, xmax), rng.uniform(ymin, ymax), rng.uniform(-7.0, 7.0)])
        prims = world.primitives(rng.uniform(0.0, 60.0))
        sensor = sensors[i % 2]
        got = sensor._read_shapes(pose, float(pose[2]), prims.circles, prims.segments)
        want = _numpy_read(monkeypatch, sensor, pose, prims)
        if got is None:
            continue
        answered += 1
        for field in FIELDS:
            assert getattr(got, field).tobytes() == getattr(want, field).tobytes(), field
        assert got.points().tobytes() == want.points().tobytes()
        assert got.full_circle == want.full_circle
        for arr in (*(getattr(got, f) for f in FIELDS), got.points()):
            assert not arr.flags.writeable
    assert answered > 80


def test_what_the_parts_leave_to_numpy_is_left(monkeypatch):
    """One circle (a product BLAS sums otherwise), contact with a circle, and a beam on a
    segment's line through the sensor: no compiled answer; the read is NumPy's."""
    sensor = Lidar(5.0, 2 * math.pi, 36)
    walls = np.array([[0.0, 0.0, 10.0, 0.0], [10.0, 0.0, 10.0, 10.0], [0.0, 10.0, 0.0, 0.0]])
    pose = np.array([5.0, 5.0, 0.0])
    one = np.array([[7.0, 5.0, 0.5]])
    touching = np.array([[5.5, 5.0, 0.5], [2.0, 2.0, 0.3]])
    on_line = np.array([[5.0, 5.0, 8.0, 5.0], [0.0, 0.0, 10.0, 0.0]])
    assert sensor._read_shapes(pose, 0.0, one, walls) is None
    assert sensor._read_shapes(pose, 0.0, touching, walls) is None
    assert sensor._read_shapes(pose, 0.0, np.empty((0, 3)), on_line) is None
    scan = sensor.read(pose, touching, walls)
    assert np.all(scan.ranges == 0.0) and scan.hits.all()  # in contact, as the NumPy read


def test_an_empty_world_misses_everywhere():
    sensor = Lidar(5.0, 2 * math.pi, 36)
    got = sensor._read_shapes(np.array([1.0, 2.0, 0.5]), 0.5, np.empty((0, 3)), np.empty((0, 4)))
    assert got is not None and np.all(got.ranges == 5.0) and not got.hits.any()
    assert got.points().shape == (0, 2)


@pytest.mark.parametrize("fov", [2 * math.pi, 6.2831, 6.28, 3.0, 1e-3])
@pytest.mark.parametrize("beams", [1, 2, 3, 120, 1000])
def test_full_circle_known_in_advance_is_the_scans(fov, beams):
    """The lidar's answer for ``Scan.full_circle``, where it gives one, is what each scan's
    own angles say at any heading in [-2pi, 2pi]."""
    sensor = Lidar(5.0, fov, beams)
    for heading in np.linspace(-2 * math.pi, 2 * math.pi, 41):
        scan = sensor.scan((0.0, 0.0, heading), np.empty((0, 3)), np.empty((0, 4)))
        known = scan.__dict__.pop("full_circle", None)
        if known is not None:
            assert known == scan.full_circle
