"""Bad input: the one exception type of ours, and the checks that raise it at the boundary.

Every check names the culprit (``where``: a file and key, an option, a field) and the unit, so
the CLI can print it as one line and exit with status 2.
"""

from __future__ import annotations

import enum
import math
from typing import TypeVar

import numpy as np

__all__ = ["BadInput", "finite_number", "parse_enum", "positive_number"]

E = TypeVar("E", bound=enum.Enum)


class BadInput(ValueError):
    """Input that the harness refuses: a malformed file, an unknown name, a value out of range."""


def finite_number(where: str, value: object, unit: str) -> float:
    """``value`` as a finite real float, or BadInput naming ``where`` and the unit.

    Parameters
    ----------
    where : str
        Who holds the value (``"bump-10: height"``, ``"--dt"``).
    value : object
        A Python or numpy real number; bools, strings and complex numbers are refused.
    unit : str
        The value's unit, for the message (``"m"``, ``"s"``, ``"1"``).
    """
    if isinstance(value, bool) or not isinstance(value, int | float | np.floating | np.integer):
        raise BadInput(f"{where}: expected a number [{unit}], got {value!r}")
    value = float(value)
    if not math.isfinite(value):
        raise BadInput(f"{where}: must be finite [{unit}], got {value!r}")
    return value


def positive_number(where: str, value: object, unit: str) -> float:
    """``value`` as a finite float > 0, or BadInput naming ``where`` and the unit."""
    value = finite_number(where, value, unit)
    if value <= 0.0:
        raise BadInput(f"{where}: must be > 0 [{unit}], got {value!r}")
    return value


def parse_enum(cls: type[E], value: E | str, where: str) -> E:
    """A member of the enum ``cls`` from itself or its value, or BadInput listing the known ones."""
    if isinstance(value, cls):
        return value
    try:
        return cls(value)
    except ValueError:
        known = ", ".join(str(m.value) for m in cls)
        raise BadInput(f"{where}: {value!r} is not one of {known}") from None
