"""Display units of the sinks: a series shown in the SI-prefixed unit in which it reads between
1 and 1000 (``mm``, ``um``...), for the PNG plots and the recordings alike.

A viewer's or a plot's axis ticks of a 1e-5 m error are otherwise all "0" or all "1e-5".
"""

from __future__ import annotations

import dataclasses
import math

__all__ = ["DisplayUnit", "display_unit"]

#: SI prefixes by power of 1000.
_PREFIXES = {0: "", -1: "m", -2: "u", -3: "n", -4: "p", -5: "f", 1: "k", 2: "M"}


@dataclasses.dataclass(frozen=True)
class DisplayUnit:
    """How a series is shown: ``shown = factor * value`` in ``label``.

    Parameters
    ----------
    label : str
        The unit shown (``"mm"``, ``"um/s^2"``...).
    factor : float
        Multiplier from the SI value [-], a power of 1000.
    """

    label: str
    factor: float


def display_unit(unit: str, peak: float) -> DisplayUnit:
    """The SI-prefixed ``unit`` in which ``peak`` [``unit``] reads between 1 and 1000.

    The prefix goes in front of the whole unit (``um/s^2``); a zero or non-finite peak keeps
    the SI unit.
    """
    if not (math.isfinite(peak) and peak > 0):
        return DisplayUnit(unit, 1.0)
    power = max(min(math.floor(math.log10(peak) / 3), max(_PREFIXES)), min(_PREFIXES))
    return DisplayUnit(f"{_PREFIXES[power]}{unit}", 1000.0 ** (-power))
