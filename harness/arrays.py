"""Array helpers shared by the results and the checks: read-only copies, relative errors.

Low in the dependency order (numpy only), so that the engines' adapters, the assembler's
benchmarks and the comparison all measure an error by the same definition.
"""

from __future__ import annotations

import numpy as np

__all__ = ["frozen", "relative_error", "relative_error_map"]


def frozen(value, dtype=float) -> np.ndarray:
    """A read-only copy of ``value`` as an array of ``dtype``.

    Frozen dataclasses hold their arrays through this, so a result cannot be changed after it was
    computed (a stale or edited value would otherwise pass a comparison unnoticed).
    """
    array = np.array(value, dtype=dtype)
    array.setflags(write=False)
    return array


def relative_error_map(a, b) -> np.ndarray:
    """``|a - b| / max|b|`` entry by entry (absolute where ``b`` is all zero).

    Raises
    ------
    ValueError
        If the shapes differ: broadcasting one against the other would compare wrong entries.
    """
    a, b = np.asarray(a, float), np.asarray(b, float)
    if a.shape != b.shape:
        raise ValueError(f"shapes differ: {a.shape} against {b.shape}")
    scale = float(np.abs(b).max()) if b.size else 0.0
    return np.abs(a - b) / (scale if scale > 0 else 1.0)


def relative_error(a, b) -> float:
    """``max|a - b| / max|b|``: the error relative to the largest entry of the reference ``b``.

    A zero reference compares absolutely; empty arrays agree (0.0); NaN anywhere gives NaN.
    """
    errors = relative_error_map(a, b)
    return float(errors.max()) if errors.size else 0.0
