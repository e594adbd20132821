"""The kernel switch and NumPy's min/max rules that the kernels follow."""

from __future__ import annotations

import math
import os
import subprocess
import sys

import numpy as np
import pytest

from wolfnav import _jit


def _printed(code: str, **env: str) -> list[str]:
    """The words a fresh interpreter prints running ``code`` with ``env`` added."""
    out = subprocess.run(
        [sys.executable, "-c", code],
        env={**os.environ, **env},
        capture_output=True,
        text=True,
        check=True,
    )
    return out.stdout.split()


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
    assert _printed(code, WOLFNAV_JIT="0") == ["False", "None"]


def test_fma_rounds_once():
    rng = np.random.default_rng(2)
    for a, b, c in rng.normal(size=(200, 3)) * 10.0 ** rng.integers(-8, 8, (200, 3)):
        assert _jit.fma(a, b, c) == _jit._fma_python(a, b, c)
    # 0.1 * 10 is 1 + 2^-54 before rounding: only a fused multiply-add keeps the 2^-54.
    assert _jit._fma_python(0.1, 10.0, -1.0) == 2.0**-54


def _openblas() -> bool:
    blas = np.__config__.CONFIG.get("Build Dependencies", {}).get("blas", {})
    return "openblas" in str(blas.get("name", ""))


@pytest.mark.skipif(not (_jit.enabled() and _openblas()), reason="needs Numba and OpenBLAS")
def test_blas_probe_turns_the_ray_kernels_off_without_fma():
    """OpenBLAS's Sandybridge kernels do not fuse: the probe sees it and the lidar keeps
    NumPy's products; with this CPU's own kernels the probe passes."""
    code = (
        "from wolfnav import _jit; from wolfnav.sensing import ray_kernel as r; "
        "print(_jit.blas_is_fma_chain(), r.SEGMENTS_INVERSE is None)"
    )
    assert _printed(code, OPENBLAS_CORETYPE="Sandybridge") == ["False", "True"]


def test_importing_the_planners_runs_no_probe():
    """The probe-gated kernels are made at first use: importing wolfnav costs no probe."""
    code = (
        "from wolfnav import _jit; import wolfnav.planners, wolfnav.sim; "
        "print(len(_jit._BLAS_PROBE))"
    )
    assert _printed(code) == ["0"]
