"""Read-only numpy arrays for frozen result objects."""

from __future__ import annotations

import numpy as np

__all__ = ["frozen"]


def frozen(value, dtype=float) -> np.ndarray:
    """A read-only copy of ``value`` as an array of ``dtype``.

    Frozen dataclasses hold their arrays through this, so a result cannot be changed after it was
    computed (a stale or edited value would otherwise pass a comparison unnoticed).
    """
    array = np.array(value, dtype=dtype)
    array.setflags(write=False)
    return array
