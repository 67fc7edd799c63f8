"""Comparisons of sources: metrics, named tolerances with their reasons, verdicts.

The comparison never cares which source it holds: it takes ``Matrices``, ``ModalTable`` and
``Response`` objects and returns frozen results, which hold every number a sink shows (the
errors per matrix entry and per time step included), so that no sink recomputes one. The
tolerances, each with its reason, are in ``harness.check.tolerances``.
"""

from __future__ import annotations

import dataclasses
import enum

import numpy as np

from harness.analysis.linear import ModalTable
from harness.analysis.response import Response
from harness.arrays import frozen, relative_error, relative_error_map
from harness.check.error_model import response_tolerance
from harness.check.tolerances import (
    EXACT_TOLERANCE,
    EXPECTED_ORDERS,
    MATRIX_TOLERANCE,
    MODAL_TOLERANCES,
    OrderRange,
    Tolerance,
)
from harness.equations.matrices import MATRIX_NAMES, Matrices

# The tolerances are defined in harness.check.tolerances and the relative errors in
# harness.arrays; re-exported here for old callers.
__all__ = [
    "EXACT_TOLERANCE",
    "EXPECTED_ORDERS",
    "MATRIX_TOLERANCE",
    "MODAL_TOLERANCES",
    "MatrixComparison",
    "ModalComparison",
    "ResponseComparison",
    "OrderRange",
    "SignalMetrics",
    "Tolerance",
    "Verdict",
    "compare_matrices",
    "compare_modes",
    "compare_responses",
    "relative_error",
    "relative_error_map",
    "response_tolerance",
]


class Verdict(enum.Enum):
    """The outcome of one check."""

    PASS = "pass"
    FAIL = "fail"
    ERROR = "error"  # the source raised, is missing, or returned non-finite numbers


@dataclasses.dataclass(frozen=True)
class MatrixComparison:
    """One source's matrices against the reference's, per matrix."""

    source: str
    reference: str
    errors: dict[str, float]
    tolerance: Tolerance
    verdict: Verdict
    message: str = ""
    #: ``|A - A_ref| / max|A_ref|`` entry by entry, per matrix name (read-only arrays), for
    #: the sinks' heat maps: they read it here instead of recomputing it.
    error_maps: dict[str, np.ndarray] = dataclasses.field(default_factory=dict, compare=False,
                                                           repr=False)

    @property
    def worst(self) -> float:
        return max(self.errors.values()) if self.errors else float("nan")

    @property
    def failing(self) -> tuple[str, ...]:
        """The matrices whose error exceeds the tolerance (or is not finite)."""
        return tuple(k for k, v in self.errors.items()
                     if not (np.isfinite(v) and v <= self.tolerance.value))

    def to_json(self) -> dict:
        return {"source": self.source, "reference": self.reference, "errors": self.errors,
                "worst": self.worst, "tolerance": self.tolerance.to_json(),
                "verdict": self.verdict.value, "message": self.message}


def compare_matrices(candidate: Matrices, reference: Matrices,
                     tolerance: Tolerance = MATRIX_TOLERANCE) -> MatrixComparison:
    """Relative error of each of M, K, S, G, H (see ``relative_error``)."""
    if (candidate.coordinates, candidate.inputs) != (reference.coordinates, reference.inputs):
        return MatrixComparison(candidate.source, reference.source, {}, tolerance,
                                Verdict.ERROR, "coordinates or inputs differ")
    maps = {name: frozen(relative_error_map(candidate.matrix(name), reference.matrix(name)))
            for name in MATRIX_NAMES}
    errors = {name: float(m.max()) if m.size else 0.0 for name, m in maps.items()}
    finite = all(np.isfinite(v) for v in errors.values())
    ok = finite and max(errors.values()) <= tolerance.value
    verdict = Verdict.PASS if ok else (Verdict.FAIL if finite else Verdict.ERROR)
    return MatrixComparison(candidate.source, reference.source, errors, tolerance, verdict,
                            "" if finite else "non-finite matrix entries", maps)


@dataclasses.dataclass(frozen=True)
class ModalComparison:
    """One source's modes against the reference's, mode by mode (paired by MAC)."""

    source: str
    reference: str
    frequency_errors: tuple[float, ...]
    damping_errors: tuple[float, ...]
    mac: tuple[float, ...]
    verdict: Verdict

    def to_json(self) -> dict:
        return {"source": self.source, "reference": self.reference,
                "frequency_rel_errors": list(self.frequency_errors),
                "damping_ratio_abs_errors": list(self.damping_errors), "mac": list(self.mac),
                "tolerances": {k: t.to_json() for k, t in MODAL_TOLERANCES.items()},
                "verdict": self.verdict.value}


def mac(a: np.ndarray, b: np.ndarray) -> float:
    """Modal assurance criterion of two (real or complex) shapes, in [0, 1]."""
    return float(abs(np.vdot(a, b)) ** 2 / (np.vdot(a, a).real * np.vdot(b, b).real))


