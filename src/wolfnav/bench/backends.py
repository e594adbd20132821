"""Where a sweep's episodes run: in this process, in local processes, or on a Dask cluster.

Every backend has the same small interface: :meth:`start`, :meth:`run` (submit tasks, yield
``(task, outcome, exception)`` as each completes) and :meth:`close`. Workers only run
:func:`~wolfnav.bench.tasks.run_task` and return its record: the parent process owns the
results file.
"""

from __future__ import annotations

import multiprocessing
import os
import signal
import sys
from collections.abc import Iterator, Sequence
from concurrent.futures import Future, ProcessPoolExecutor, as_completed
from typing import Any

from threadpoolctl import threadpool_limits

from wolfnav.bench.config import EpisodeTask
from wolfnav.bench.tasks import Completed, Outcome, run_task
from wolfnav.errors import ParameterError


class SequentialBackend:
    """Episodes one after another in this process."""

    name = "sequential"

    def run(self, tasks: Sequence[EpisodeTask]) -> Iterator[Completed]:
        """Yield ``(task, outcome, None)`` for each task in order."""
        for task in tasks:
            yield task, run_task(task), None

    def start(self) -> None:
        """Nothing to start."""

    def close(self, interrupted: bool = False) -> None:
        """Nothing to release."""


def _worker_start() -> None:
    """Set up a worker process: Ctrl-C is the parent's to handle, and the BLAS and OpenMP
    libraries run one thread each. A worker has a core of its own; the BLAS library's
    threads would spin on the others' cores after each call (``docs/design-notes.md``)."""
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    for name in ("OPENBLAS_NUM_THREADS", "OMP_NUM_THREADS", "MKL_NUM_THREADS"):
        os.environ[name] = "1"  # for the libraries loaded later
    threadpool_limits(1)  # and those loaded already


class ProcessBackend:
    """A :class:`~concurrent.futures.ProcessPoolExecutor` of ``workers`` processes."""

    def __init__(self, workers: int) -> None:
        self.workers = workers
        self.name = f"{workers} local processes"
        self._pool: ProcessPoolExecutor | None = None

    def _executor(self) -> ProcessPoolExecutor:
        if self._pool is None:
            methods = multiprocessing.get_all_start_methods()
            method = "forkserver" if "forkserver" in methods else "spawn"
            self._pool = ProcessPoolExecutor(
                max_workers=self.workers,
                mp_context=multiprocessing.get_context(method),
                initializer=_worker_start,
            )
        return self._pool

    def start(self) -> None:
        """Start the worker processes."""
        self._executor()

    def run(self, tasks: Sequence[EpisodeTask]) -> Iterator[Completed]:
        """Submit every task; yield them as they complete."""
        if not tasks:
            return
        pool = self._executor()
        futures: dict[Future[Outcome], EpisodeTask] = {pool.submit(run_task, t): t for t in tasks}
        try:
            for future in as_completed(futures):
                task = futures.pop(future)
                try:
                    yield task, future.result(), None
                except Exception as exc:
                    yield task, None, exc
        finally:
            for future in futures:
                future.cancel()

    def close(self, interrupted: bool = False) -> None:
        """Shut the pool down (without waiting for running episodes when interrupted)."""
        if self._pool is not None:
            self._pool.shutdown(wait=not interrupted, cancel_futures=True)
            self._pool = None


def _distributed() -> Any:
    """The optional ``distributed`` package (the ``dask`` extra)."""
    try:
        import distributed  # optional dependency: imported only when a scheduler is given
    except ImportError:
        raise ParameterError(
            "--scheduler needs dask.distributed: pip install 'wolfnav[dask]'"
        ) from None
    return distributed


class DaskBackend:
    """Episodes as tasks of a Dask distributed cluster (``client.submit``, ``as_completed``).

    ``scheduler`` is an address (``tcp://host:8786``) or an existing ``distributed.Client``.
    The workers need wolfnav installed in the same version.
    """

    def __init__(self, scheduler: Any) -> None:
        self.scheduler = scheduler
        self._client: Any = None
        self._owned = False
        self.name = f"Dask scheduler {getattr(scheduler, 'scheduler', None) or scheduler}"

    def _connect(self) -> Any:
        if self._client is not None:
            return self._client
        distributed = _distributed()
        if isinstance(self.scheduler, distributed.Client):
            self._client = self.scheduler
            return self._client
        if not isinstance(self.scheduler, str) or not self.scheduler.strip():
            raise ParameterError(
                f"scheduler must be an address like tcp://host:8786, got {self.scheduler!r}"
            )
        try:
            self._client = distributed.Client(self.scheduler, timeout="20s")
        except (OSError, TimeoutError, ValueError) as exc:
            raise ParameterError(
                f"cannot connect to the Dask scheduler at {self.scheduler!r}: {exc}"
            ) from None
        self._owned = True
        return self._client

    def start(self) -> None:
        """Connect to the scheduler; say so when it has no workers yet."""
        client = self._connect()
        try:
            workers = client.scheduler_info().get("workers", {})
        except Exception:
            return
        if not workers:
            print(
                f"wolfnav bench: the Dask scheduler {self.scheduler} has no workers yet; waiting",
                file=sys.stderr,
                flush=True,
            )

    def run(self, tasks: Sequence[EpisodeTask]) -> Iterator[Completed]:
        """Submit every task to the cluster; yield them as they complete."""
        if not tasks:
            return
        client = self._connect()
        pending: dict[str, tuple[Any, EpisodeTask]] = {}
        for task in tasks:
            future = client.submit(run_task, task, pure=False)
            pending[future.key] = (future, task)
        try:
            completed = _distributed().as_completed([f for f, _ in pending.values()])
            for future in completed:
                _, task = pending.pop(future.key)
                if future.status == "finished":
                    yield task, future.result(), None
                else:
                    try:
                        exc = future.exception()
                    except Exception as err:
                        exc = err
                    yield task, None, exc or RuntimeError(f"task {future.status}")
                future.release()
        finally:
            if pending:
                client.cancel([f for f, _ in pending.values()])

    def close(self, interrupted: bool = False) -> None:
        """Close the client if this backend opened it."""
        if self._client is not None and self._owned:
            self._client.close()
        self._client = None


Backend = SequentialBackend | ProcessBackend | DaskBackend


def make_backend(workers: int = 1, scheduler: Any = None) -> Backend:
    """The backend for ``workers`` local processes or a Dask ``scheduler``."""
    if isinstance(workers, bool) or not isinstance(workers, int) or workers < 1:
        raise ParameterError(f"workers must be a positive integer, got {workers!r}")
    if scheduler is not None:
        if workers != 1:
            raise ParameterError("give either workers (local processes) or a Dask scheduler")
        return DaskBackend(scheduler)
    return ProcessBackend(workers) if workers > 1 else SequentialBackend()
