"""The one place wolfnav compiles its loops: Numba's ``njit``, cached on disk, NumPy's error model.

Every hot algorithm (eq (5) over the pack, an optimizer's update, ray casting, the memory
fold, the cost-to-go search) is written once, as plain loops, and compiled by :func:`jit`.
``NUMBA_DISABLE_JIT=1`` runs the same functions as Python, for debugging and coverage.
The first compile of a process prints one line on stderr (the kernels are cached on disk,
so later runs start in about a second).
"""

from __future__ import annotations

import sys
import threading
from collections.abc import Callable
from typing import Any, TypeVar

import numba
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


def interrupted_in_kernel(exc: BaseException) -> bool:
    """Whether ``exc`` is a Ctrl-C in disguise: an exception raised because a
    ``KeyboardInterrupt`` arrived while compiled code or Numba's own Python code ran (CPython
    raises ``SystemError``, "returned a result with an exception set", caused by it; other
    code may wrap it). True when a ``KeyboardInterrupt`` is in its chain of causes."""
    seen: set[int] = set()
    while exc is not None and id(exc) not in seen:
        if isinstance(exc, KeyboardInterrupt):
            return True
        seen.add(id(exc))
        exc = exc.__cause__ or exc.__context__
    return False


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
