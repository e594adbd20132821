"""The compile entry point: cached kernels, NumPy's error model, Python under
NUMBA_DISABLE_JIT, and the one-line notice on the first compile."""

from __future__ import annotations

import math
import os
import subprocess
import sys
import textwrap

from wolfnav._jit import jit


def _run(code: str, **env: str) -> subprocess.CompletedProcess[str]:
    """``code`` in a fresh interpreter with ``env`` added."""
    return subprocess.run(
        [sys.executable, "-c", textwrap.dedent(code)],
        env={**os.environ, **env},
        capture_output=True,
        text=True,
        check=True,
    )


def test_numpy_error_model_gives_nan_and_inf_not_exceptions():
    @jit(cache=False)
    def f(x: float, y: float) -> tuple[float, float]:
        return math.sqrt(x), 1.0 / y

    root, ratio = f(-1.0, 0.0)
    assert math.isnan(root) and ratio == math.inf


def test_disabled_jit_runs_the_same_function_as_python():
    code = """
        from wolfnav._jit import jit
        @jit
        def f(x):
            return x + 1
        print(type(f).__name__, f(1))
    """
    assert _run(code, NUMBA_DISABLE_JIT="1").stdout.split() == ["function", "2"]
    assert _run(code).stdout.split() == ["CPUDispatcher", "2"]


def test_first_compile_says_so_once_and_a_cached_start_says_nothing(tmp_path):
    code = """
        import numpy as np
        from wolfnav.robot.kinematics import wrap_angle
        wrap_angle(np.array([4.0, -4.0]))
        wrap_angle(np.array([7.0]))
    """
    cold = _run(code, NUMBA_CACHE_DIR=str(tmp_path))
    assert cold.stderr.count("wolfnav: compiling kernels once") == 1
    warm = _run(code, NUMBA_CACHE_DIR=str(tmp_path))
    assert "compiling" not in warm.stderr


def test_an_exception_raised_while_a_ctrl_c_was_handled_is_an_interrupt():
    from wolfnav._jit import interrupted_in_kernel

    try:
        try:
            raise KeyboardInterrupt
        except KeyboardInterrupt:
            raise RuntimeError("wrapped by someone's cleanup")  # noqa: B904
    except RuntimeError as exc:
        assert interrupted_in_kernel(exc)
    assert not interrupted_in_kernel(RuntimeError("a plain error"))
    assert not interrupted_in_kernel(ValueError("bad").with_traceback(None))
