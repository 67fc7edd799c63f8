"""Ride comfort as ISO 2631-1 reads it: the frequency weightings Wk of vertical acceleration
and We of rotational acceleration, the weighted RMS a_w, the vibration dose value, the crest
factor and the comfort bands.

Wk is built from the standard's filter definition (ISO 2631-1:1997, Annex A): a band limit
(a second-order high-pass at f1 and low-pass at f2, both Butterworth), an
acceleration-velocity transition (f3, f4, Q4) and an upward step (f5, Q5, f6, Q6), with
``p = j 2 pi f``::

    H_h = 1 / (1 + sqrt2 w1 / p + (w1 / p)^2)        H_l = 1 / (1 + sqrt2 p / w2 + (p / w2)^2)
    H_t = (1 + p / w3) / (1 + p / (Q4 w4) + (p / w4)^2)
    H_s = (1 + p / (Q5 w5) + (p / w5)^2) / (1 + p / (Q6 w6) + (p / w6)^2) (w5 / w6)^2

The same filter weights an exact spectrum (``gain``) and a time signal (``weighted``: the
analogue filter, simulated exactly for a piecewise-linear input by ``scipy.signal.lsim``).

We (rotational: roll, pitch, yaw on the seat, in rad/s^2) has the band limits of Wk, an
acceleration-velocity transition at f3 = f4 = 1 Hz with Q4 = 0.63, and no upward step: ISO
8041's parameters as the Larson Davis HVM200 Reference Manual prints them (Table 3.1, "source:
ISO 8041"). Its one-third-octave table (ISO 2631-1 Table 3) was not found in a citable source;
the test holds it to its value at ISO 8041's reference frequency (100 rad/s: 0.06287) as
ZETLAB's page on its weighting filters prints it.
"""

from __future__ import annotations

import dataclasses
import enum
import math

import numpy as np
import scipy.signal

from harness.analysis.spectra import BAND_CYCLES_PER_M, MeanSquare, iso_input_psd, mean_square
from harness.equations.matrices import Matrices
from harness.errors import BadInput
from harness.inputs.iso8608 import IsoClass
from harness.model.description import Model

__all__ = ["COMFORT_BANDS", "Weighting", "comfort", "crest_factor", "gain", "vdv", "weighted",
           "ride_aw", "weighted_mean_square"]


@dataclasses.dataclass(frozen=True)
class _Filter:
    """ISO 2631-1 Annex A filter parameters [Hz, -]; f5 None: no upward step."""

    f1: float
    f2: float
    f3: float
    f4: float
    q4: float
    f5: float | None = None
    q5: float | None = None
    f6: float | None = None
    q6: float | None = None


class Weighting(enum.Enum):
    """A frequency weighting of ISO 2631-1."""

    #: Vertical (z) acceleration, seated, standing or recumbent: health, comfort, perception.
    WK = _Filter(0.4, 100.0, 12.5, 12.5, 0.63, 2.37, 0.91, 3.35, 0.91)
    #: Rotational acceleration (roll, pitch, yaw) of a seated person [rad/s^2]: comfort.
    WE = _Filter(0.4, 100.0, 1.0, 1.0, 0.63)


def _polynomials(w: Weighting) -> tuple[np.ndarray, np.ndarray]:
    """Numerator and denominator of W(p), highest power first (``numpy.polymul`` order)."""
    c = w.value
    w1, w2, w3, w4 = (2 * math.pi * f for f in (c.f1, c.f2, c.f3, c.f4))
    # H_h = p^2 / (p^2 + sqrt2 w1 p + w1^2);  H_l = w2^2 / (p^2 + sqrt2 w2 p + w2^2)
    num = np.polymul([1.0, 0.0, 0.0], [w2**2])
    den = np.polymul([1.0, math.sqrt(2) * w1, w1**2], [1.0, math.sqrt(2) * w2, w2**2])
    # H_t = (w4^2 / w3) (p + w3) / (p^2 + (w4 / Q4) p + w4^2)
    num = np.polymul(num, [w4**2 / w3, w4**2])
    den = np.polymul(den, [1.0, w4 / c.q4, w4**2])
    if c.f5 is not None:
        w5, w6 = 2 * math.pi * c.f5, 2 * math.pi * c.f6
        # H_s = (p^2 + (w5 / Q5) p + w5^2) / (p^2 + (w6 / Q6) p + w6^2)
        num = np.polymul(num, [1.0, w5 / c.q5, w5**2])
        den = np.polymul(den, [1.0, w6 / c.q6, w6**2])
    return num, den


