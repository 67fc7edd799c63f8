"""Test support, like ``numpy.testing``: one comparison helper that names its tolerance.

Every numeric assertion in the tests goes through ``assert_close`` with a named tolerance (an
object with ``name``, ``value`` and ``reason``, such as ``harness.check.compare.Tolerance``), so a
failure says which quantity, by how much, against which bound, and why the bound has its value.
"""

from __future__ import annotations

import time
from collections.abc import Callable

import numpy as np

from harness.arrays import relative_error

__all__ = ["assert_close", "relative_error", "wait_until"]


def assert_close(name: str, got, want, tolerance) -> float:
    """Assert that ``got`` equals ``want`` within ``tolerance`` (relative to max|want|).

    Parameters
    ----------
    name : str
        The quantity, for the message (``"S of mujoco"``).
    got, want : array_like
        The value under test and the reference, of one shape.
    tolerance
        A named tolerance: ``.name``, ``.value`` and ``.reason``.

    Returns
    -------
    float
        The relative error, for tests that also check it is not suspiciously small.
    """
    try:
        error = relative_error(got, want)
    except ValueError as exc:  # shapes differ
        raise AssertionError(f"{name}: {exc}") from None
    if not (np.isfinite(error) and error <= tolerance.value):
        raise AssertionError(f"{name}: relative error {error:.3g} > {tolerance.name} = "
                             f"{tolerance.value:g} ({tolerance.reason})")
    return error


def wait_until(condition: Callable[[], object], *, timeout: float, what: str,
               poll: float = 0.02) -> object:
    """Poll ``condition`` until it is truthy and return its value; fail naming ``what`` after
    ``timeout`` [s]. Tests wait for a state this way, never for a fixed time."""
    deadline = time.monotonic() + timeout
    while True:
        value = condition()
        if value:
            return value
        if time.monotonic() > deadline:
            raise AssertionError(f"{what}: not within {timeout:g} s")
        time.sleep(poll)
