"""The job's computation in a process of its own, so that the engines never share one with the
sinks.

``compute(config)`` forks a child that runs ``harness.nightly.pipeline.run`` and sends back
its progress lines and, at the end, the frozen ``RunResult`` (pickled, about 18 MB for the
default job); the child then exits and gives back everything the engines held: their
libraries (MuJoCo, Exudyn, Drake: about 100 MB resident), their native allocations and the
computation's heap. The job's own process, which writes the recordings and plots (rerun and
matplotlib: about 120 MB more), never loads an engine. On the default job this takes the
memory of the job's processes together from 440 MB (one process) to the figures in the
README (``crosscheck bench --only nightly``).

The child is forked, not spawned: it inherits the job's state as it is (an engine registered
or replaced in this process is the one it runs, as with the workers). Errors keep their
meaning: an exception in the child (``BadInput`` included) is raised again here with its
type and message; a child that dies without a result (killed, out of memory, a crash in
native code) raises ``ComputationLost`` naming how it ended, and the job reports that as its
failure instead of dying with it. A signal to the job (SIGINT, SIGTERM) interrupts it here:
the child is terminated at once (its own workers with it) and ``Interrupted`` goes on up; a
child ended by SIGINT or SIGTERM alone is an interruption of the job too.
"""

from __future__ import annotations

import dataclasses
import gc
import multiprocessing
import pickle
import signal
import traceback
from collections.abc import Callable

__all__ = ["ComputationLost", "Computed", "compute"]

#: How long a child may take to exit, once terminated or once its result is sent, before it
#: is stopped [s].
TERMINATE_GRACE_S = 2.0


class ComputationLost(RuntimeError):
    """The computation's process ended without a result (how it ended is the message)."""


@dataclasses.dataclass(frozen=True)
class Computed:
    """The run's result and what its process used.

    Parameters
    ----------
    result : RunResult
    peak_rss_mb : float
        The computation process's peak resident memory [MB] (``ru_maxrss``).
    workers_peak_rss_mb : float
        The largest of its worker processes' peaks [MB] (0 with one job).
    """

    result: object
    peak_rss_mb: float
    workers_peak_rss_mb: float


def _child(connection, config, run_id: str | None) -> None:
    """The computation process: progress lines, then ("result", ...) or ("error", ...)."""
    import resource

    from harness.heap import release
    from harness.nightly.pipeline import run

    def progress(message: str) -> None:
        release()  # at every unit's start: 9 MB off the default job's peak, 0.1 s in all
        connection.send(("progress", message))

    try:
        result = run(config, run_id=run_id, progress=progress)
    except KeyboardInterrupt as exc:  # the job's handlers, inherited: 128 + the signal
        raise SystemExit(getattr(exc, "status", 128 + signal.SIGINT)) from None
    except BaseException as exc:  # noqa: BLE001 - every error goes back to the job
        connection.send(("error", _portable(exc), traceback.format_exc()))
        return
    peaks = [resource.getrusage(who).ru_maxrss / 1024.0
             for who in (resource.RUSAGE_SELF, resource.RUSAGE_CHILDREN)]
    # pickled here, unpickled by the job only once this process has gone: unpickling imports
    # the computation's modules into the job's process, which must not hold them beside ours
    connection.send(("result", pickle.dumps(Computed(result, *peaks))))


def _portable(exc: BaseException) -> BaseException:
    """``exc`` if it pickles (and unpickles), else a RuntimeError with its text."""
    try:
        pickle.loads(pickle.dumps(exc))  # noqa: S301 - our own bytes, just made
        return exc
    except Exception:  # noqa: BLE001 - an exception holding something that does not pickle
        return RuntimeError(f"{type(exc).__name__}: {exc}")


def compute(config, *, run_id: str | None = None,
            progress: Callable[[str], None] = lambda _m: None) -> Computed:
    """``pipeline.run(config)`` in a forked child; its progress lines go to ``progress``."""
    context = multiprocessing.get_context("fork")
    ours, theirs = context.Pipe(duplex=False)
    # not a daemon: with --jobs N it starts the workers itself
    process = context.Process(target=_child, args=(theirs, config, run_id),
                              name="crosscheck-computation")
    gc.freeze()  # the child's collections then never write to the pages it shares with us
    try:
        process.start()
    finally:
        gc.unfreeze()
    theirs.close()
    try:
        return _receive(ours, process, progress)
    finally:
        ours.close()
        _stop(process)


def _receive(connection, process, progress: Callable[[str], None]) -> Computed:
    while True:
        try:
            message = connection.recv()
        except EOFError:
            process.join()
            raise _ended(process.exitcode) from None
        kind, *body = message
        if kind == "progress":
            progress(body[0])
        elif kind == "error":
            exc, text = body
            raise exc from ComputationLost(f"in the computation process:\n{text}")
        else:
            # it exits once its result is sent; one stuck in its exit is stopped, not waited for
            process.join(TERMINATE_GRACE_S)
            _stop(process)
            return pickle.loads(body[0])  # noqa: S301 - from our own fork


def _ended(code: int | None) -> BaseException:
    """What a child that sent no result means: an interruption, or a lost computation."""
    from harness.nightly.job import Interrupted

    signum = -code if code is not None and code < 0 else (code or 0) - 128
    if signum in (signal.SIGINT, signal.SIGTERM):
        # by the job's own handlers (exit 128 + the signal) or by the signal's default action
        # (a signal sent to the child alone): either way the job was interrupted
        return Interrupted(signum)
    if code is not None and code < 0:
        return ComputationLost(f"the computation process was killed by "
                               f"{signal.Signals(-code).name}")
    return ComputationLost(f"the computation process exited with status {code} and no "
                           "result")


def _stop(process) -> None:
    """Make sure the child is gone (at once if it is still running: an interrupt)."""
    if process.is_alive():
        process.terminate()
        process.join(TERMINATE_GRACE_S)
        if process.is_alive():
            process.kill()
    process.join()
