"""Giving freed heap memory back to the operating system.

The engines allocate and free many small blocks per simulation (Drake's logs, Exudyn's
sensors); glibc keeps the freed pages in its arenas, so a process that ran many simulations
holds tens of MB it no longer uses (73 MB after the nightly job's computation). ``release``
asks glibc to return them (``malloc_trim``); elsewhere it does nothing.
"""

from __future__ import annotations

import ctypes
import ctypes.util
import functools

__all__ = ["release"]


@functools.cache
def _trim():
    name = ctypes.util.find_library("c")
    try:
        return ctypes.CDLL(name).malloc_trim if name else None
    except (OSError, AttributeError):  # not glibc: no malloc_trim
        return None


def release() -> bool:
    """Return freed heap pages to the operating system; True if the C library could."""
    trim = _trim()
    return bool(trim is not None and trim(0) >= 0)
