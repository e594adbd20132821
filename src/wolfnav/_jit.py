"""The one place wolfnav compiles its loops: Numba's ``njit``, cached on disk, NumPy's error model.

Every hot algorithm (eq (5) over the pack, an optimizer's update, ray casting, the memory
fold, the cost-to-go search) is written once, as plain loops, and compiled by :func:`jit`.
``NUMBA_DISABLE_JIT=1`` runs the same functions as Python, for debugging and coverage.
The first compile of a process prints one line on stderr (the kernels are cached on disk,
so later runs start in about a second).
"""

from __future__ import annotations

import math
import os
import sys
import threading
from collections.abc import Callable
from fractions import Fraction
from typing import Any, TypeVar

import numba
import numpy as np
from numba.core import event

F = TypeVar("F", bound=Callable[..., Any])


def jit(fn: F | None = None, *, cache: bool = True) -> Any:
    """``fn`` compiled in nopython mode, cached on disk, with NumPy's error model (``sqrt`` of
    a negative number is NaN, a division by zero inf, not an exception). Usable as
    ``@jit`` or ``@jit(cache=False)``."""

    def compile_(f: F) -> F:
        try:
            return numba.njit(cache=cache, error_model="numpy")(f)
        except RuntimeError:  # pragma: no cover - no writable cache location: compile per process
            return numba.njit(error_model="numpy")(f)

    return compile_ if fn is None else compile_(fn)


class _CompileNotice(event.Listener):
    """Says once per process, on stderr, that wolfnav's kernels are being compiled."""

    def __init__(self) -> None:
        self.said = False
        self._lock = threading.Lock()

    def on_start(self, ev: event.Event) -> None:
        if self.said:
            return
        dispatcher = (ev.data or {}).get("dispatcher")
        module = getattr(getattr(dispatcher, "py_func", None), "__module__", "") or ""
        if not module.startswith("wolfnav"):
            return
        with self._lock:
            if not self.said:
                self.said = True
                print(
                    "wolfnav: compiling kernels once (cached on disk for later runs) ...",
                    file=sys.stderr,
                    flush=True,
                )

    def on_end(self, ev: event.Event) -> None:
        pass


COMPILE_NOTICE = _CompileNotice()
event.register("numba:compile", COMPILE_NOTICE)

# --- transitional: the old dual-implementation API, removed once every module uses jit ---


def enabled() -> bool:
    """Whether compiled kernels are used: Numba importable and ``WOLFNAV_JIT`` not ``0``."""
    return numba is not None and os.environ.get("WOLFNAV_JIT", "1") != "0"


def kernel(fn: Callable[..., Any]) -> Callable[..., Any] | None:
    """``fn`` compiled in nopython mode (cached on disk, NumPy's error model: ``sqrt`` of a
    negative number is NaN, not an exception), or ``None`` when kernels are off."""
    if not enabled():
        return None
    try:
        return numba.njit(cache=True, error_model="numpy")(fn)
    except RuntimeError:  # pragma: no cover - no writable cache location: compile per process
        return numba.njit(error_model="numpy")(fn)


def fmax(a: float, b: float) -> float:
    """``numpy.maximum`` of two floats: NaN if either is NaN, ``b`` when they are equal."""
    return a if (a > b or a != a) else b


def fmin(a: float, b: float) -> float:
    """``numpy.minimum`` of two floats: NaN if either is NaN, ``b`` when they are equal."""
    return a if (a < b or a != a) else b


def py_max(a: float, b: float) -> float:
    """Python's ``max(a, b)`` of two floats: ``b`` only when it is greater."""
    return b if b > a else a


def py_min(a: float, b: float) -> float:
    """Python's ``min(a, b)`` of two floats: ``b`` only when it is smaller."""
    return b if b < a else a


def helper(fn: Callable[..., Any], inline: bool = True) -> Callable[..., Any]:
    """``fn`` compiled for the kernels that call it (inlined into them, or as a function of
    its own when ``inline`` is false), or ``fn`` itself when kernels are off (the
    plain-Python kernels then call it as it is)."""
    if not enabled():
        return fn
    return numba.njit(inline="always" if inline else "never", error_model="numpy")(fn)


fmax = helper(fmax)
fmin = helper(fmin)
py_max = helper(py_max)
py_min = helper(py_min)


def _fma_python(a: float, b: float, c: float) -> float:
    """``a·b + c`` rounded once (exact rational arithmetic; finite inputs)."""
    return float(Fraction(a) * Fraction(b) + Fraction(c))


if enabled():
    from llvmlite import ir
    from numba import types
    from numba.extending import intrinsic

    @intrinsic
    def _fma_intrinsic(typingctx: Any, a: Any, b: Any, c: Any) -> Any:
        sig = types.float64(types.float64, types.float64, types.float64)

        def codegen(context: Any, builder: Any, signature: Any, args: Any) -> Any:
            d = ir.DoubleType()
            fn = builder.module.declare_intrinsic("llvm.fma", [d], ir.FunctionType(d, [d, d, d]))
            return builder.call(fn, args)

        return sig, codegen

    def fma(a: float, b: float, c: float) -> float:
        """``a·b + c`` rounded once (the hardware's fused multiply-add)."""
        return _fma_intrinsic(a, b, c)

    fma = numba.njit(inline="always")(fma)
else:
    fma = _fma_python


def chain_product_loops(a: np.ndarray, b: np.ndarray, out: np.ndarray) -> None:
    """``out = a @ b`` as OpenBLAS computes it with FMA: per entry, from a zero accumulator,
    one fused multiply-add per term, in order (so an entry whose products are all -0 is
    +0)."""
    for i in range(a.shape[0]):
        for j in range(b.shape[1]):
            acc = 0.0
            for k in range(a.shape[1]):
                acc = fma(a[i, k], b[k, j], acc)
            out[i, j] = acc


