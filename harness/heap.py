"""Giving freed heap memory back to the operating system.

The engines allocate and free many small blocks per simulation (Drake's logs, Exudyn's
sensors); glibc keeps the freed pages in its arenas, so a process that ran many simulations
holds tens of MB it no longer uses (73 MB after the nightly job's computation). ``release``
asks glibc to return them (``malloc_trim``); elsewhere it does nothing.

rerun's bindings allocate through their own mimalloc, which keeps freed pages for
``MIMALLOC_PURGE_DELAY`` ms (default 10) and then, in the nightly job, not at all: the seven
recordings left 66 MB resident. ``rerun_allocator`` sets the delay to 0 (pages are given back
when freed: 36 MB left, measured on the half car's recordings) unless the environment sets it;
it must run before rerun is first imported, when mimalloc reads its options.
"""

from __future__ import annotations

import ctypes
import ctypes.util
import functools
import os

__all__ = ["MIMALLOC_PURGE_DELAY_MS", "release", "rerun_allocator"]

#: How long rerun's mimalloc keeps freed pages before returning them [ms].
MIMALLOC_PURGE_DELAY_MS = 0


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


def rerun_allocator() -> None:
    """Have rerun's mimalloc return freed pages at once (call before ``import rerun``)."""
    os.environ.setdefault("MIMALLOC_PURGE_DELAY", str(MIMALLOC_PURGE_DELAY_MS))
