"""Stationary random roads after ISO 8608: a sum of cosines with seeded random phases."""

from __future__ import annotations

import dataclasses
import enum
import math
from functools import cached_property
from typing import ClassVar

import numpy as np

from harness.errors import BadInput, positive_number
from harness.inputs.profiles import Profile, ProfileSample, Smoothness

__all__ = ["GRID_DEVIATION", "N0", "WAVINESS", "IsoClass", "IsoRandomRoad", "Spacing",
           "SpectralLines", "check_seed"]

#: ISO 8608 reference spatial frequency n0 [cycles/m].
N0 = 0.1
#: ISO 8608 waviness w of the fitted displacement PSD Gd(n) = Gd(n0) (n/n0)^-w [-].
WAVINESS = 2.0
#: Largest number of (point, line) pairs evaluated at once by ``IsoRandomRoad``: bounds the
#: memory of one block of float64 phases to this many entries.
_BLOCK = 1 << 20
#: Largest distance [m] of a point from the ideal grid ``s0 + j ds`` for the road to be
#: evaluated on that grid by the angle-addition theorem (``_on_grid``). At the top line
#: (5 cycles/m, k = 31.4 rad/m) it shifts the phase by at most 3.1e-10 rad, so the height by
#: 3.1e-10 of its amplitude: four decades below the tightest time-response tolerance (1e-6).
#: The distances of a time grid at constant speed, ``offset + v k dt``, deviate from it by
#: rounding only (about 1e-13 m over a 400 m road).
GRID_DEVIATION = 1e-11
#: Points per block of ``_on_grid``: R in ``j = p R + r`` (the cosines it costs are (P + R) N).
_GRID_ROWS = 256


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


def check_seed(where: str, seed) -> int:
    """``seed`` as an int >= 0 for ``numpy.random.default_rng``, or BadInput naming ``where``."""
    if isinstance(seed, bool) or not isinstance(seed, int | np.integer) or seed < 0:
        raise BadInput(f"{where}: seed must be an integer >= 0, got {seed!r}")
    return int(seed)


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
        check_seed(f"{self.kind}.seed", self.seed)
        lo = positive_number(f"{self.kind}.n_min", self.n_min, "cycles/m")
        hi = positive_number(f"{self.kind}.n_max", self.n_max, "cycles/m")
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
        return dataclasses.replace(self, seed=check_seed(f"{self.kind}.seed", seed))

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
        """The road at distances ``s`` [m]; each column of a 2-D ``s`` is evaluated alone, and
        an evenly spaced run of distances (a time grid at constant speed) by ``_on_grid``."""
        s = np.asarray(s, dtype=float)
        if s.ndim == 2:
            columns = [self.evaluate(s[:, j]) for j in range(s.shape[1])]
            return ProfileSample(*(np.stack([getattr(c, f) for c in columns], axis=1)
                                   for f in ("z", "dz", "ddz")))
        flat = s.reshape(-1)
        step = _even_step(flat)
        out = _on_grid(self.lines, flat[0], step, flat.size) if step is not None \
            else _anywhere(self.lines, flat)
        return ProfileSample(*(a.reshape(s.shape) for a in out))

    def to_json(self) -> dict:
        out = super().to_json()
        out["iso_class"] = self.iso_class.name
        out.update(gd_n0_m3=self.iso_class.gd_n0, n0_cycles_per_m=N0, waviness=WAVINESS)
        return out


def _even_step(s: np.ndarray) -> float | None:
    """The spacing of ``s`` [m] when it is ``s[0] + j ds`` within ``GRID_DEVIATION``, else None."""
    if s.size < 2 * _GRID_ROWS:
        return None
    step = (s[-1] - s[0]) / (s.size - 1)
    ideal = s[0] + np.arange(s.size) * step
    return float(step) if np.abs(s - ideal).max() <= GRID_DEVIATION else None


def _anywhere(lines: SpectralLines, s: np.ndarray) -> tuple[np.ndarray, ...]:
    """z, z', z'' at arbitrary distances: one cosine and sine per line and distance."""
    k = 2.0 * math.pi * lines.n
    a, ak, akk = lines.amplitude, lines.amplitude * k, lines.amplitude * k * k
    z, dz, ddz = (np.empty_like(s) for _ in range(3))
    rows = max(1, _BLOCK // lines.n.size)
    for i in range(0, s.size, rows):
        phase = np.multiply.outer(s[i:i + rows], k)
        phase += lines.phase
        cos, sin = np.cos(phase), np.sin(phase)
        z[i:i + rows] = cos @ a
        dz[i:i + rows] = -(sin @ ak)
        ddz[i:i + rows] = -(cos @ akk)
    return z, dz, ddz


def _on_grid(lines: SpectralLines, s0: float, step: float, count: int
             ) -> tuple[np.ndarray, ...]:
    """z, z', z'' at ``s0 + j step`` for ``j < count``, by the angle-addition theorem.

    With ``j = p R + r`` the phase is ``A_p + B_r``, ``A_p = k (s0 + p R step) + phi`` and
    ``B_r = k r step``: ``cos(A + B) = cos A cos B - sin A sin B`` turns the ``count x N``
    cosines into ``(P + R) x N`` of them and six matrix products.
    """
    k = 2.0 * math.pi * lines.n
    rows = _GRID_ROWS
    blocks = -(-count // rows)
    outer = np.multiply.outer(s0 + np.arange(blocks) * (rows * step), k) + lines.phase
    inner = np.multiply.outer(np.arange(rows) * step, k)
    cos_a, sin_a, cos_b, sin_b = np.cos(outer), np.sin(outer), np.cos(inner), np.sin(inner)
    a, ak, akk = lines.amplitude, lines.amplitude * k, lines.amplitude * k * k
    z = (cos_a * a) @ cos_b.T - (sin_a * a) @ sin_b.T  # sum a cos(A + B)
    dz = -((sin_a * ak) @ cos_b.T + (cos_a * ak) @ sin_b.T)  # -sum a k sin(A + B)
    ddz = -((cos_a * akk) @ cos_b.T - (sin_a * akk) @ sin_b.T)
    return tuple(x.reshape(-1)[:count] for x in (z, dz, ddz))