class _Lazy:
    """The placeholder :data:`LAZY`."""

    def __repr__(self) -> str:
        return "LAZY"


# A module's name for a probe-gated kernel starts as LAZY: the kernel is looked up where it is
# made, at its first use (:func:`resolve`), so importing wolfnav runs no probe (the probes run
# compiled code, whose first call initialises Numba: about 0.4 s).
LAZY = _Lazy()


def resolve(value: Any, module: Any, name: str) -> Any:
    """``value``, or ``module.name`` when ``value`` is :data:`LAZY`."""
    return getattr(module, name) if value is LAZY else value


def gated(module_globals: dict[str, Any], kernels: dict[str, Callable[[], Any]]) -> Any:
    """A module ``__getattr__`` that makes each name of ``kernels`` on first access (its
    builder runs the probes) and keeps it, so the probes run at first use, not at import."""

    def getattr_(name: str) -> Any:
        build = kernels.get(name)
        if build is None:
            raise AttributeError(f"module {module_globals['__name__']!r} has no attribute {name!r}")
        value = module_globals[name] = build()
        return value

    return getattr_


_BLAS_PROBE: list[bool] = []


def _probe_operands(rng: np.random.Generator) -> list[tuple[np.ndarray, np.ndarray]]:
    """Operand pairs shaped and laid out like the kernels' products (C and Fortran order,
    transposed slices of stacked arrays), at the sizes where they are used."""
    pairs = []
    for n, k, m in ((6, 4, 2), (6, 4, 5), (6, 4, 64), (6, 4, 4096), (15, 3, 2), (15, 3, 17)):
        pairs += [(rng.normal(size=(n, k)), rng.normal(size=(k, m)))]
        pairs += [(pairs[-1][0], np.asfortranarray(rng.normal(size=(k, m))))]
    pairs += [(rng.normal(size=(15, 3)), np.asfortranarray(rng.normal(size=(3, 64))))]
    for k, inner, b in ((2, 2, 2), (64, 2, 360), (4096, 2, 120), (3, 3, 4096), (64, 3, 120)):
        stacked = rng.normal(size=(3, inner, k)).transpose(0, 2, 1)
        pairs += [(stacked[1], rng.normal(size=(inner + 1, b))[:inner])]
    for n, k in ((2, 2), (10, 3), (10, 3000), (32, 500), (128, 8192)):
        pairs += [(rng.normal(size=(n, 2)), rng.normal(size=(2, k)))]
    # GWO's leader combination: a (3, 6) slice of its weights times (6, n * d), one weight
    # column zero (the first update's (1, 0, 0)).
    weights = rng.normal(size=(4, 3, 6))
    weights[:, :, 1] = 0.0
    for m in (2, 10, 20, 256):
        pairs += [(weights[m % 4], rng.normal(size=(6, m)))]
    a, b = -np.abs(rng.normal(size=(3, 2))), rng.normal(size=(2, 3))
    b[:, 0] = 0.0  # an entry whose products are all -0: +0 from a zero accumulator
    return [*pairs, (a, b)]


def blas_is_fma_chain() -> bool:
    """Whether NumPy's matrix products are the FMA chains of :func:`chain_product_loops`
    here, checked once on random operands like the kernels' (:func:`_probe_operands`):
    False without Numba or with another BLAS or CPU."""
    if not _BLAS_PROBE:
        product = kernel(chain_product_loops)
        ok = product is not None
        if ok:
            for left, right in _probe_operands(np.random.default_rng(20261214)):
                out = np.empty((left.shape[0], right.shape[1]))
                product(np.ascontiguousarray(left), np.ascontiguousarray(right), out)
                for got in (left @ right, np.dot(left, right)):
                    ok = ok and np.array_equal(out, got)
                    ok = ok and np.array_equal(np.signbit(out), np.signbit(got))
        _BLAS_PROBE.append(ok)
    return _BLAS_PROBE[0]


def trig_loops(angles: np.ndarray, out: np.ndarray) -> None:
    """``out[i] = (cos, sin)`` of ``angles[i]`` with the C library's functions."""
    for i in range(angles.shape[0]):
        out[i, 0] = math.cos(angles[i])
        out[i, 1] = math.sin(angles[i])


TRIG = kernel(trig_loops)
trig = helper(trig_loops) if TRIG is not None else trig_loops
_TRIG_PROBE: list[bool] = []


def trig_matches_numpy() -> bool:
    """Whether the compiled :func:`trig_loops` rounds as NumPy's ``cos``/``sin`` do here
    (contiguous and strided arrays, headings, beam angles and beyond), checked once: on
    some CPUs NumPy's SIMD versions round differently from the C library."""
    if not _TRIG_PROBE:
        ok = TRIG is not None
        if ok:
            rng = np.random.default_rng(5)
            angles = np.concatenate((rng.uniform(-7.0, 7.0, 20000), rng.uniform(-1e3, 1e3, 2000)))
            pack = np.stack((angles, angles), axis=1)[:, 0]  # strided, as the pack's headings
            out = np.empty((angles.shape[0], 2))
            TRIG(angles, out)
            ok = all(
                np.array_equal(out[:, 0], np.cos(a)) and np.array_equal(out[:, 1], np.sin(a))
                for a in (angles, pack)
            )
        _TRIG_PROBE.append(ok)
    return _TRIG_PROBE[0]
