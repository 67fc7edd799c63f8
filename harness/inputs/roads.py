"""Road profiles z(s) with exact derivatives, and the road input they give a moving vehicle.

A profile is a height ``z`` [m] as a function of the distance ``s`` [m] along the road, with
its slope ``dz/ds`` [-] and curvature ``d2z/ds2`` [1/m] in closed form, never by differences.
A vehicle driving at speed ``v`` [m/s] with its front wheel at ``s = v t`` puts the wheel at
longitudinal position ``x_k`` (positive rearwards) on ``s_k = v t - (x_k - x_lead)``, so every
wheel sees the same road delayed by ``(x_k - x_lead) / v``; ``excitation`` builds that input.

Profiles
--------
``HalfSine``, ``OneMinusCosine``, ``Step``, ``Pothole``, ``Cleat``, ``IsoRandomRoad`` (ISO 8608
classes A-H as a sum of cosines with seeded random phases) and ``FadeIn`` (a smooth window that
lets any profile start from a flat road). Each is a frozen dataclass with
``evaluate(s) -> ProfileSample``, its ``smoothness`` and its ``breakpoints`` (where a piece
begins or ends), and ``to_json()``.

Smoothed edges use the quintic smoothstep ``S(x) = 10 x^3 - 15 x^4 + 6 x^5`` on ``0 <= x <= 1``,
whose first and second derivatives vanish at both ends: z, z' and z'' are continuous.
"""

from __future__ import annotations

import abc
import dataclasses
import enum
import math
from functools import cached_property
from typing import ClassVar

import numpy as np

from harness.errors import BadInput
from harness.inputs.excitation import Excitation, InputSample
from harness.model.description import Model

__all__ = [
    "N0",
    "WAVINESS",
    "Cleat",
    "FadeIn",
    "HalfSine",
    "IsoClass",
    "IsoRandomRoad",
    "OneMinusCosine",
    "Pothole",
    "Profile",
    "ProfileSample",
    "Smoothness",
    "Spacing",
    "SpectralLines",
    "Step",
    "excitation",
]

#: ISO 8608 reference spatial frequency n0 [cycles/m].
N0 = 0.1
#: ISO 8608 waviness w of the fitted displacement PSD Gd(n) = Gd(n0) (n/n0)^-w [-].
WAVINESS = 2.0
#: Largest number of (point, line) pairs evaluated at once by ``IsoRandomRoad`` (8 MB a block).
_BLOCK = 1 << 20


class Smoothness(enum.IntEnum):
    """How smooth a profile is along the road; it bounds the observable order of accuracy.

    ``C0``: z continuous, z' jumps (half-sine bump). ``C1``: z' continuous, z'' jumps (1-cos
    bump). ``C2``: z, z' and z'' continuous (smoothstep edges, faded random road).
    """

    C0 = 0
    C1 = 1
    C2 = 2


class Spacing(enum.Enum):
    """How the spatial frequencies of a random road are spaced over its band."""

    LOG = "log"
    LINEAR = "linear"


class IsoClass(enum.Enum):
    """ISO 8608 road class; the value is Gd(n0), the class's geometric mean [m^3].

    The class limits are a factor 2 below and above (``lower``, ``upper``); some public
    generators wrongly use the upper limit as the class value.
    """

    A = 16e-6
    B = 64e-6
    C = 256e-6
    D = 1024e-6
    E = 4096e-6
    F = 16384e-6
    G = 65536e-6
    H = 262144e-6

    @property
    def gd_n0(self) -> float:
        """Gd(n0) [m^3], the geometric mean of the class."""
        return self.value

    @property
    def lower(self) -> float:
        """Lower class limit of Gd(n0) [m^3]."""
        return self.value / 2.0

    @property
    def upper(self) -> float:
        """Upper class limit of Gd(n0) [m^3]."""
        return self.value * 2.0

    @classmethod
    def from_name(cls, name: str) -> IsoClass:
        """The class named ``name`` (``"A"`` .. ``"H"``, any case).

        Raises
        ------
        BadInput
            For any other name.
        """
        key = name.strip().upper() if isinstance(name, str) else None
        if key not in cls.__members__:
            known = " ".join(cls.__members__)
            raise BadInput(f"ISO 8608 class {name!r}: unknown (known: {known})")
        return cls[key]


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


# -- validation ---------------------------------------------------------------------------
def _number(where: str, value, unit: str) -> float:
    if isinstance(value, bool) or not isinstance(value, int | float | np.floating | np.integer):
        raise BadInput(f"{where}: expected a number [{unit}], got {value!r}")
    value = float(value)
    if not math.isfinite(value):
        raise BadInput(f"{where}: must be finite [{unit}], got {value!r}")
    return value