def compare_modes(candidate: ModalTable, reference: ModalTable) -> ModalComparison:
    """Frequencies, damping ratios and MAC of each reference mode and its best match."""
    freq, damp, macs = [], [], []
    for ref in reference.modes:
        best = max(candidate.modes, key=lambda c, r=ref: mac(c.shape, r.shape))
        freq.append(abs(best.frequency_hz - ref.frequency_hz) / ref.frequency_hz)
        damp.append(abs(best.damping_ratio - ref.damping_ratio))
        macs.append(mac(best.shape, ref.shape))
    ok = (len(candidate.modes) == len(reference.modes)
          and max(freq) <= MODAL_TOLERANCES["frequency"].value
          and max(damp) <= MODAL_TOLERANCES["damping"].value
          and 1 - min(macs) <= MODAL_TOLERANCES["mac"].value)
    return ModalComparison(candidate.source, reference.source, tuple(freq), tuple(damp),
                           tuple(macs), Verdict.PASS if ok else Verdict.FAIL)


@dataclasses.dataclass(frozen=True)
class SignalMetrics:
    """How one signal of a response differs from the reference's.

    Parameters
    ----------
    signal : str
        Coordinate name (``q1``..) or derived output.
    max_abs_error : float
        ``max |x - x_ref|`` [SI unit of the signal].
    peak_normalised_error : float
        ``max |x - x_ref| / max |x_ref|`` [-].
    rms_normalised_error : float
        ``rms(x - x_ref) / rms(x_ref)`` [-].
    peak, peak_time : float
        The candidate's largest absolute value [SI] and when [s].
    reference_peak, reference_peak_time : float
        The same for the reference.
    """

    signal: str
    max_abs_error: float
    peak_normalised_error: float
    rms_normalised_error: float
    peak: float
    peak_time: float
    reference_peak: float
    reference_peak_time: float

    def to_json(self) -> dict:
        return dataclasses.asdict(self)


def signal_metrics(name: str, t: np.ndarray, x: np.ndarray, ref: np.ndarray) -> SignalMetrics:
    """Metrics of one signal ``x`` against ``ref`` on the grid ``t``."""
    err = x - ref
    k, kr = int(np.argmax(np.abs(x))), int(np.argmax(np.abs(ref)))
    peak_ref = abs(ref[kr])
    rms_ref = float(np.sqrt(np.mean(ref**2)))
    max_abs = float(np.abs(err).max())
    return SignalMetrics(
        name, max_abs, max_abs / peak_ref if peak_ref > 0 else float("inf"),
        float(np.sqrt(np.mean(err**2))) / rms_ref if rms_ref > 0 else float("inf"),
        float(abs(x[k])), float(t[k]), float(peak_ref), float(t[kr]))


@dataclasses.dataclass(frozen=True)
class ResponseComparison:
    """One source's response to one scenario against a reference response."""

    scenario: str
    source: str
    reference: str
    integrator: str
    dt: float
    metrics: tuple[SignalMetrics, ...]
    tolerance: Tolerance | None
    verdict: Verdict
    message: str = ""
    #: ``candidate - reference`` per coordinate on the reference's grid, shape (nt, n) [SI]
    #: (read-only; empty when the candidate is not finite): the sinks plot it from here.
    errors: np.ndarray = dataclasses.field(default_factory=lambda: frozen(np.empty((0, 0))),
                                           compare=False, repr=False)

    @property
    def worst(self) -> float:
        """The largest peak-normalised error over the coordinates."""
        return max((m.peak_normalised_error for m in self.metrics), default=float("nan"))

    def to_json(self) -> dict:
        return {"scenario": self.scenario, "source": self.source, "reference": self.reference,
                "integrator": self.integrator, "dt": self.dt, "worst": self.worst,
                "metrics": [m.to_json() for m in self.metrics],
                "tolerance": self.tolerance.to_json() if self.tolerance else None,
                "verdict": self.verdict.value, "message": self.message}


def compare_responses(scenario: str, candidate: Response, reference: Response,
                      tolerance: Tolerance | None) -> ResponseComparison:
    """Metrics per coordinate of ``candidate`` against ``reference`` on the reference's grid.

    A tolerance of None makes the comparison informative only (it always passes): used for
    engine-against-engine comparisons, whose bound follows from the two engine-vs-exact ones.
    """
    if not candidate.finite:
        return ResponseComparison(scenario, candidate.source, reference.source,
                                  candidate.integrator, candidate.dt, (), tolerance,
                                  Verdict.ERROR, "non-finite response")
    metrics, errors = [], []
    for j, name in enumerate(reference.coordinates):
        x = np.interp(reference.t, candidate.t, candidate.q[:, j])
        metrics.append(signal_metrics(name, reference.t, x, reference.q[:, j]))
        errors.append(x - reference.q[:, j])
    worst = max(m.peak_normalised_error for m in metrics)
    ok = tolerance is None or worst <= tolerance.value
    return ResponseComparison(scenario, candidate.source, reference.source,
                              candidate.integrator, candidate.dt, tuple(metrics), tolerance,
                              Verdict.PASS if ok else Verdict.FAIL,
                              errors=frozen(np.column_stack(errors)))
