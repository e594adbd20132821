"""Where a sweep's episodes run: in this process, in local processes, or on a Dask cluster.

Every backend has the same small interface: :meth:`start` (with the warm-up tasks of
:func:`warm_up_tasks`), :meth:`run` (submit tasks, yield ``(task, outcome, exception)`` as
each completes) and :meth:`close`. Workers only run :func:`~wolfnav.bench.tasks.run_task`
and return its record: the parent process owns the results file. The local processes are
a small pool of our own, which knows which episode each worker runs, so that a worker that
dies is replaced and its episode run again (``docs/design-notes.md``).
"""

from __future__ import annotations

import multiprocessing
import os
import signal
import sys
from collections import deque
from collections.abc import Iterator, Sequence
from dataclasses import replace
from multiprocessing.connection import Connection, wait
from typing import Any

from threadpoolctl import threadpool_limits

from wolfnav.bench.config import EpisodeTask
from wolfnav.bench.progress import note
from wolfnav.bench.tasks import Completed, error_record, run_task
from wolfnav.errors import ParameterError, WolfnavError

# Steps of a warm-up episode: some kernels are first called after a few steps (the
# cost-to-go's rewind, D* Lite's cell updates); 50 steps take 0.02-0.2 s (measured).
WARM_UP_STEPS = 50


class SequentialBackend:
    """Episodes one after another in this process."""

    name = "sequential"

    def run(self, tasks: Sequence[EpisodeTask]) -> Iterator[Completed]:
        """Yield ``(task, outcome, None)`` for each task in order."""
        for task in tasks:
            yield task, run_task(task), None

    def start(self, warm: Sequence[EpisodeTask] = ()) -> None:
        """Run the ``warm`` tasks (see :func:`warm_up_tasks`)."""
        warm_up(warm)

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


def warm_up_tasks(tasks: Sequence[EpisodeTask], steps: int = WARM_UP_STEPS) -> list[EpisodeTask]:
    """``steps``-step copies of the first task of each planner, parameters and kind of world
    in ``tasks``: running them compiles (or loads from the disk cache) the kernels the sweep
    needs and sets up its scenarios, so that this time is not counted in the episodes'."""
    chosen: dict[tuple, EpisodeTask] = {}
    for task in tasks:
        obstacles = task.scenario_data.get("obstacles") or []
        kind = (
            tuple(sorted(task.scenario_data.get("world") or {})),
            tuple(sorted({str(k) for o in obstacles if isinstance(o, dict) for k in o})),
        )
        setting = (task.planner, repr(sorted(task.params.items())), kind)
        chosen.setdefault(setting, replace(task, max_steps=steps, keep=False))
    return list(chosen.values())


def warm_up(tasks: Sequence[EpisodeTask]) -> None:
    """Run ``tasks`` (from :func:`warm_up_tasks`) and forget their records."""
    for task in tasks:
        run_task(task)


def _worker_main(conn: Connection, warm: Sequence[EpisodeTask]) -> None:
    """A worker process: warm up, say so, then run each task it is sent and send back
    ``(outcome, None)`` or ``(None, exception)``; stops at ``None`` or a closed pipe."""
    _worker_start()
    warm_up(warm)
    conn.send(None)
    while True:
        try:
            task = conn.recv()
        except (EOFError, OSError):
            return
        if task is None:
            return
        try:
            reply: tuple[Any, BaseException | None] = (run_task(task), None)
        except BaseException as exc:  # run_task records episode errors: this is ours
            reply = (None, RuntimeError(f"{type(exc).__name__}: {exc}"))
        conn.send(reply)


def _death(exitcode: int | None) -> str:
    if exitcode is not None and exitcode < 0:
        try:
            return f"killed by {signal.Signals(-exitcode).name}"
        except ValueError:
            return f"killed by signal {-exitcode}"
    return f"exit status {exitcode}"


class _Worker:
    """One worker process and the pipe to it; runs one task at a time."""

    def __init__(self, context: Any, warm: Sequence[EpisodeTask]) -> None:
        self.conn, child = context.Pipe()
        self.process = context.Process(target=_worker_main, args=(child, warm), daemon=True)
        self.process.start()
        child.close()
        self.ready = False
        self.task: EpisodeTask | None = None

    def stop(self, now: bool) -> None:
        """Ask the process to end after its task, or end it now (``now``)."""
        if now:
            self.process.terminate()
        else:
            try:
                self.conn.send(None)
            except OSError:
                pass
        self.process.join(timeout=None if not now else 2.0)
        if self.process.is_alive():
            self.process.kill()
            self.process.join()
        self.conn.close()


