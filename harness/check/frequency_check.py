"""One engine's multisine lines against the exact transfer's, and their verdict.

``harness.check.frequency`` measures the lines; this holds them with what judges them: the
amplitude error against Parseval's bound (absolute, at every line) and the gain and phase
errors against ``SAFETY_FACTOR`` times the line error model (``harness.check.frequency_model``,
relative, at every line not near a zero of the summed transfer). Both must hold.
"""

from __future__ import annotations

import dataclasses

import numpy as np

from harness.check.compare import Verdict
from harness.check.error_model import SAFETY_FACTOR
from harness.check.frequency_model import (
    GEOMETRIC_LINE_COEFFICIENT,
    NEAR_ZERO_CANCELLATION,
    LineCoefficients,
)

__all__ = ["FrequencyCheck"]


@dataclasses.dataclass(frozen=True)
class FrequencyCheck:
    """One engine's response to one drive, line by line, against the exact transfer.

    Parameters
    ----------
    source, integrator : str
    drive : str
        ``"u1"`` (one input) or ``"road at 20 m/s"`` (all, delayed).
    frequency_hz : ndarray, shape (lines,)
    measured, exact : ndarray, shape (lines, coordinates), complex
        The coordinates' complex amplitudes per line [m, rad].
    bound : ndarray, shape (coordinates,)
        ``sqrt(2) tol peak`` per coordinate [m, rad].
    tolerance : float
        The error model's ``tol`` at the engine's step [-].
    amplitude : ndarray, shape (lines,), complex
        The drive's road amplitude per line [m]: measured / amplitude is the gain.
    step : float
        The engine's own step [s].
    cancellation : ndarray, shape (lines, coordinates)
        ``kappa``, how far the driven inputs' contributions cancel at each line [-] (1 for
        one input; ``frequency_model.cancellation``).
    geometry : ndarray, shape (lines, coordinates)
        ``theta^2 peak / |exact line|`` [rad^2] (``frequency_model.geometric_scale``): the
        relative error's geometric floor is ``GEOMETRIC_LINE_COEFFICIENT`` times it; 0 off the
        pitch axes, where the exact lines are the exact motion's.
    model : LineCoefficients or None
        The line error model of this engine and integrator (None: none fitted, and no line's
        gain or phase passes).
    transient : ndarray, shape (lines, coordinates), optional
        The read-out floor of the relative error (``frequency_model.transient_scale``) [-];
        None: none.
    """

    source: str
    integrator: str
    drive: str
    frequency_hz: np.ndarray
    measured: np.ndarray
    exact: np.ndarray
    bound: np.ndarray
    tolerance: float
    amplitude: np.ndarray
    step: float
    cancellation: np.ndarray
    geometry: np.ndarray
    model: LineCoefficients | None
    transient: np.ndarray | None = None

    @property
    def ratio(self) -> np.ndarray:
        """Each line's amplitude error over its coordinate's bound, (lines, coordinates); an
        output the drive leaves at rest (bound 0) scores 0 if it stays at rest, else inf."""
        error = np.abs(self.measured - self.exact)
        bound = np.broadcast_to(self.bound[None, :], error.shape)
        return np.where(bound > 0, error / np.where(bound > 0, bound, 1.0),
                        np.where(error == 0, 0.0, np.inf))

    @property
    def near_zero(self) -> np.ndarray:
        """Where a line is near a zero of the summed transfer (``kappa >
        NEAR_ZERO_CANCELLATION``) or at one: judged by its amplitude error alone, (lines,
        coordinates) of bool."""
        return (self.cancellation > NEAR_ZERO_CANCELLATION) | (self.exact == 0)

    @property
    def gain_ratio(self) -> np.ndarray:
        """``|gain error| / gain_bound`` per line and coordinate [-] (0 near a zero, where it
        is not judged; inf without a model), shape (lines, coordinates)."""
        return _relative_ratio(self.gain_error, self.gain_bound, self.near_zero)

    @property
    def phase_ratio(self) -> np.ndarray:
        """``|phase error| / phase_bound`` per line and coordinate [-], as ``gain_ratio``."""
        return _relative_ratio(self.phase_error, self.phase_bound, self.near_zero)

    @property
    def verdict(self) -> Verdict:
        """PASS when every line is within its amplitude bound and, away from the zeros,
        within its gain and phase bounds."""
        return Verdict.PASS if np.all(self.line_ratio <= 1.0) else Verdict.FAIL

    def to_json(self) -> dict:
        """Per line: the worst of the amplitude, gain and phase errors over their bounds,
        each of them, the errors and the bounds (the worst coordinate's)."""
        return {"source": self.source, "integrator": self.integrator, "drive": self.drive,
                "verdict": self.verdict.value, "tolerance": self.tolerance,
                "step_s": self.step,
                "model": None if self.model is None else dataclasses.asdict(self.model),
                "worst_ratio": float(self.line_ratio.max()),
                "frequency_hz": self.frequency_hz.tolist(),
                "ratio": self.line_ratio.tolist(),
                "amplitude_ratio": self.ratio.max(axis=1).tolist(),
                "gain_ratio": self.gain_ratio.max(axis=1).tolist(),
                "phase_ratio": self.phase_ratio.max(axis=1).tolist(),
                "gain_error": _listed(self.line_gain_error),
                "phase_error_rad": _listed(self.line_phase_error),
                "gain_bound": _listed(self.line_gain_bound),
                "phase_bound_rad": _listed(self.line_phase_bound)}

    @property
    def line_gain_error(self) -> np.ndarray:
        """Per line, the ``|gain error|`` [-] of the coordinate closest to its bound (the
        largest ``gain_ratio`` of those judged there; what ``frequency.png`` draws), shape
        (lines,); NaN where every coordinate is near a zero."""
        return _tightest(self.gain_ratio, self.near_zero, np.abs(self.gain_error))

    @property
    def line_phase_error(self) -> np.ndarray:
        """Per line, the ``|phase error|`` [rad] of the coordinate closest to its bound, as
        ``line_gain_error``."""
        return _tightest(self.phase_ratio, self.near_zero, np.abs(self.phase_error))

    @property
    def floor(self) -> np.ndarray:
        """The floor of the relative gain and phase errors per line and coordinate [-]: the
        geometry's ``GEOMETRIC_LINE_COEFFICIENT theta^2 peak / |exact line|`` and the
        read-out's ``transient``."""
        read_out = 0.0 if self.transient is None else self.transient
        return GEOMETRIC_LINE_COEFFICIENT * self.geometry + read_out

    @property
    def omega(self) -> np.ndarray:
        """Each line's angular frequency [rad/s], shape (lines,)."""
        return 2 * np.pi * self.frequency_hz

    @property
    def gain_bound(self) -> np.ndarray:
        """The largest ``|gain error|`` allowed per line and coordinate [-]: ``SAFETY_FACTOR``
        x (``kappa c_gain (omega h)^p`` + the geometric floor); NaN near a zero (not judged)
        and without a model, shape (lines, coordinates)."""
        if self.model is None:
            return np.full(self.exact.shape, np.nan)
        step = self.cancellation * self.model.gain(self.omega, self.step)[:, None]
        return np.where(self.near_zero, np.nan, SAFETY_FACTOR * (step + self.floor))

    @property
    def phase_bound(self) -> np.ndarray:
        """The largest ``|phase error|`` allowed per line and coordinate [rad], as
        ``gain_bound`` with ``c_phase``."""
        if self.model is None:
            return np.full(self.exact.shape, np.nan)
        step = self.cancellation * self.model.phase(self.omega, self.step)[:, None]
        return np.where(self.near_zero, np.nan, SAFETY_FACTOR * (step + self.floor))

    @property
    def line_gain_bound(self) -> np.ndarray:
        """Per line, the ``gain_bound`` [-] of the coordinate ``line_gain_error`` is read from:
        the line passes its gain bounds when the error is at most this, shape (lines,)."""
        return _tightest(self.gain_ratio, self.near_zero, self.gain_bound)

    @property
    def line_phase_bound(self) -> np.ndarray:
        """Per line, the ``phase_bound`` [rad] of the coordinate ``line_phase_error`` is read
        from, shape (lines,)."""
        return _tightest(self.phase_ratio, self.near_zero, self.phase_bound)

    @property
    def line_ratio(self) -> np.ndarray:
        """The worst of every coordinate's amplitude, gain and phase error over its bound per
        line [-] (the verdict's own quantity: pass at most 1), shape (lines,)."""
        return np.maximum(self.ratio, np.maximum(self.gain_ratio, self.phase_ratio)).max(axis=1)

    @property
    def gain_error(self) -> np.ndarray:
        """``|measured| / |exact| - 1`` per line and coordinate [-] (NaN at a zero of the
        exact transfer, where only the absolute error means something)."""
        exact = np.where(self.exact != 0, self.exact, np.nan)
        return np.abs(self.measured) / np.abs(exact) - 1.0

    @property
    def phase_error(self) -> np.ndarray:
        """``arg(measured / exact)`` per line and coordinate [rad] (NaN at a zero)."""
        exact = np.where(self.exact != 0, self.exact, np.nan)
        with np.errstate(invalid="ignore"):  # complex NaN at a zero: NaN, as documented
            return np.angle(self.measured / exact)


def _relative_ratio(error: np.ndarray, bound: np.ndarray, skip: np.ndarray) -> np.ndarray:
    """``|error| / bound`` where judged (not ``skip``), 0 where skipped; a missing bound
    (NaN) where judged scores inf."""
    size = np.abs(error)
    usable = ~np.isnan(bound) & (bound > 0) & ~np.isnan(size)
    ratio = np.divide(size, bound, out=np.full(size.shape, np.inf), where=usable)
    ratio = np.where(~np.isnan(bound) & (bound == 0) & (size == 0), 0.0, ratio)
    return np.where(skip, 0.0, ratio)


def _listed(values: np.ndarray) -> list:
    """Values as a JSON list, NaN as None."""
    return [None if np.isnan(v) else float(v) for v in values]


def _tightest(ratio: np.ndarray, skip: np.ndarray, values: np.ndarray) -> np.ndarray:
    """Per row (line), ``values`` at the column of the largest ``ratio`` among those not
    ``skip``ped, NaN where all are skipped, shape (lines,)."""
    ranked = np.where(skip, -np.inf, ratio)
    pick = np.argmax(ranked, axis=1)
    out = values[np.arange(len(pick)), pick].astype(float)
    return np.where(np.all(skip, axis=1), np.nan, out)
