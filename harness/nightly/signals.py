"""SIGINT and SIGTERM while a job runs: ``Interrupted``, raised in the main thread.

A job (the nightly run, the zoo) handles both signals by raising ``Interrupted``, so that it
can stop its workers, keep only complete files and mark its summary interrupted; the exit
status is 128 + the signal's number.
"""

from __future__ import annotations

import contextlib
import signal

__all__ = ["Interrupted", "handled", "ignored"]


class Interrupted(KeyboardInterrupt):
    """A signal stopped the job (SIGINT or SIGTERM): exit status 128 + its number."""

    def __init__(self, signum: int) -> None:
        super().__init__(signal.Signals(signum).name)
        self.signum = signum

    @property
    def status(self) -> int:
        return 128 + self.signum


def _raise_interrupted(signum, _frame) -> None:
    raise Interrupted(signum)


@contextlib.contextmanager
def handled():
    """SIGINT and SIGTERM raise ``Interrupted`` in the main thread while the job runs."""
    old = {s: signal.signal(s, _raise_interrupted) for s in (signal.SIGINT, signal.SIGTERM)}
    try:
        yield
    finally:
        for s, handler in old.items():
            signal.signal(s, handler)


@contextlib.contextmanager
def ignored():
    """Writing the interrupted summary: a second signal must not cut it short."""
    old = {s: signal.signal(s, signal.SIG_IGN) for s in (signal.SIGINT, signal.SIGTERM)}
    try:
        yield
    finally:
        for s, handler in old.items():
            signal.signal(s, handler)
