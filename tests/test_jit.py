"""The kernel switch and NumPy's min/max rules that the kernels follow."""

from __future__ import annotations

import math
import os
import subprocess
import sys

import numpy as np
import pytest

from wolfnav import _jit

VALUES = [-math.inf, -1.5, -0.0, 0.0, 2.0, math.inf, math.nan]


@pytest.mark.parametrize("a", VALUES)
@pytest.mark.parametrize("b", VALUES)
def test_fmin_fmax_follow_numpy(a, b):
    for ours, theirs in ((_jit.fmin, np.minimum), (_jit.fmax, np.maximum)):
        got, want = ours(a, b), float(theirs(a, b))
        assert (math.isnan(got) and math.isnan(want)) or (
            got == want and math.copysign(1, got) == math.copysign(1, want)
        )


def test_environment_switch_turns_kernels_off():
    code = (
        "from wolfnav import _jit; from wolfnav.planners import cost_kernel as k; "
        "print(_jit.enabled(), k.EQ5)"
    )
    env = {**os.environ, "WOLFNAV_JIT": "0"}
    out = subprocess.run(
        [sys.executable, "-c", code], env=env, capture_output=True, text=True, check=True
    )
    assert out.stdout.split() == ["False", "None"]
