"""The Dask driver: cases to a cluster, rows back into the store in chunks, a progress bar.

``run_sweep`` starts a ``LocalCluster`` of single-threaded worker processes (one per core,
one BLAS thread each), or connects to a running scheduler, and submits one Dask task per case.
A worker that dies is Dask's to handle: the scheduler runs its tasks elsewhere, and a case
that killed ``distributed.scheduler.allowed-failures`` workers comes back as ``KilledWorker``,
which becomes failed rows. Ctrl-C stops the submission, keeps every finished row and closes
the cluster.
"""

from __future__ import annotations

import contextlib
import dataclasses
import logging
import os
import secrets
import signal
import sys
import time
from collections.abc import Callable
from pathlib import Path

import dask
from distributed import Client, LocalCluster, as_completed
from distributed.diagnostics.plugin import WorkerPlugin

from harness.errors import BadInput
from harness.sweep.compute import Outcome, Row, failed_rows, run_case
from harness.sweep.plan import Case, SweepSpec, plan
from harness.sweep.store import ResultStore

__all__ = ["SweepRun", "connect", "run_sweep"]

#: Environment of every local worker process: one BLAS thread, since Dask gives each core a
#: worker of its own and nested threads would only compete for the same cores.
WORKER_ENVIRON = {"OMP_NUM_THREADS": 1, "OPENBLAS_NUM_THREADS": 1, "MKL_NUM_THREADS": 1}

Progress = Callable[[int, int], None]


@dataclasses.dataclass(frozen=True)
class SweepRun:
    """What one call of ``run_sweep`` did.

    Parameters
    ----------
    out : Path
    tasks : int
        Tasks of the whole sweep.
    done_before : int
        Rows already in the folder when it started (``--resume``).
    written : int
        Rows written by this call.
    failed, diverged : int
        Of ``written``: tasks that raised or lost their worker; that diverged.
    seconds : float
        Wall time of the submission and collection [s].
    workers : int
        Workers of the cluster when the sweep started.
    interrupted : bool
        Stopped by Ctrl-C before every task had a row.
    """

    out: Path
    tasks: int
    done_before: int
    written: int
    failed: int
    diverged: int
    seconds: float
    workers: int
    interrupted: bool

    @property
    def rate(self) -> float:
        """Rows per second of wall time [1/s]."""
        return self.written / self.seconds if self.seconds > 0 else 0.0


class _IgnoreInterrupt(WorkerPlugin):
    """Workers leave Ctrl-C to the driver: the terminal sends SIGINT to the whole group."""

    def setup(self, worker) -> None:  # noqa: D102
        with contextlib.suppress(ValueError):  # not the main thread: nothing to do
            signal.signal(signal.SIGINT, signal.SIG_IGN)


@contextlib.contextmanager
def _sigint_ignored():
    """SIGINT ignored while worker processes are spawned: they inherit it, and Python leaves an
    ignored SIGINT ignored, so the terminal's Ctrl-C reaches only the driver."""
    try:
        previous = signal.signal(signal.SIGINT, signal.SIG_IGN)
    except ValueError:  # not the main thread: signals are not ours to set
        yield
        return
    try:
        yield
    finally:
        signal.signal(signal.SIGINT, previous)


def _quiet_shutdown() -> None:
    """Closing a cluster with tasks in flight logs every broken connection: not news."""
    for name in ("distributed", "asyncio", "tornado"):
        logging.getLogger(name).setLevel(logging.CRITICAL)


@contextlib.contextmanager
def connect(scheduler: str | None, workers: int | None):
    """A client of ``scheduler``, or of a new LocalCluster of ``workers`` processes."""
    if scheduler is not None:
        try:
            client = Client(scheduler, timeout="20s")
        except (OSError, TimeoutError) as exc:
            raise BadInput(f"--scheduler {scheduler}: cannot connect ({exc})") from None
        with client:
            yield client
        return
    n = workers or os.cpu_count() or 1
    with dask.config.set({"distributed.nanny.pre-spawn-environ": WORKER_ENVIRON}), \
            _sigint_ignored():
        cluster = LocalCluster(n_workers=n, threads_per_worker=1, processes=True,
                               dashboard_address=":0", silence_logs=logging.ERROR)
    try:
        with Client(cluster) as client:
            client.register_plugin(_IgnoreInterrupt(), name="crosscheck-ignore-sigint")
            yield client
    except BaseException:
        _quiet_shutdown()
        raise
    finally:
        cluster.close()


