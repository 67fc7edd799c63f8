"""The job's worker processes: one pool for the whole job, units of work run in a fixed order.

A unit is a frozen task object with a ``label`` (what it computes, for progress lines and
failures) and a ``run()`` that returns its result; tasks catch their own errors (an engine
that raises is a ``Failure`` the task returns). ``Workers.map(tasks)`` returns the results in
the order of ``tasks``, whatever order the processes finish in, so ``--jobs N`` gives the
results of ``--jobs 1``. With one job the tasks run in this process, one after the other.

Every process of the job runs one BLAS thread: the job's own while inside ``Workers``
(limited on entering and before each stage's units: with one job it runs every unit, and a
vehicle's matrices are far too small to gain from a second thread, which on a busy machine
only spins), and each worker (``threadpoolctl`` limits the
libraries already loaded, the environment those loaded later). A worker ignores SIGINT
(Ctrl-C reaches the whole process group; the job handles it) and dies on SIGTERM. When the job
is interrupted the workers are terminated at once. A worker that dies (killed, out of memory,
a crash in native code) breaks the pool: the results already in are kept, the pool is started
again and the unfinished units are run once more, one at a time, so that a unit that kills its
worker again is that unit's failure only.
"""

from __future__ import annotations

import concurrent.futures
import contextlib
import dataclasses
import multiprocessing
import os
import signal
from collections.abc import Callable, Sequence
from concurrent.futures.process import BrokenProcessPool
from typing import Protocol

__all__ = ["BLAS_THREADS", "Lost", "Task", "Workers"]

#: BLAS (and OpenMP) threads per worker: the workers share the cores, so one each.
BLAS_THREADS = 1
#: How long ``terminate`` waits for the executor's manager thread to tear the pool down once
#: the workers are gone [s]: it takes milliseconds; the bound only keeps a stuck thread from
#: holding up an interrupted job.
_TEARDOWN_SECONDS = 2.0
#: The variables libraries read when they load to size their thread pools.
_THREAD_VARIABLES = ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS",
                     "BLIS_NUM_THREADS", "VECLIB_MAXIMUM_THREADS", "NUMEXPR_NUM_THREADS")


class Task(Protocol):
    """A unit of work: frozen and picklable, module-level ``run``."""

    @property
    def label(self) -> str: ...

    def run(self) -> object: ...


@dataclasses.dataclass(frozen=True)
class Lost:
    """A unit whose worker died twice (``message``: the pool's error)."""

    label: str
    message: str


def _start_worker() -> None:
    """Worker initializer: one BLAS thread; SIGINT ignored, SIGTERM kills.

    The worker is forked with both signals blocked (``_held``), so that one arriving before
    this runs meets these dispositions, never the job's own handlers (which would raise inside
    the initializer and leave the worker behind); they are unblocked once set.
    """
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    signal.signal(signal.SIGTERM, signal.SIG_DFL)
    signal.pthread_sigmask(signal.SIG_UNBLOCK, _STOP_SIGNALS)
    for name in _THREAD_VARIABLES:
        os.environ[name] = str(BLAS_THREADS)
    from threadpoolctl import threadpool_limits

    threadpool_limits(BLAS_THREADS)  # the limit stays: nothing restores it


_STOP_SIGNALS = {signal.SIGINT, signal.SIGTERM}


@contextlib.contextmanager
def _held():
    """SIGINT and SIGTERM blocked in this thread (delivered when it ends): workers forked
    inside inherit the mask, and ``_start_worker`` unblocks it once their handlers are set."""
    previous = signal.pthread_sigmask(signal.SIG_BLOCK, _STOP_SIGNALS)
    try:
        yield
    finally:
        signal.pthread_sigmask(signal.SIG_SETMASK, previous)


def _run(task: Task) -> object:
    return task.run()


