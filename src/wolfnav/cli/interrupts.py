"""Ctrl-C for the ``wolfnav`` command: a KeyboardInterrupt at the next safe point.

Python raises KeyboardInterrupt in whatever Python code runs when the signal is handled.
After a compiled kernel returns, Numba builds its Python result, and doing so runs Python
code (the ``__new__`` of a NamedTuple such as ``Eq5Terms``, ``numba.core.serialize``'s
unpickler). An exception raised there leaves that C code with a half-built result: CPython
then raises ``SystemError`` ("returned a result with an exception set") or the process dies
of a segmentation fault (measured: 4 of 4 tries of ``wolfnav run`` with 100 agents). So
the handler installed by :func:`safe_interrupts` raises at once, as Python would, except
inside that code: there it arms a trace function on the frame that called the kernel, which
raises at that frame's next line, microseconds later.
"""

from __future__ import annotations

import signal
import sys
import threading
from collections.abc import Iterator
from contextlib import contextmanager
from types import FrameType
from typing import Any

# Python code that compiled code runs while boxing its result (module names).
_BOXING_MODULES = ("numba.core.serialize", "numba.cloudpickle", "numba.typed", "copyreg")
_NAMEDTUPLE_PREFIX = "namedtuple_"  # the __name__ of a NamedTuple's generated __new__


def _in_boxing(frame: FrameType) -> bool:
    name = frame.f_globals.get("__name__", "")
    if not isinstance(name, str):
        return False
    return name.startswith(_NAMEDTUPLE_PREFIX) or name.startswith(_BOXING_MODULES)


def _caller_of_boxing(frame: FrameType | None) -> FrameType | None:
    """The frame that called the compiled code whose result is being boxed when the signal
    came (the frame above the outermost boxing frame), or None when none is being boxed."""
    outermost = None
    while frame is not None:
        if _in_boxing(frame):
            outermost = frame
        frame = frame.f_back
    return None if outermost is None else outermost.f_back


class _Deferred:
    """Raises KeyboardInterrupt from ``target``'s next trace event, then puts back the trace
    function that was there before (``sys.settrace`` is what makes frames report events)."""

    def __init__(self, target: FrameType) -> None:
        self.target = target
        self.previous = sys.gettrace()
        self.previous_local = target.f_trace
        target.f_trace = self.on_event
        sys.settrace(self.on_call)

    def on_call(self, frame: FrameType, event: str, arg: Any) -> None:
        """New frames are not traced (only the target frame is)."""
        return None

    def on_event(self, frame: FrameType, event: str, arg: Any) -> Any:
        """The target frame runs on: stop it here."""
        self.target.f_trace = self.previous_local
        sys.settrace(self.previous)
        raise KeyboardInterrupt


def _handler(signum: int, frame: FrameType | None) -> None:
    target = _caller_of_boxing(frame)
    if target is None:
        raise KeyboardInterrupt
    _Deferred(target)


@contextmanager
def safe_interrupts() -> Iterator[None]:
    """Within the block, Ctrl-C raises KeyboardInterrupt outside the boxing of compiled
    results (see the module docstring). Nothing changes outside the main thread or when
    SIGINT is not Python's default handler (ignored, or someone else's)."""
    if (
        threading.current_thread() is not threading.main_thread()
        or signal.getsignal(signal.SIGINT) is not signal.default_int_handler
    ):
        yield
        return
    signal.signal(signal.SIGINT, _handler)
    try:
        yield
    finally:
        signal.signal(signal.SIGINT, signal.default_int_handler)
