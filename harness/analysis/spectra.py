"""Exact spectra of a vehicle's outputs on a road: transfer functions, PSDs and RMS values.

From ``linear.frequency_response`` (the coordinates' transfer from each road input) every
derived output follows by linearity: ``harness.analysis.outputs.derived_outputs`` is applied to
the complex transfer as if it were a response (q = H, q' = j omega H, q'' = -omega^2 H, the
input a unit phasor), so the outputs are defined once, for time and frequency alike.

A vehicle driving at ``v`` over one road meets it at every wheel, wheel ``k`` late by
``tau_k = (x_k - x_lead) / v`` (``harness.inputs.road``). Its *summed* transfer from the road
profile to an output is ``sum_k H_k(j omega) exp(-j omega tau_k)``; the output's PSD is
``|H_sum|^2`` times the road's, which carries the cross terms between the wheels.

On an ISO 8608 road of class ``Gd(n) = Gd(n0) (n / n0)^-w`` the temporal one-sided PSD of the
input is ``Gd(f / v) / v`` [m^2/Hz]. The mean square of an output is the integral of its PSD
over the band (the road model's 0.01 to 5 cycles/m by default), computed by adaptive
Gauss-Kronrod quadrature (``scipy.integrate.quad``) in log frequency, split at every natural
frequency and at the band's ends so that no resonance falls inside a panel's first sampling;
quad's own error estimate, summed over the panels, bounds the result's error and is returned
with it.
"""

from __future__ import annotations

import dataclasses
import math
import types

import numpy as np
import scipy.integrate

from harness.analysis.linear import frequency_response, modes
from harness.analysis.outputs import derived_outputs
from harness.equations.matrices import Matrices
from harness.errors import BadInput, positive_number
from harness.inputs.iso8608 import N0, WAVINESS, IsoClass
from harness.inputs.road import wheel_lags
from harness.model.description import Model

__all__ = ["BAND_CYCLES_PER_M", "QUAD_RTOL", "MeanSquare", "Transfer", "delays",
           "iso_input_psd", "mean_square", "ride_mean_square", "summed", "transfer"]

#: The road model's band [cycles/m]: below 0.01 cycles/m the ISO spectrum's displacement RMS
#: diverges (n^-2), above 5 cycles/m the tyre's contact patch filters the road.
BAND_CYCLES_PER_M = (0.01, 5.0)
#: Relative accuracy asked of each quadrature panel [-]: near double precision, so the anchors
#: (closed forms to 1e-10) test the integration, not its tolerance.
QUAD_RTOL = 1e-13
#: Most subintervals quad may use per panel [-].
QUAD_LIMIT = 400


@dataclasses.dataclass(frozen=True)
class Transfer:
    """Transfer functions from each road input to every output, at given frequencies.

    Parameters
    ----------
    frequency_hz : ndarray, shape (nf,)
    outputs : tuple of str
        ``q<j>`` and ``acc_q<j>`` for every coordinate (its displacement and acceleration),
        then the derived outputs (``acc_<body>_cg``, ``acc_<point>``, ``travel_<element>``,
        ``force_<element>``).
    units : tuple of str
        Each output's unit per metre of road [m/m, rad/m, 1/s^2, N/m, ...].
    inputs : tuple of str
    values : ndarray, shape (nf, outputs, inputs), complex
    """

    frequency_hz: np.ndarray
    outputs: tuple[str, ...]
    units: tuple[str, ...]
    inputs: tuple[str, ...]
    values: np.ndarray

    def column(self, output: str) -> np.ndarray:
        """One output's transfer from every input, shape (nf, inputs)."""
        if output not in self.outputs:
            raise BadInput(f"output {output!r}: unknown (known: {' '.join(self.outputs)})")
        return self.values[:, self.outputs.index(output), :]


def transfer(model: Model, matrices: Matrices, frequency_hz) -> Transfer:
    """Every output's transfer from every road input of ``model`` at ``frequency_hz`` [Hz].

    ``matrices`` are the model's (the assembler's, or an engine's: the outputs' kinematics are
    the description's).
    """
    f = np.atleast_1d(np.asarray(frequency_hz, dtype=float))
    if not np.all(np.isfinite(f)) or np.any(f < 0):
        raise BadInput("frequency_hz: must be finite and >= 0 [Hz]")
    omega = 2 * np.pi * f
    h = frequency_response(matrices, f).displacement  # (nf, n, m)
    names = model.coordinate_names
    m = h.shape[2]
    derived = None
    columns = []
    for i in range(m):
        unit = np.zeros((len(f), m), complex)
        unit[:, i] = 1.0
        phasor = types.SimpleNamespace(t=f, q=h[:, :, i], qd=1j * omega[:, None] * h[:, :, i],
                                       qdd=-(omega**2)[:, None] * h[:, :, i], u=unit,
                                       ud=1j * omega[:, None] * unit)
        derived = derived_outputs(model, phasor)
        columns.append(np.column_stack([h[:, :, i], phasor.qdd, derived.values]))
    outputs = (*names, *(f"acc_{c}" for c in names), *derived.names)
    pitch = [c.motion.value == "pitch" for c in model.coordinates]
    units = (*("rad/m" if p else "m/m" for p in pitch),
             *("rad/(m s^2)" if p else "1/s^2" for p in pitch),
             *(_PER_METRE[u] for u in derived.units))
    return Transfer(f, outputs, units, model.input_names, np.stack(columns, axis=2))


