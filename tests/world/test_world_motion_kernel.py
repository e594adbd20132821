"""The compiled motions (``motion_kernel``) give the NumPy code's offsets bit for bit."""

from __future__ import annotations

import numpy as np
import pytest
from kernel_forms import forms

from wolfnav.world import (
    Circle,
    LinearMotion,
    MotionGroup,
    Rectangle,
    WaypointMotion,
    motion,
    motion_kernel,
    scenario,
)

BOUNDS = (0.0, 0.0, 20.0, 10.0)


def _motions(rng: np.random.Generator) -> list:
    """Free and bouncing lines (one with no room along an axis), looping and stopping
    polylines of different lengths, one with a segment of length zero."""
    out = []
    for _ in range(4):
        out.append(LinearMotion(rng.normal(0, 2, 2)))
        x, y = rng.uniform(1, 8, 2)
        out.append(
            LinearMotion(rng.normal(0, 2, 2), bounce=True, bounds=BOUNDS, extent=(x, y, x + 1, y))
        )
    out.append(LinearMotion([1.5, -0.5], bounce=True, bounds=BOUNDS, extent=(0.0, 2.0, 20.0, 3.0)))
    for k, loop in ((2, True), (3, False), (5, True), (4, False)):
        out.append(
            WaypointMotion(rng.uniform(0, 20, (k, 2)), speed=float(rng.uniform(0.1, 3)), loop=loop)
        )
    out.append(WaypointMotion([[1.0, 1.0], [1.0, 1.0], [4.0, 2.0]], speed=0.7))
    return out


LINEAR = forms(motion_kernel.linear_loops, motion_kernel.LINEAR)
WAYPOINTS = forms(motion_kernel.waypoint_loops, motion_kernel.WAYPOINTS)


@pytest.mark.parametrize("linear", LINEAR)
@pytest.mark.parametrize("waypoints", WAYPOINTS)
def test_motion_kernels_equal_numpy(monkeypatch, linear, waypoints):
    rng = np.random.default_rng(3)
    group = MotionGroup(_motions(rng))
    times = np.concatenate([[0.0, 0.1, 1e-9], rng.uniform(0, 400, 200), rng.uniform(-5, 0, 5)])
    monkeypatch.setattr(motion, "LINEAR", None)
    monkeypatch.setattr(motion, "WAYPOINTS", None)
    want = [group.evaluate(float(t)) for t in times]
    monkeypatch.setattr(motion, "LINEAR", linear)
    monkeypatch.setattr(motion, "WAYPOINTS", waypoints)
    got = [group.evaluate(float(t)) for t in times]
    for (wo, wv), (go, gv) in zip(want, got, strict=True):
        assert wo.tobytes() == go.tobytes() and wv.tobytes() == gv.tobytes()


@pytest.mark.parametrize("moved", forms(motion_kernel.moved_loops, motion_kernel.MOVED))
def test_moved_shapes_equal_numpy(monkeypatch, moved):
    rng = np.random.default_rng(8)
    shapes = [Circle(rng.uniform(0, 9, 2), 0.5), Rectangle([1.0, 1.0], [2.0, 3.0])]
    shapes += [Circle(rng.uniform(0, 9, 2), 1.2), Rectangle([4.0, 1.0], [5.5, 2.0])]
    shape_set = scenario._ShapeSet(shapes)
    for _ in range(20):
        offsets = rng.normal(0, 3, (len(shapes), 2))
        monkeypatch.setattr(scenario, "MOVED", None)
        want = shape_set.moved(offsets)
        monkeypatch.setattr(scenario, "MOVED", moved)
        got = shape_set.moved(offsets)
        assert all(w.tobytes() == g.tobytes() for w, g in zip(want, got, strict=True))
