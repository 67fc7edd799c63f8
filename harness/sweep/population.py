"""A population of vehicles: parameter ranges sampled by a seeded Latin hypercube.

A ``Range`` spans one parameter [its SI unit] uniformly or log-uniformly; ``Population``
draws ``size`` vehicles from the ranges with ``scipy.stats.qmc.LatinHypercube`` (one stratum
per vehicle and parameter), so the same seed gives the same vehicles on every machine.
"""

from __future__ import annotations

import dataclasses
import enum
import math
import tomllib
from collections.abc import Mapping
from pathlib import Path

import numpy as np
from scipy.stats import qmc

from harness.errors import BadInput, finite_number, parse_enum

__all__ = ["Population", "Range", "Scale", "load_ranges", "parse_vary"]


class Scale(enum.Enum):
    """How a range is sampled."""

    UNIFORM = "uniform"
    LOG = "log"


@dataclasses.dataclass(frozen=True)
class Range:
    """One varied parameter.

    Parameters
    ----------
    name : str
        A parameter of the base vehicle (``c1``, ``k3``, ...).
    low, high : float
        Bounds [the parameter's SI unit], ``low < high``; both > 0 for ``Scale.LOG``.
    scale : Scale
        Uniform in the value or in its logarithm.
    """

    name: str
    low: float
    high: float
    scale: Scale = Scale.UNIFORM

    def __post_init__(self) -> None:
        where = f"range {self.name}"
        if not self.name.isidentifier():
            raise BadInput(f"{where}: the name must be a parameter name")
        finite_number(f"{where}: low", self.low, "SI")
        finite_number(f"{where}: high", self.high, "SI")
        if not self.low < self.high:
            raise BadInput(f"{where}: low {self.low!r} must be below high {self.high!r}")
        if self.scale is Scale.LOG and self.low <= 0:
            raise BadInput(f"{where}: a log range needs low > 0, got {self.low!r}")

    def value(self, unit: np.ndarray) -> np.ndarray:
        """Map points of [0, 1) onto the range [SI]."""
        if self.scale is Scale.LOG:
            lo, hi = math.log(self.low), math.log(self.high)
            return np.exp(lo + unit * (hi - lo))
        return self.low + unit * (self.high - self.low)

    def to_json(self) -> dict:
        return {"name": self.name, "low": self.low, "high": self.high, "scale": self.scale.value}


def parse_vary(item: str) -> Range:
    """A range from ``NAME=LO:HI`` or ``NAME=LO:HI:log`` (``--vary``).

    Raises
    ------
    BadInput
        One line naming the malformed item.
    """
    name, sep, rest = item.partition("=")
    parts = rest.split(":")
    if not sep or not name.strip() or len(parts) not in (2, 3):
        raise BadInput(f"--vary {item}: expected NAME=LO:HI or NAME=LO:HI:log")
    bounds = []
    for text in parts[:2]:
        try:
            bounds.append(float(text))
        except ValueError:
            raise BadInput(f"--vary {item}: {text!r} is not a number") from None
    scale = Scale.UNIFORM if len(parts) == 2 else parse_enum(Scale, parts[2].strip().lower(),
                                                            f"--vary {item}: scale")
    try:
        return Range(name.strip(), bounds[0], bounds[1], scale)
    except BadInput as exc:
        raise BadInput(f"--vary {item}: {exc}") from None


def load_ranges(path: str | Path) -> tuple[Range, ...]:
    """Ranges from a TOML file: one table per parameter under ``[vary]``.

    ``[vary.c1]`` with ``low = 1e5``, ``high = 4e5`` and optionally ``scale = "log"``.
    """
    path = Path(path)
    try:
        data = tomllib.loads(path.read_text(encoding="utf-8"))
    except OSError as exc:
        raise BadInput(f"{path}: cannot read ({exc.strerror})") from None
    except tomllib.TOMLDecodeError as exc:
        raise BadInput(f"{path}: malformed TOML ({exc})") from None
    tables = data.get("vary")
    unknown = set(data) - {"vary"}
    if unknown or not isinstance(tables, dict) or not tables:
        raise BadInput(f"{path}: expected only [vary.NAME] tables"
                       + (f" (unknown keys: {' '.join(sorted(unknown))})" if unknown else ""))
    out = []
    for name, table in tables.items():
        where = f"{path}: vary.{name}"
        if not isinstance(table, dict) or set(table) - {"low", "high", "scale"} \
                or not {"low", "high"} <= set(table):
            raise BadInput(f"{where}: expected low, high and optionally scale")
        scale = parse_enum(Scale, str(table.get("scale", "uniform")).lower(), f"{where}: scale")
        try:
            out.append(Range(name, table["low"], table["high"], scale))
        except BadInput as exc:
            raise BadInput(f"{where}: {exc}") from None
    return tuple(out)


@dataclasses.dataclass(frozen=True)
class Population:
    """``size`` vehicles drawn from ``ranges`` by a Latin hypercube of ``seed``.

    Parameters
    ----------
    ranges : tuple of Range
        The varied parameters (names unique). None: the base vehicle alone (``size`` 1).
    size : int
        Number of vehicles, >= 1.
    seed : int
        Seed of the hypercube [-].
    """

    ranges: tuple[Range, ...]
    size: int
    seed: int

    def __post_init__(self) -> None:
        if isinstance(self.size, bool) or not isinstance(self.size, int) or self.size < 1:
            raise BadInput(f"--population {self.size!r}: must be a whole number >= 1")
        if isinstance(self.seed, bool) or not isinstance(self.seed, int) or self.seed < 0:
            raise BadInput(f"--seed {self.seed!r}: must be a whole number >= 0")
        names = [r.name for r in self.ranges]
        if len(set(names)) != len(names):
            raise BadInput(f"--vary: a parameter is given twice ({' '.join(names)})")
        if not self.ranges and self.size != 1:
            raise BadInput(f"--population {self.size}: nothing is varied (give --vary or "
                           "--ranges), so the population is the base vehicle alone")

    def check(self, parameters: Mapping[str, float]) -> None:
        """BadInput if a range names a parameter the base vehicle lacks."""
        for r in self.ranges:
            if r.name not in parameters:
                raise BadInput(f"--vary {r.name}: unknown parameter of the base vehicle "
                               f"(known: {' '.join(sorted(parameters))})")

    def vehicles(self) -> tuple[dict[str, float], ...]:
        """The overrides of each vehicle [SI], in population order."""
        if not self.ranges:
            return ({},)
        unit = qmc.LatinHypercube(d=len(self.ranges), rng=self.seed).random(self.size)
        columns = [r.value(unit[:, j]) for j, r in enumerate(self.ranges)]
        return tuple({r.name: float(col[i]) for r, col in zip(self.ranges, columns, strict=True)}
                     for i in range(self.size))

    def to_json(self) -> dict:
        return {"ranges": [r.to_json() for r in self.ranges], "size": self.size,
                "seed": self.seed}

    @classmethod
    def from_json(cls, data: Mapping) -> Population:
        """The inverse of ``to_json``."""
        ranges = tuple(Range(r["name"], r["low"], r["high"], Scale(r["scale"]))
                       for r in data["ranges"])
        return cls(ranges, data["size"], data["seed"])