def _positive(where: str, value, unit: str) -> float:
    value = _number(where, value, unit)
    if value <= 0.0:
        raise BadInput(f"{where}: must be > 0 [{unit}], got {value!r}")
    return value


def _seed(where: str, seed) -> int:
    if isinstance(seed, bool) or not isinstance(seed, int | np.integer) or seed < 0:
        raise BadInput(f"{where}: seed must be an integer >= 0, got {seed!r}")
    return int(seed)


# -- shape functions on the unit interval --------------------------------------------------
def _smoothstep(x: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """S, S', S'' of the quintic smoothstep at ``x`` clipped to [0, 1] (0 and 1 outside)."""
    x = np.clip(x, 0.0, 1.0)
    y = 1.0 - x
    return x**3 * (10.0 - 15.0 * x + 6.0 * x * x), 30.0 * (x * y) ** 2, 60.0 * x * y * (y - x)


def _ramp(s: np.ndarray, start: float, length: float, height: float) -> ProfileSample:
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
                value = value.name if isinstance(value, IsoClass) else value.value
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
    _number(f"{name}.height", height, "m")
    _positive(f"{name}.length", length, "m")
    _number(f"{name}.start", start, "m")


def _check_edges(name: str, length: float, edge) -> None:
    edge = _positive(f"{name}.edge", edge, "m")
    if 2.0 * edge > length:
        raise BadInput(f"{name}.edge: two edges of {edge!r} m do not fit in length {length!r} m")


@dataclasses.dataclass(frozen=True)
class _Bump(Profile):
    """A bump of ``height`` [m] over ``length`` [m] from ``start`` [m]; zero elsewhere."""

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

    Parameters
    ----------
    height : float
        Peak height [m] (negative for a dip).
    length : float
        Length along the road [m], > 0.
    start : float
        Distance where it begins [m].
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

    Parameters
    ----------
    height : float
        Peak height [m] (negative for a dip).
    length : float
        Length along the road [m], > 0.
    start : float
        Distance where it begins [m].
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
        return _ramp(np.asarray(s, dtype=float), self.start, self.edge, self.height)


@dataclasses.dataclass(frozen=True)
class Pothole(Profile):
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
    _units: ClassVar[dict[str, str]] = _EDGED_UNITS

    def __post_init__(self) -> None:
        _positive(f"{self.kind}.depth", self.depth, "m")
        _check_bump(self.kind, -self.depth, self.length, self.start)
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
        return _plateau(s, self.start, self.length, self.edge, -self.depth)


@dataclasses.dataclass(frozen=True)
class Cleat(Profile):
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
    _units: ClassVar[dict[str, str]] = _EDGED_UNITS

    def __post_init__(self) -> None:
        _positive(f"{self.kind}.height", self.height, "m")
        _check_bump(self.kind, self.height, self.length, self.start)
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
        return _plateau(s, self.start, self.length, self.edge, self.height)


@dataclasses.dataclass(frozen=True)
class SpectralLines:
    """The cosines of a synthesised random road ``z = sum a_i cos(2 pi n_i s + phi_i)``.

    Parameters
    ----------
    n : ndarray, shape (N,)
        Spatial frequencies [cycles/m].
    dn : ndarray, shape (N,)
        Width of the frequency bin each line stands for [cycles/m].
    amplitude : ndarray, shape (N,)
        Amplitudes ``sqrt(2 Gd(n_i) dn_i)`` [m].
    phase : ndarray, shape (N,)
        Random phases [rad], uniform on [0, 2 pi).
    """

    n: np.ndarray
    dn: np.ndarray
    amplitude: np.ndarray
    phase: np.ndarray


@dataclasses.dataclass(frozen=True)
class IsoRandomRoad(Profile):
    """A stationary random road after ISO 8608, a sum of cosines with seeded random phases.

    The displacement PSD is ``Gd(n) = Gd(n0) (n/n0)^-2`` with ``n0 = 0.1`` cycles/m and the
    class's geometric-mean ``Gd(n0)``. The band ``n_min .. n_max`` is cut into ``n_lines``
    bins (log or evenly spaced); each bin ``[a, b]`` becomes one cosine at its geometric centre
    ``n = sqrt(a b)`` with amplitude ``sqrt(2 Gd(n) (b - a))``. For w = 2 that is exactly the
    PSD's integral over the bin, so the road's variance is exactly ``int Gd dn`` over the band.

    Default band 0.01 to 5 cycles/m (wavelengths 100 m to 0.2 m): ISO 8608 says on-road
    vehicles need nothing below 0.01 cycles/m; above 5 cycles/m a real tyre's contact patch
    (about 0.2 m long) envelopes the road, which a point contact does not, and at 20 m/s the
    top line (100 Hz) still has 10 steps of 1 ms per period. 256 log-spaced lines give about
    28 lines per octave.

    Parameters
    ----------
    iso_class : IsoClass or str
        Road class A..H (a name is converted; unknown names raise ``BadInput``).
    seed : int
        Seed of ``numpy.random.default_rng`` for the phases, >= 0.
    n_min, n_max : float
        Band of spatial frequencies [cycles/m], 0 < n_min < n_max.
    n_lines : int
        Number of cosines, >= 1.
    spacing : Spacing
        How the bins are spaced over the band.
    """

    iso_class: IsoClass
    seed: int = 8608
    n_min: float = 0.01
    n_max: float = 5.0
    n_lines: int = 256
    spacing: Spacing = Spacing.LOG

    kind: ClassVar[str] = "iso-8608"
    _units: ClassVar[dict[str, str]] = {"n_min": "cycles_per_m", "n_max": "cycles_per_m"}

    def __post_init__(self) -> None:
        if not isinstance(self.iso_class, IsoClass):
            object.__setattr__(self, "iso_class", IsoClass.from_name(self.iso_class))
        _seed(f"{self.kind}.seed", self.seed)
        lo = _positive(f"{self.kind}.n_min", self.n_min, "cycles/m")
        hi = _positive(f"{self.kind}.n_max", self.n_max, "cycles/m")
        if hi <= lo:
            raise BadInput(f"{self.kind}.n_max: must exceed n_min={lo!r} cycles/m, got {hi!r}")
        if isinstance(self.n_lines, bool) or not isinstance(self.n_lines, int) or self.n_lines < 1:
            raise BadInput(f"{self.kind}.n_lines: must be an integer >= 1, got {self.n_lines!r}")
        if not isinstance(self.spacing, Spacing):
            raise BadInput(f"{self.kind}.spacing: must be a Spacing, got {self.spacing!r}")

    @property
    def smoothness(self) -> Smoothness:
        return Smoothness.C2

    def with_seed(self, seed: int) -> IsoRandomRoad:
        return dataclasses.replace(self, seed=_seed(f"{self.kind}.seed", seed))

    def gd(self, n) -> np.ndarray:
        """The target displacement PSD Gd(n) [m^3] at spatial frequencies ``n`` [cycles/m]."""
        return self.iso_class.gd_n0 * (np.asarray(n, dtype=float) / N0) ** -WAVINESS

    @property
    def variance(self) -> float:
        """The road's variance [m^2]: the sum of the lines' powers, = int Gd dn over the band."""
        return float(0.5 * np.sum(self.lines.amplitude**2))

    @cached_property
    def lines(self) -> SpectralLines:
        """The cosines: frequencies, bin widths, amplitudes and phases (drawn from the seed)."""
        if self.spacing is Spacing.LOG:
            edges = np.geomspace(self.n_min, self.n_max, self.n_lines + 1)
        else:
            edges = np.linspace(self.n_min, self.n_max, self.n_lines + 1)
        n = np.sqrt(edges[:-1] * edges[1:])
        dn = np.diff(edges)
        phase = np.random.default_rng(self.seed).uniform(0.0, 2.0 * math.pi, self.n_lines)
        return SpectralLines(n, dn, np.sqrt(2.0 * self.gd(n) * dn), phase)

    def evaluate(self, s) -> ProfileSample:
        s = np.asarray(s, dtype=float)
        flat = s.reshape(-1)
        lines = self.lines
        k = 2.0 * math.pi * lines.n
        a, ak, akk = lines.amplitude, lines.amplitude * k, lines.amplitude * k * k
        z, dz, ddz = (np.empty_like(flat) for _ in range(3))
        rows = max(1, _BLOCK // self.n_lines)
        for i in range(0, flat.size, rows):
            phase = np.multiply.outer(flat[i:i + rows], k)
            phase += lines.phase
            cos, sin = np.cos(phase), np.sin(phase)
            z[i:i + rows] = cos @ a
            dz[i:i + rows] = -(sin @ ak)
            ddz[i:i + rows] = -(cos @ akk)
        return ProfileSample(z.reshape(s.shape), dz.reshape(s.shape), ddz.reshape(s.shape))

    def to_json(self) -> dict:
        out = super().to_json()
        out.update(gd_n0_m3=self.iso_class.gd_n0, n0_cycles_per_m=N0, waviness=WAVINESS)
        return out


@dataclasses.dataclass(frozen=True)
class FadeIn(Profile):
    """Any profile faded in by a smoothstep window: 0 before ``start``, all of it after.

    ``z = w(s) z0(s)`` with ``w`` the quintic smoothstep over ``start .. start + length``; the
    derivatives follow by the product rule, exactly. A random road so faded starts flat, with
    zero slope and curvature, so the vehicle starts from rest without a jump.

    Parameters
    ----------
    profile : Profile
        The profile faded in.
    start : float
        Distance where the window begins to open [m].
    length : float
        Length over which it opens [m], > 0.
    """

    profile: Profile
    start: float = 0.0
    length: float = 5.0

    kind: ClassVar[str] = "fade-in"
    _units: ClassVar[dict[str, str]] = {"start": "m", "length": "m"}

    def __post_init__(self) -> None:
        if not isinstance(self.profile, Profile):
            raise BadInput(f"{self.kind}.profile: must be a Profile, got {self.profile!r}")
        _number(f"{self.kind}.start", self.start, "m")
        _positive(f"{self.kind}.length", self.length, "m")

    @property
    def smoothness(self) -> Smoothness:
        return min(self.profile.smoothness, Smoothness.C2)

    @property
    def breakpoints(self) -> tuple[float, ...]:
        inner = (b for b in self.profile.breakpoints if b > self.start)
        return (self.start, self.start + self.length, *inner)

    @property
    def seed(self) -> int | None:
        return self.profile.seed

    def with_seed(self, seed: int) -> FadeIn:
        return dataclasses.replace(self, profile=self.profile.with_seed(seed))

    def describe(self) -> str:
        end = self.start + self.length
        return f"{self.profile.describe()} faded in over {self.start:g} .. {end:g} m"

    def evaluate(self, s) -> ProfileSample:
        s = np.asarray(s, dtype=float)
        w = _ramp(s, self.start, self.length, 1.0)
        on = s > self.start
        z, dz, ddz = (np.zeros(s.shape) for _ in range(3))
        inner = self.profile.evaluate(s[on])
        won, dwon, ddwon = w.z[on], w.dz[on], w.ddz[on]
        z[on] = won * inner.z
        dz[on] = dwon * inner.z + won * inner.dz
        ddz[on] = ddwon * inner.z + 2.0 * dwon * inner.dz + won * inner.ddz
        return ProfileSample(z, dz, ddz)


# -- the road under a moving vehicle --------------------------------------------------------
def _speed(speed) -> float:
    return _positive("speed", speed, "m/s")


def excitation(profile: Profile, model: Model, speed: float, *,
               start_offset: float = 0.0) -> Excitation:
    """The road input of every wheel of ``model`` driving over ``profile`` at ``speed``.

    The leading wheel (smallest ``x``) is at ``s = start_offset + v t``; wheel ``k`` at ``x_k``
    is at ``s_k = start_offset + v t - (x_k - x_lead)``, so it sees the same road delayed by
    ``(x_k - x_lead) / v``: ``u_k = z(s_k)``, ``u_k' = v z'(s_k)``, ``u_k'' = v^2 z''(s_k)``.

    Parameters
    ----------
    profile : Profile
        The road.
    model : Model
        The vehicle; its inputs' ``x`` expressions [m] (positive rearwards) place the wheels.
    speed : float
        Forward speed v [m/s], finite and > 0.
    start_offset : float
        Distance along the road of the leading wheel at t = 0 [m].

    Returns
    -------
    Excitation
        Inputs in the model's order; arrays of shape (nt, m).

    Raises
    ------
    BadInput
        For a speed that is not finite and positive, a non-finite offset, or a model without
        road inputs.
    """
    v = _speed(speed)
    offset = _number("start_offset", start_offset, "m")
    if not isinstance(profile, Profile):
        raise BadInput(f"profile: must be a road Profile, got {profile!r}")
    if not model.inputs:
        raise BadInput(f"model {model.name}: has no road input to excite")
    x = np.array([float(model.evaluate(i.x, model.values)) for i in model.inputs])
    lag = x - x.min()

    def function(t: np.ndarray) -> InputSample:
        p = profile.evaluate(offset + v * t[:, None] - lag[None, :])
        return InputSample(p.z, v * p.dz, v * v * p.ddz)

    return Excitation(model.input_names, function, f"{profile.describe()} at {v:g} m/s")