class Workers:
    """``jobs`` processes for the job (none for one job), created once, used by every stage.

    Use as a context manager: inside it this process runs one BLAS thread too; leaving it
    normally waits for the workers, leaving it by an exception (an interrupt) terminates them.

    Parameters
    ----------
    jobs : int
        Processes [-], at least 1; at most the machine's cores are started.
    """

    def __init__(self, jobs: int) -> None:
        self.jobs = max(1, min(jobs, os.cpu_count() or 1)) if jobs > 1 else 1
        self._pool: concurrent.futures.ProcessPoolExecutor | None = None
        self._limits: list = []

    def __enter__(self) -> Workers:
        self._limit()  # this process too: with one job it runs every unit
        return self

    def _limit(self) -> None:
        """One BLAS thread in this process for every library loaded so far."""
        from threadpoolctl import threadpool_limits

        self._limits.append(threadpool_limits(BLAS_THREADS))

    def __exit__(self, kind, _value, _traceback) -> None:
        try:
            if kind is None:
                self.close()
            else:
                self.terminate()
        finally:
            for limits in reversed(self._limits):
                limits.restore_original_limits()
            self._limits.clear()

    def map(self, tasks: Sequence[Task], progress: Callable[[str], None] = lambda _m: None
            ) -> list[object]:
        """Each task's result (or ``Lost``), in the order of ``tasks``."""
        if self.jobs == 1:
            if self._limits:  # inside the context: the libraries loaded since are limited too
                self._limit()
            out = []
            for task in tasks:
                progress(task.label)
                out.append(task.run())
            return out
        with _held():  # the executor forks its workers while tasks are submitted
            futures = [self._executor().submit(_run, task) for task in tasks]
        out: list[object] = []
        broken = []
        for k, (task, future) in enumerate(zip(tasks, futures, strict=True)):
            try:
                out.append(future.result())
                progress(f"{task.label} done")
            except BrokenProcessPool:
                out.append(None)
                broken.append(k)
        if broken:
            self.terminate()
            for k in broken:
                progress(f"{tasks[k].label} again (a worker died)")
                out[k] = self._alone(tasks[k])
        return out

    def _alone(self, task: Task) -> object:
        """Run ``task`` with no other unit beside it: if its worker dies, it is the cause."""
        try:
            with _held():
                future = self._executor().submit(_run, task)
            return future.result()
        except BrokenProcessPool as exc:
            self.terminate()
            return Lost(task.label, f"{type(exc).__name__}: {exc}".splitlines()[0])

    def _executor(self) -> concurrent.futures.ProcessPoolExecutor:
        if self._pool is None:
            # fork: the workers inherit the loaded engines and libraries (and Python 3.14's
            # default, forkserver, would import them again in every worker)
            self._pool = concurrent.futures.ProcessPoolExecutor(
                max_workers=self.jobs, initializer=_start_worker,
                mp_context=multiprocessing.get_context("fork"))
        return self._pool

    def close(self) -> None:
        """Wait for the workers to exit."""
        if self._pool is not None:
            self._pool.shutdown()
            self._pool = None

    def terminate(self) -> None:
        """Stop the workers now, not when their units finish (an interrupt, a broken pool)."""
        if self._pool is None:
            return
        # a second Ctrl-C must not cut this short: signals wait until the workers are gone
        held = signal.pthread_sigmask(signal.SIG_BLOCK, _STOP_SIGNALS)
        try:
            # Python 3.11's executor has no public terminate for its processes
            processes = list((getattr(self._pool, "_processes", None) or {}).values())
            manager = getattr(self._pool, "_executor_manager_thread", None)
            for process in processes:
                process.terminate()
            self._pool.shutdown(wait=False, cancel_futures=True)
            for process in processes:
                process.join(timeout=1.0)
            # the manager thread now tears the pool down (its pipes too): wait for it, or its
            # teardown races the job's exit ("Bad file descriptor" printed on Ctrl-C)
            if manager is not None:
                manager.join(timeout=_TEARDOWN_SECONDS)
            self._pool = None
        finally:
            signal.pthread_sigmask(signal.SIG_SETMASK, held)