#: A derived output's unit per metre of road.
_PER_METRE = {"m/s^2": "1/s^2", "m": "m/m", "N": "N/m"}


def delays(model: Model, speed: float) -> np.ndarray:
    """Each input's delay behind the leading wheel at ``speed`` [m/s], in seconds: the road's
    own lags (``harness.inputs.road.wheel_lags``) over the speed."""
    return wheel_lags(model) / positive_number("speed", speed, "m/s")


def summed(h: Transfer, model: Model, speed: float) -> np.ndarray:
    """The transfer from one road profile, met by every wheel in turn at ``speed`` [m/s], to
    every output: ``sum_k H_k exp(-j omega tau_k)``, shape (nf, outputs)."""
    tau = delays(model, speed)
    omega = 2 * np.pi * h.frequency_hz
    return np.einsum("fok,fk->fo", h.values, np.exp(-1j * omega[:, None] * tau[None, :]))


def iso_input_psd(road: IsoClass, speed: float, frequency_hz) -> np.ndarray:
    """The one-sided temporal PSD of an ISO 8608 road at ``speed`` [m/s]: ``Gd(f/v) / v``
    [m^2/Hz] at ``frequency_hz`` > 0."""
    n = np.asarray(frequency_hz, dtype=float) / speed
    return road.gd_n0 * (n / N0) ** (-WAVINESS) / speed


@dataclasses.dataclass(frozen=True)
class MeanSquare:
    """The mean square of one output over a frequency band, with its quadrature error bound.

    Parameters
    ----------
    output : str
    value : float
        The integral of the output's one-sided PSD over the band [unit^2].
    error : float
        The sum of quad's error estimates over the panels [unit^2].
    band_hz : tuple of float
        Integration limits [Hz] (the upper may be inf).
    """

    output: str
    value: float
    error: float
    band_hz: tuple[float, float]

    @property
    def rms(self) -> float:
        return math.sqrt(self.value)


def mean_square(model: Model, matrices: Matrices, output: str, psd, *, speed: float,
                band_hz: tuple[float, float]) -> MeanSquare:
    """The mean square of ``output`` driving at ``speed`` [m/s] over a road whose one-sided
    temporal PSD is ``psd(f)`` [m^2/Hz], integrated over ``band_hz`` [Hz] (``0`` and ``inf``
    allowed where the integral converges).

    The integrand ``|H_sum(f)|^2 psd(f)`` is integrated in ``log f`` (``f dlog f``), split
    at each natural frequency of ``matrices`` inside the band.
    """
    lo, hi = band_hz
    if not (0 <= lo < hi):
        raise BadInput(f"band_hz: needs 0 <= low < high, got {band_hz!r}")
    delays(model, speed)  # a bad speed is refused before any integration
    probe = transfer(model, matrices, [1.0])
    probe.column(output)  # an unknown output is refused, naming the known ones
    index = probe.outputs.index(output)

    def density(f: float) -> float:
        h = summed(transfer(model, matrices, [f]), model, speed)[0, index]
        return float(abs(h) ** 2 * psd(f))

    natural = sorted(mode.frequency_hz for mode in modes(matrices).modes)
    edges = [lo, *(f for f in natural if lo < f < hi), hi]
    total, error = 0.0, 0.0
    for a, b in zip(edges[:-1], edges[1:], strict=True):
        value, err = _panel(density, a, b)
        total, error = total + value, error + err
    return MeanSquare(output, total, error, (lo, hi))


def ride_mean_square(model: Model, matrices: Matrices, output: str, road: IsoClass, *,
                     speed: float) -> MeanSquare:
    """The mean square of ``output`` on an ISO 8608 road of class ``road`` at ``speed``
    [m/s], over the road model's band ``BAND_CYCLES_PER_M`` (``v n`` in Hz)."""
    lo, hi = BAND_CYCLES_PER_M
    return mean_square(model, matrices, output, lambda f: iso_input_psd(road, speed, f),
                       speed=speed, band_hz=(lo * speed, hi * speed))


def _panel(density, a: float, b: float) -> tuple[float, float]:
    """The integral of ``density`` over [a, b]: in log f where both ends are finite and
    positive (the band's decades get equal attention), in f from 0 or to inf."""
    if a == 0 or math.isinf(b):
        return scipy.integrate.quad(density, a, b, epsabs=0.0, epsrel=QUAD_RTOL,
                                    limit=QUAD_LIMIT)[:2]

    def in_log(s: float) -> float:
        f = math.exp(s)
        return density(f) * f

    return scipy.integrate.quad(in_log, math.log(a), math.log(b), epsabs=0.0,
                                epsrel=QUAD_RTOL, limit=QUAD_LIMIT)[:2]