class ProcessBackend:
    """``workers`` local processes, each running one episode at a time.

    A worker that dies (killed, out of memory) is replaced, and its episode is run once
    more; when it dies on that episode again, the episode is recorded with status ``error``.
    ``context`` is the multiprocessing start method (default ``forkserver`` where there is
    one, else ``spawn``).
    """

    def __init__(self, workers: int, context: str | None = None) -> None:
        self.workers = workers
        self.name = f"{workers} local processes"
        if context is None:
            methods = multiprocessing.get_all_start_methods()
            context = "forkserver" if "forkserver" in methods else "spawn"
        self._context = multiprocessing.get_context(context)
        if context == "forkserver":  # workers forked with wolfnav imported: 3.7 s, not 9-13 s
            self._context.set_forkserver_preload(["__main__", "wolfnav.bench.tasks"])
        self._warm: list[EpisodeTask] = []
        self._pool: list[_Worker] = []
        self.retried: list[tuple[EpisodeTask, str]] = []
        self._failed_starts = 0

    def start(self, warm: Sequence[EpisodeTask] = ()) -> None:
        """Start the worker processes; each runs the ``warm`` tasks (discarded) before it
        takes episodes, and this returns when all are ready."""
        if not self._pool:
            self._warm = list(warm)
            warm_up(self._warm)  # here first: kernels compile once, the workers load them
        while len(self._pool) < self.workers:
            self._pool.append(_Worker(self._context, self._warm))
        for worker in self._pool:
            self._ready(worker)

    def _ready(self, worker: _Worker) -> bool:
        """Wait for a new worker's warm-up; False when it died instead."""
        if not worker.ready:
            try:
                worker.ready = worker.conn.recv() is None
            except (EOFError, OSError):
                return False
        return worker.ready

    def _replace(self, worker: _Worker) -> _Worker:
        worker.process.join()
        worker.conn.close()
        if not worker.ready:  # died in its warm-up: a new one would too, in the end
            self._failed_starts += 1
            if self._failed_starts > 2 * self.workers:
                raise WolfnavError(
                    f"the worker processes of {self.name} die as they start "
                    f"({_death(worker.process.exitcode)})"
                )
        fresh = _Worker(self._context, self._warm)
        self._pool[self._pool.index(worker)] = fresh
        return fresh

    def run(self, tasks: Sequence[EpisodeTask]) -> Iterator[Completed]:
        """Send the tasks to the workers one at a time each; yield them as they complete."""
        if not tasks:
            return
        self.start()
        queue = deque(tasks)
        deaths: dict[tuple, int] = {}
        while queue or any(w.task is not None for w in self._pool):
            for worker in list(self._pool):
                if worker.task is not None or not queue:
                    continue
                if not worker.process.is_alive() or not self._ready(worker):
                    worker = self._replace(worker)  # died after its last episode
                    if not self._ready(worker):
                        continue
                try:
                    worker.conn.send(queue[0])
                except OSError:  # died before it took the task: it did not run it
                    continue
                worker.task = queue.popleft()
            busy = [w for w in self._pool if w.task is not None]
            if not busy:  # every worker died in its warm-up: start new ones
                continue
            ready = wait([w.conn for w in busy] + [w.process.sentinel for w in busy])
            for worker in busy:
                if worker.conn not in ready and worker.process.sentinel not in ready:
                    continue
                task = worker.task
                assert task is not None
                try:
                    outcome, exc = worker.conn.recv()
                except (EOFError, OSError):  # died: nothing was sent
                    worker.process.join(5.0)
                    death = _death(worker.process.exitcode)
                    deaths[task.key] = deaths.get(task.key, 0) + 1
                    self._replace(worker)
                    if deaths[task.key] == 1:
                        self.retried.append((task, death))
                        note(
                            f"wolfnav bench: a worker process died ({death}) running "
                            f"{task.planner} on {task.scenario_name}, seed {task.seed}; started "
                            "a new one, which runs that episode again"
                        )
                        queue.appendleft(task)
                    else:
                        message = f"the worker process died twice running this episode ({death})"
                        yield task, (error_record(task, message), None), None
                    continue
                worker.task = None
                yield task, outcome, exc

    def close(self, interrupted: bool = False) -> None:
        """Stop the workers (at once, ending their episodes, when interrupted)."""
        for worker in self._pool:
            worker.stop(now=interrupted or worker.task is not None)
        self._pool = []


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

    def start(self, warm: Sequence[EpisodeTask] = ()) -> None:
        """Connect to the scheduler; say so when it has no workers yet. (``warm`` is not
        sent: the workers' first episodes load their kernels.)"""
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
