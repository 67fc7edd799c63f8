"""Road profiles z(s) with exact derivatives: bumps, a step, a pothole, a cleat.

A profile is a height ``z`` [m] as a function of the distance ``s`` [m] along the road, with
its slope ``dz/ds`` [-] and curvature ``d2z/ds2`` [1/m] in closed form, never by differences.
Each is a frozen dataclass with ``evaluate(s) -> ProfileSample``, its ``smoothness`` and its
``breakpoints`` (where a piece begins or ends), and ``to_json()``. Random roads are in
``harness.inputs.iso8608``; the fade-in window and the road under a moving vehicle in
``harness.inputs.road``.

Smoothed edges use the quintic smoothstep ``S(x) = 10 x^3 - 15 x^4 + 6 x^5`` on ``0 <= x <= 1``,
whose first and second derivatives vanish at both ends: z, z' and z'' are continuous.
"""

from __future__ import annotations

import abc
import dataclasses
import enum
import math
from typing import ClassVar

import numpy as np

from harness.errors import BadInput, finite_number, positive_number

__all__ = [
    "Cleat",
    "HalfSine",
    "OneMinusCosine",
    "Pothole",
    "Profile",
    "ProfileSample",
    "Smoothness",
    "Step",
    "ramp",
]


class Smoothness(enum.IntEnum):
    """How smooth a profile is along the road; it bounds the observable order of accuracy.

    ``C0``: z continuous, z' jumps (half-sine bump). ``C1``: z' continuous, z'' jumps (1-cos
    bump). ``C2``: z, z' and z'' continuous (smoothstep edges, faded random road).
    """

    C0 = 0
    C1 = 1
    C2 = 2


@dataclasses.dataclass(frozen=True)
class ProfileSample:
    """A road profile at a set of distances.

    Parameters
    ----------
    z : ndarray, shape like s
        Height [m].
    dz : ndarray, shape like s
        Slope dz/ds [-].
    ddz : ndarray, shape like s
        Curvature d2z/ds2 [1/m].
    """

    z: np.ndarray
    dz: np.ndarray
    ddz: np.ndarray


