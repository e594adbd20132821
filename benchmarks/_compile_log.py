"""Run ``wolfnav`` with a log of what Numba compiles: ``python _compile_log.py LOG ARGS...``.

For ``start_time.py``'s cold run: a listener on Numba's ``numba:compile`` event times every
compilation (exclusive of the compilations it triggers), then ``wolfnav ARGS...`` runs as
usual. At the end one trivial function is compiled in the same process, a floor for the
fixed cost of one compilation. ``LOG`` receives JSON: ``{"kernels": {name: seconds},
"compiles": n, "floor_s": s}``.
"""

from __future__ import annotations

import json
import sys
import time
from collections import Counter
from typing import Any

import numba
import numpy as np
from numba.core import event


class _Timer(event.Listener):
    """Exclusive seconds per compiled function (a callee's compile is not its caller's)."""

    def __init__(self) -> None:
        self.stack: list[list[Any]] = []
        self.seconds: Counter[str] = Counter()
        self.compiles = 0

    def on_start(self, ev: event.Event) -> None:
        fn = ev.data["dispatcher"].py_func
        self.stack.append([f"{fn.__module__}.{fn.__qualname__}", time.perf_counter(), 0.0])

    def on_end(self, ev: event.Event) -> None:
        name, started, inner = self.stack.pop()
        spent = time.perf_counter() - started
        self.seconds[name] += spent - inner
        self.compiles += 1
        if self.stack:
            self.stack[-1][2] += spent


def _floor() -> float:
    """Seconds to compile a three-line loop, Numba already initialised."""

    def total(a: np.ndarray) -> float:
        s = 0.0
        for x in a:
            s += x
        return s

    started = time.perf_counter()
    numba.njit(total)(np.ones(3))
    return time.perf_counter() - started


def main() -> int:
    log, argv = sys.argv[1], sys.argv[2:]
    timer = _Timer()
    event.register("numba:compile", timer)
    from wolfnav.cli.main import main as wolfnav_main

    try:
        status = wolfnav_main(argv)
    finally:
        event.unregister("numba:compile", timer)
        floor = _floor()
        kernels = dict(timer.seconds.most_common())
        record = {"kernels": kernels, "compiles": timer.compiles, "floor_s": floor}
        with open(log, "w", encoding="utf-8") as out:
            json.dump(record, out)
    return status


if __name__ == "__main__":
    sys.exit(main())