class _Collector:
    """Rows in memory until a chunk is full or old enough, then one Parquet part."""

    def __init__(self, store: ResultStore, chunk_rows: int, flush_seconds: float) -> None:
        self.store, self.chunk_rows, self.flush_seconds = store, chunk_rows, flush_seconds
        self.buffer: list[Row] = []
        self.last = time.monotonic()
        self.written = self.failed = self.diverged = 0

    def add(self, rows: list[Row]) -> None:
        self.buffer.extend(rows)
        self.failed += sum(r.outcome == Outcome.FAILED.value for r in rows)
        self.diverged += sum(r.outcome == Outcome.DIVERGED.value for r in rows)
        if (len(self.buffer) >= self.chunk_rows
                or time.monotonic() - self.last >= self.flush_seconds):
            self.flush()

    def flush(self) -> None:
        rows, self.buffer = self.buffer, []
        try:
            self.written += self.store.append(rows)
        except BaseException:  # an interrupt mid-write: the part was not renamed into place
            self.buffer = rows + self.buffer
            raise
        self.last = time.monotonic()


def _rows_of(future, case: Case) -> list[Row]:
    """The case's rows, or failed rows saying why Dask could not deliver them."""
    if future.status == "finished":
        return future.result()
    try:
        exc = future.exception()
    except Exception as cause:  # noqa: BLE001 - cancelled by the scheduler, say
        exc = cause
    return failed_rows(case, f"dask: {type(exc).__name__}: {exc}".splitlines()[0])


def _bar(total: int, initial: int, enabled: bool):
    from tqdm import tqdm

    return tqdm(total=total, initial=initial, unit="task", file=sys.stderr, smoothing=0.1,
                disable=None if enabled else True, dynamic_ncols=True)


def run_sweep(spec: SweepSpec, *, out: str | Path, resume: bool = False,
              scheduler: str | None = None, workers: int | None = None,
              client: Client | None = None, chunk_rows: int = 100,
              flush_seconds: float = 30.0, progress: bool = True,
              on_progress: Progress | None = None) -> SweepRun:
    """Compute every task of ``spec`` not yet in ``out``; rows go to ``out/rows``.

    Parameters
    ----------
    spec : SweepSpec
    out : str or Path
        The sweep's folder.
    resume : bool
        Continue the sweep already in ``out`` (same specification) instead of starting one.
    scheduler : str, optional
        Address of a running Dask scheduler (``tcp://host:8786``).
    workers : int, optional
        Worker processes of the local cluster (default: one per core).
    client : distributed.Client, optional
        An existing client (its cluster is left running); overrides the two above.
    chunk_rows : int
        Rows per Parquet part; a part is also written after ``flush_seconds`` [s].
    progress : bool
        Show a progress bar on stderr (when it is a terminal).
    on_progress : callable, optional
        Called with (rows written and buffered, failed) after every case.

    Raises
    ------
    BadInput
        For a bad specification or folder, or a scheduler that cannot be reached, before
        anything is computed.
    """
    if workers is not None and workers < 1:
        raise BadInput(f"--workers {workers}: must be at least 1")
    model = spec.base_model()
    cases = plan(spec, model)
    store = ResultStore(Path(out))
    store.start(spec, resume=resume)
    done = store.done_ids() if resume else set()
    pending = [c.without(done) for c in cases if any(t.task_id not in done for t in c.tasks)]
    total = sum(len(c.tasks) for c in cases)
    collector = _Collector(store, chunk_rows, flush_seconds)
    start, interrupted, n_workers = time.perf_counter(), False, 0
    if not pending:
        return SweepRun(Path(out), total, len(done), 0, 0, 0, 0.0, 0, False)
    with contextlib.ExitStack() as stack:
        active = client or stack.enter_context(connect(scheduler, workers))
        n_workers = len(active.nthreads())
        bar = stack.enter_context(_bar(total, len(done), progress))
        token = secrets.token_hex(4)  # a run's own Dask keys: a stopped run's may linger
        futures = active.map(run_case, pending, base=model, pure=False,
                             key=[f"case-{c.case_id}-{token}" for c in pending])
        by_key = {f.key: c for f, c in zip(futures, pending, strict=True)}
        try:
            for future in as_completed(futures):
                rows = _rows_of(future, by_key[future.key])
                collector.add(rows)
                bar.update(len(rows))
                bar.set_postfix(failed=collector.failed, diverged=collector.diverged,
                                refresh=False)
                future.release()
                if on_progress is not None:
                    on_progress(collector.written + len(collector.buffer), collector.failed)
        except KeyboardInterrupt:
            interrupted = True
            _quiet_shutdown()
            active.cancel(futures)
        finally:
            collector.flush()
    return SweepRun(Path(out), total, len(done), collector.written, collector.failed,
                    collector.diverged, time.perf_counter() - start, n_workers, interrupted)