# -- shape functions on the unit interval --------------------------------------------------
def _smoothstep(x: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """S, S', S'' of the quintic smoothstep at ``x`` clipped to [0, 1] (0 and 1 outside)."""
    x = np.clip(x, 0.0, 1.0)
    y = 1.0 - x
    return x**3 * (10.0 - 15.0 * x + 6.0 * x * x), 30.0 * (x * y) ** 2, 60.0 * x * y * (y - x)


def ramp(s: np.ndarray, start: float, length: float, height: float) -> ProfileSample:
    """A C2 ramp from 0 to ``height`` [m] over ``start`` .. ``start + length`` [m]."""
    f, df, ddf = _smoothstep((s - start) / length)
    return ProfileSample(height * f, height / length * df, height / length**2 * ddf)


def _plateau(s: np.ndarray, start: float, length: float, edge: float,
             height: float) -> ProfileSample:
    """A smoothed rectangle: ramp up over ``edge``, hold, ramp down, ``length`` in all [m].

    ``height (S(x_up) + S(x_down) - 1)`` with ``x_up = (s - start) / edge`` and ``x_down``
    measured back from the end, so both ends are exactly flat (no rounding of start + length).
    """
    up, up1, up2 = _smoothstep((s - start) / edge)
    down, down1, down2 = _smoothstep((start + length - s) / edge)
    return ProfileSample(height * (up + down - 1.0), height / edge * (up1 - down1),
                         height / edge**2 * (up2 + down2))


# -- profiles -----------------------------------------------------------------------------
class Profile(abc.ABC):
    """A road height z(s) [m] over distance s [m] along the road, with exact derivatives."""

    #: Name of the kind of profile in JSON and descriptions.
    kind: ClassVar[str]
    #: The unit of each field, appended to its JSON key (``height`` -> ``height_m``).
    _units: ClassVar[dict[str, str]] = {}

    @abc.abstractmethod
    def evaluate(self, s) -> ProfileSample:
        """Height, slope and curvature at distances ``s`` [m] (scalar or array, any shape)."""

    @property
    @abc.abstractmethod
    def smoothness(self) -> Smoothness:
        """How many derivatives of z are continuous everywhere."""

    @property
    def breakpoints(self) -> tuple[float, ...]:
        """Distances [m] where a piece of the profile begins or ends (none if analytic)."""
        return ()

    @property
    def seed(self) -> int | None:
        """The random seed of the profile, or None if it is deterministic."""
        return None

    def with_seed(self, seed: int) -> Profile:
        """The same profile with another random seed.

        Raises
        ------
        BadInput
            If the profile has no randomness.
        """
        raise BadInput(f"{self.kind} profile: has no random road, a seed ({seed!r}) does not apply")

    def to_json(self) -> dict:
        """All parameters, JSON-ready, keys suffixed with their unit."""
        out: dict = {"kind": self.kind}
        for field in dataclasses.fields(self):
            value = getattr(self, field.name)
            if isinstance(value, Profile):
                value = value.to_json()
            elif isinstance(value, enum.Enum):
                value = value.value
            unit = self._units.get(field.name)
            out[f"{field.name}_{unit}" if unit else field.name] = value
        out["smoothness"] = self.smoothness.name
        return out

    def describe(self) -> str:
        """One line: the kind and its parameters."""
        items = ", ".join(f"{k}={v}" for k, v in self.to_json().items()
                          if k not in ("kind", "smoothness") and not isinstance(v, dict))
        return f"{self.kind} ({items})"


_BUMP_UNITS = {"height": "m", "length": "m", "start": "m"}
_EDGED_UNITS = {"height": "m", "depth": "m", "length": "m", "edge": "m", "start": "m"}


def _check_bump(name: str, height, length, start) -> None:
    finite_number(f"{name}.height", height, "m")
    positive_number(f"{name}.length", length, "m")
    finite_number(f"{name}.start", start, "m")


def _check_edges(name: str, length: float, edge) -> None:
    edge = positive_number(f"{name}.edge", edge, "m")
    if 2.0 * edge > length:
        raise BadInput(f"{name}.edge: two edges of {edge!r} m do not fit in length {length!r} m")


@dataclasses.dataclass(frozen=True)
class _Bump(Profile):
    """A bump of ``height`` [m] over ``length`` [m] from ``start`` [m]; zero elsewhere.

    Parameters
    ----------
    height : float
        Peak height [m] (negative for a dip).
    length : float
        Length along the road [m], > 0.
    start : float
        Distance where it begins [m].
    """

    height: float
    length: float
    start: float = 0.0

    _units: ClassVar[dict[str, str]] = _BUMP_UNITS

    def __post_init__(self) -> None:
        _check_bump(self.kind, self.height, self.length, self.start)

    @property
    def breakpoints(self) -> tuple[float, ...]:
        return (self.start, self.start + self.length)


@dataclasses.dataclass(frozen=True)
class HalfSine(_Bump):
    """A half-sine bump ``z = height sin(pi (s - start) / length)`` on its length, else 0.

    Its slope jumps at both ends (``Smoothness.C0``), which lowers the observed order of
    fixed-step integrators; use ``OneMinusCosine`` for convergence studies.

    Parameters: as every bump (``height``, ``length``, ``start``).
    """

    kind: ClassVar[str] = "half-sine"

    @property
    def smoothness(self) -> Smoothness:
        return Smoothness.C0

    def evaluate(self, s) -> ProfileSample:
        s = np.asarray(s, dtype=float)
        k = math.pi / self.length
        phase = k * (s - self.start)
        on = (phase > 0.0) & (phase < math.pi)
        sin = np.where(on, np.sin(phase), 0.0)
        cos = np.where(on, np.cos(phase), 0.0)
        ddz = np.where(on, -self.height * k * k * sin, 0.0)  # no -0.0 off the bump
        return ProfileSample(self.height * sin, self.height * k * cos, ddz)


@dataclasses.dataclass(frozen=True)
class OneMinusCosine(_Bump):
    """A 1-cos bump ``z = height/2 (1 - cos(2 pi (s - start) / length))`` on its length, else 0.

    z and z' are continuous, z'' jumps at both ends (``Smoothness.C1``).

    Parameters: as every bump (``height``, ``length``, ``start``).
    """

    kind: ClassVar[str] = "one-minus-cosine"

    @property
    def smoothness(self) -> Smoothness:
        return Smoothness.C1

    def evaluate(self, s) -> ProfileSample:
        s = np.asarray(s, dtype=float)
        k = 2.0 * math.pi / self.length
        phase = k * (s - self.start)
        on = (phase > 0.0) & (phase < 2.0 * math.pi)
        sin = np.where(on, np.sin(phase), 0.0)
        cos = np.where(on, np.cos(phase), 1.0)
        half = 0.5 * self.height
        return ProfileSample(half * (1.0 - cos), half * k * sin,
                             np.where(on, half * k * k * cos, 0.0))


@dataclasses.dataclass(frozen=True)
class Step(Profile):
    """A step of ``height`` with a smoothstep edge of length ``edge``; it stays up after.

    Parameters
    ----------
    height : float
        Height after the step [m] (negative for a step down).
    edge : float
        Length of the smoothed edge [m], > 0.
    start : float
        Distance where the edge begins [m].
    """

    height: float
    edge: float
    start: float = 0.0

    kind: ClassVar[str] = "step"
    _units: ClassVar[dict[str, str]] = _EDGED_UNITS

    def __post_init__(self) -> None:
        _check_bump(self.kind, self.height, self.edge, self.start)

    @property
    def smoothness(self) -> Smoothness:
        return Smoothness.C2

    @property
    def breakpoints(self) -> tuple[float, ...]:
        return (self.start, self.start + self.edge)

    def evaluate(self, s) -> ProfileSample:
        return ramp(np.asarray(s, dtype=float), self.start, self.edge, self.height)


class _Plateau(Profile):
    """A smoothed rectangle of ``level`` [m]: ``length`` [m] in all, edges ``edge`` [m] long.

    Its size (a depth or a height, > 0) is the field named by ``_size``, with the sign it has as
    a level; the ends are exactly flat, z, z' and z'' continuous (``Smoothness.C2``).
    """

    _units: ClassVar[dict[str, str]] = _EDGED_UNITS
    #: The field holding the size [m], and its sign as a level.
    _size: ClassVar[tuple[str, float]]

    @property
    def level(self) -> float:
        """The height of the plateau [m] (negative for a dip)."""
        name, sign = self._size
        return sign * getattr(self, name)

    def __post_init__(self) -> None:
        name, _ = self._size
        positive_number(f"{self.kind}.{name}", getattr(self, name), "m")
        _check_bump(self.kind, self.level, self.length, self.start)
        _check_edges(self.kind, self.length, self.edge)

    @property
    def smoothness(self) -> Smoothness:
        return Smoothness.C2

    @property
    def breakpoints(self) -> tuple[float, ...]:
        a, b = self.start, self.start + self.length
        return (a, a + self.edge, b - self.edge, b)

    def evaluate(self, s) -> ProfileSample:
        s = np.asarray(s, dtype=float)
        return _plateau(s, self.start, self.length, self.edge, self.level)


@dataclasses.dataclass(frozen=True)
class Pothole(_Plateau):
    """A pothole: a smoothed rectangular dip of ``depth``, edges smoothstep ramps.

    Parameters
    ----------
    depth : float
        Depth [m], > 0 (the road goes down to ``-depth``).
    length : float
        Total length including both edges [m], >= 2 edge.
    edge : float
        Length of each smoothed edge [m], > 0.
    start : float
        Distance where the first edge begins [m].
    """

    depth: float
    length: float
    edge: float
    start: float = 0.0

    kind: ClassVar[str] = "pothole"
    _size: ClassVar[tuple[str, float]] = ("depth", -1.0)


@dataclasses.dataclass(frozen=True)
class Cleat(_Plateau):
    """A cleat: a single short raised obstacle, a smoothed rectangle of ``height``.

    Parameters
    ----------
    height : float
        Height [m], > 0.
    length : float
        Total length including both edges [m], >= 2 edge.
    edge : float
        Length of each smoothed edge [m], > 0 (a crude stand-in for the tyre's enveloping).
    start : float
        Distance where the first edge begins [m].
    """

    height: float
    length: float
    edge: float
    start: float = 0.0

    kind: ClassVar[str] = "cleat"
    _size: ClassVar[tuple[str, float]] = ("height", 1.0)
