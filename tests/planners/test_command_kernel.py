"""The swarm planner's compiled command (``command_kernel``) commands as its Python does."""

from __future__ import annotations

import math

import numpy as np
import pytest
from kernel_forms import forms

from wolfnav.planners import SwarmPlanner, command_kernel, swarm

KERNELS = forms(command_kernel.command_loops, command_kernel.COMMAND)


@pytest.mark.parametrize("y", [2.0 * math.pi, 2.0, 0.75, 1e-3])
def test_remainder_is_pythons(y):
    """Exact, ties to even (3 mod 2 is -1, 5 mod 2 is 1), signed zeros and huge values."""
    rng = np.random.default_rng(4)
    xs = [0.0, -0.0, 5e-324, -5e-324, 1e300, -1e300, y, -y, 0.5 * y, -0.5 * y, 1.5 * y]
    xs += [2.5 * y, -2.5 * y, 3.0, 5.0, -3.0, math.pi, -math.pi, math.nextafter(math.pi, 9)]
    xs += list(rng.normal(0.0, 10.0, 3000)) + list(rng.normal(0.0, 1e6, 1000))
    xs += list(np.round(rng.normal(0.0, 40.0, 1000)) * (0.5 * y))  # many exact ties
    for x in xs:
        got = command_kernel.remainder(float(x), y)
        want = math.remainder(float(x), y)
        assert math.copysign(1.0, got) == math.copysign(1.0, want) and got == want, x


@pytest.mark.parametrize("kernel", KERNELS)
@pytest.mark.parametrize("decide_speed", [False, True])
def test_command_kernel_equals_python(monkeypatch, spec, kernel, decide_speed):
    p = SwarmPlanner("mgwo", decide_speed=decide_speed)
    p.reset(spec, np.random.default_rng(0))
    rng = np.random.default_rng(7)
    stopped = moved = 0
    for trial in range(400):
        pose = np.array([*rng.uniform(2.0, 8.0, 2), rng.uniform(-10.0, 10.0)])
        phi = float(pose[2] + rng.normal(0.0, 2.0))
        factor = float(rng.uniform(-1.0, 1.0)) if decide_speed else 1.0
        k = 0 if trial % 10 == 0 else int(rng.integers(1, 40))
        pts = pose[:2] + rng.normal(0.0, 0.6, (k, 2))
        monkeypatch.setattr(swarm, "COMMAND", None)
        want = p._command(pose, phi, factor, pts)
        monkeypatch.setattr(swarm, "COMMAND", kernel)
        got = p._command(pose, phi, factor, pts)
        for a, b in ((got.speed, want.speed), (got.turn_rate, want.turn_rate)):
            assert float(a) == float(b) and math.copysign(1.0, a) == math.copysign(1.0, b)
        stopped += want.speed == 0.0 and k > 0
        moved += want.speed != 0.0
    assert stopped > 20 and moved > 100