def gain(w: Weighting, frequency_hz) -> np.ndarray:
    """W(j 2 pi f) at ``frequency_hz`` [Hz] (complex, 1 at the pass band)."""
    num, den = _polynomials(w)
    p = 2j * math.pi * np.asarray(frequency_hz, dtype=float)
    return np.polyval(num, p) / np.polyval(den, p)


def weighted_mean_square(model: Model, matrices: Matrices, output: str, psd, *, speed: float,
                         band_hz: tuple[float, float],
                         weighting: Weighting = Weighting.WK) -> MeanSquare:
    """a_w^2 of an acceleration ``output`` [m/s^2] from its exact spectrum: the integral of
    ``|W|^2 |H_sum|^2 psd`` (``harness.analysis.spectra.mean_square``) [(m/s^2)^2]."""
    return mean_square(model, matrices, output,
                       lambda f: float(abs(gain(weighting, f)) ** 2) * psd(f), speed=speed,
                       band_hz=band_hz)


def ride_aw(model: Model, matrices: Matrices, output: str, road: IsoClass, *,
            speed: float, weighting: Weighting = Weighting.WK) -> MeanSquare:
    """``weighted_mean_square`` on an ISO 8608 road over the road model's band."""
    lo, hi = BAND_CYCLES_PER_M
    return weighted_mean_square(model, matrices, output,
                                lambda f: iso_input_psd(road, speed, f), speed=speed,
                                band_hz=(lo * speed, hi * speed), weighting=weighting)


def weighted(w: Weighting, t: np.ndarray, a: np.ndarray) -> np.ndarray:
    """The weighted acceleration of the signal ``a`` [m/s^2] sampled at ``t`` [s], from rest."""
    t, a = np.asarray(t, dtype=float), np.asarray(a, dtype=float)
    if t.ndim != 1 or a.shape != t.shape or len(t) < 2 or not np.all(np.isfinite(a)):
        raise BadInput("weighted: needs finite samples a(t) on one time grid")
    step = np.diff(t)
    if not (step[0] > 0 and np.allclose(step, step[0], rtol=1e-9, atol=0.0)):
        raise BadInput("weighted: the time grid must be evenly spaced and increasing")
    num, den = _polynomials(w)
    return scipy.signal.lsim((num, den), a, t)[1]


def vdv(t: np.ndarray, aw: np.ndarray) -> float:
    """Vibration dose value ``(integral aw^4 dt)^(1/4)`` [m/s^1.75], trapezoidal."""
    return float(np.trapezoid(np.asarray(aw) ** 4, t) ** 0.25)


def crest_factor(aw: np.ndarray) -> float:
    """Peak over RMS of a weighted signal [-] (ISO 2631-1: the basic method holds up to 9)."""
    aw = np.asarray(aw)
    return float(np.abs(aw).max() / np.sqrt(np.mean(aw**2)))


#: ISO 2631-1 Annex C's likely reactions to a_w [m/s^2] in public transport; the bands overlap
#: as the standard's do: (lower, upper, reaction).
COMFORT_BANDS = ((0.0, 0.315, "not uncomfortable"), (0.315, 0.63, "a little uncomfortable"),
                 (0.5, 1.0, "fairly uncomfortable"), (0.8, 1.6, "uncomfortable"),
                 (1.25, 2.5, "very uncomfortable"), (2.0, math.inf, "extremely uncomfortable"))


def comfort(aw_rms: float) -> tuple[str, ...]:
    """The reactions whose band holds ``aw_rms`` [m/s^2] (one or two: the bands overlap)."""
    if not (math.isfinite(aw_rms) and aw_rms >= 0):
        raise BadInput(f"a_w: must be finite and >= 0 [m/s^2], got {aw_rms!r}")
    return tuple(text for lo, hi, text in COMFORT_BANDS if lo <= aw_rms < hi)
