"""Comparisons of sources: metrics, named tolerances with their reasons, verdicts.

The comparison never cares which source it holds: it takes ``Matrices``, ``ModalTable`` and
``Response`` objects and returns frozen results. Every tolerance is a ``Tolerance`` with its
reason (and, for time responses, the integrator and step it holds for).
"""

from __future__ import annotations

import dataclasses
import enum
from collections.abc import Mapping

import numpy as np

from harness.analysis.linear import ModalTable
from harness.analysis.response import Response
from harness.equations.matrices import MATRIX_NAMES, Matrices

__all__ = [
    "MATRIX_TOLERANCE",
    "MODAL_TOLERANCES",
    "MatrixComparison",
    "ModalComparison",
    "ResponseComparison",
    "SignalMetrics",
    "Tolerance",
    "Verdict",
    "compare_matrices",
    "compare_modes",
    "compare_responses",
    "entry_errors",
    "relative_error",
]


class Verdict(enum.Enum):
    """The outcome of one check."""

    PASS = "pass"
    FAIL = "fail"
    ERROR = "error"  # the source raised, is missing, or returned non-finite numbers


@dataclasses.dataclass(frozen=True)
class Tolerance:
    """A named tolerance and why it has its value.

    Parameters
    ----------
    name : str
    value : float
    reason : str
        One line: where the error comes from and why this bound.
    integrator : str
        The integrator it holds for (``"any"`` for matrices).
    dt : float or None
        The step it holds for [s].
    """

    name: str
    value: float
    reason: str
    integrator: str = "any"
    dt: float | None = None

    def to_json(self) -> dict:
        return dataclasses.asdict(self)


#: Engine matrices by central differences against the assembler.
MATRIX_TOLERANCE = Tolerance(
    "MATRIX_FD_RTOL", 1e-8,
    "central differences at a step of ~1e-6: truncation O(h^2) ~1e-12, round-off "
    "eps/h ~1e-10 of the largest entry; 1e-8 leaves two decades of margin")
#: Method A and B against C: exact rational arithmetic, then one float evaluation.
EXACT_TOLERANCE = Tolerance(
    "EXACT_RTOL", 1e-12, "the derivations are symbolic and exact; only float64 evaluation "
    "round-off separates them")

MODAL_TOLERANCES = {
    "frequency": Tolerance("MODAL_FREQUENCY_RTOL", 1e-7,
                           "eigenvalues are continuous in the matrices: a 1e-8 matrix error "
                           "moves a well-separated eigenvalue by about as much, times the "
                           "condition of the eigenvector basis (< 10 here)"),
    "damping": Tolerance("MODAL_DAMPING_ATOL", 1e-7, "as for the frequencies"),
    "mac": Tolerance("MODAL_MAC_MIN_DEFECT", 1e-6,
                     "1 - MAC is quadratic in the shape error: matrix errors of 1e-8 give "
                     "~1e-14; 1e-6 flags any real change of shape"),
}


def relative_error(a: np.ndarray, b: np.ndarray) -> float:
    """``max|a - b| / max|b|``: the error relative to the largest entry of the reference.

    A zero reference compares absolutely.
    """
    errors = entry_errors(a, b)
    return float(errors.max()) if errors.size else 0.0


def entry_errors(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """``|a - b| / max|b|`` entry by entry (``relative_error`` is its maximum), read-only."""
    a, b = np.asarray(a, float), np.asarray(b, float)
    scale = np.abs(b).max() if b.size else 0.0
    out = np.abs(a - b) / (scale if scale > 0 else 1.0)
    out.setflags(write=False)
    return out


@dataclasses.dataclass(frozen=True)
class MatrixComparison:
    """One source's matrices against the reference's, per matrix."""

    source: str
    reference: str
    errors: dict[str, float]
    tolerance: Tolerance
    verdict: Verdict
    message: str = ""
    #: Entry by entry ``|A - A_ref| / max|A_ref|`` of each matrix (``errors`` is its maximum),
    #: for the sinks to draw; empty when the matrices cannot be compared.
    entry_errors: Mapping[str, np.ndarray] = dataclasses.field(default_factory=dict)

    @property
    def worst(self) -> float:
        return max(self.errors.values()) if self.errors else float("nan")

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
    entries = {name: entry_errors(candidate.matrix(name), reference.matrix(name))
               for name in MATRIX_NAMES}
    errors = {name: float(e.max()) if e.size else 0.0 for name, e in entries.items()}
    finite = all(np.isfinite(v) for v in errors.values())
    ok = finite and max(errors.values()) <= tolerance.value
    verdict = Verdict.PASS if ok else (Verdict.FAIL if finite else Verdict.ERROR)
    return MatrixComparison(candidate.source, reference.source, errors, tolerance, verdict,
                            "" if finite else "non-finite matrix entries", entries)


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
    #: The reference's time grid [s], shape (nt,), and ``candidate - reference`` on it per
    #: coordinate (candidate interpolated linearly), shape (nt, n) [m or rad]: what the metrics
    #: were computed from, kept for the sinks to draw. None for a non-finite response.
    t: np.ndarray | None = None
    error: np.ndarray | None = None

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
    error = np.column_stack(errors) if errors else np.zeros((len(reference.t), 0))
    error.setflags(write=False)
    return ResponseComparison(scenario, candidate.source, reference.source,
                              candidate.integrator, candidate.dt, tuple(metrics), tolerance,
                              Verdict.PASS if ok else Verdict.FAIL, "", reference.t, error)


# -- time-response tolerances ---------------------------------------------------------------
#: The order of the leading error term each engine's integrator shows on our inputs, as
#: measured by the convergence study: MuJoCo's Euler (semi-implicit) and implicit(fast) are
#: first order; RK4 with the road prescribed inside its sub-stages is capped near second order
#: when u'' or u' jump (bumps); Exudyn's generalized-alpha and trapezoidal rule are second order.
INTEGRATOR_ORDER = {
    ("mujoco", "euler"): 1,
    ("mujoco", "implicit"): 1,
    ("mujoco", "implicitfast"): 1,
    ("mujoco", "rk4"): 2,
    ("exudyn", "generalized-alpha"): 2,
    ("exudyn", "trapezoidal"): 2,
}
#: Coefficient C of the bound C (omega_max dt)^p: one-step methods of order p make a
#: peak-normalised error of about (omega dt)^p per period at the highest excited frequency;
#: damping keeps it from accumulating. Measured at dt = 1e-3: at most 0.26 of the bound
#: (MuJoCo Euler on cleat-10), 0.30 (Exudyn generalized-alpha, cleat-10).
STEP_ERROR_COEFFICIENT = 1.0
#: The engines are geometric (pitch by rotation, tendons between moving sites), the reference
#: linear: their difference grows with amplitude, measured 7.5e-5 peak-normalised at a 50 mm
#: bump and 8.5e-7 at 5 mm. 2e-4 covers the shipped scenarios (road amplitudes <= 70 mm).
GEOMETRIC_NONLINEARITY_FLOOR = 2e-4


def response_tolerance(source: str, integrator: str, dt: float, smoothness,
                       omega_max: float = 2 * np.pi * 11.7) -> Tolerance:
    """The bound on an engine's peak-normalised error against the exact linear response.

    Parameters
    ----------
    source, integrator : str
    dt : float
        The engine's step [s].
    smoothness : harness.roads.Smoothness
        Of the road input (only recorded: the orders above are those measured on the roughest
        shipped inputs).
    omega_max : float
        Highest undamped natural frequency of the vehicle [rad/s] (default: the half_car's
        wheel hop).
    """
    order = INTEGRATOR_ORDER.get((source, integrator))
    if order is None:
        return Tolerance(f"RESPONSE_{source}_{integrator}", float("nan"),
                         "no measured order for this integrator", integrator, dt)
    value = STEP_ERROR_COEFFICIENT * (omega_max * dt) ** order + GEOMETRIC_NONLINEARITY_FLOOR
    reason = (f"order-{order} integrator: {STEP_ERROR_COEFFICIENT:g} (omega_max dt)^{order} "
              f"with omega_max = {omega_max:.1f} rad/s, plus the geometric-nonlinearity floor "
              f"{GEOMETRIC_NONLINEARITY_FLOOR:g}; input {getattr(smoothness, 'name', smoothness)}")
    return Tolerance(f"RESPONSE_{source.upper()}_{integrator.upper().replace('-', '_')}",
                     value, reason, integrator, dt)


@dataclasses.dataclass(frozen=True)
class OrderRange:
    """The observed order of accuracy a convergence study must show, and why."""

    low: float
    high: float
    reason: str

    def to_json(self) -> dict:
        return dataclasses.asdict(self)


#: What the convergence study (convergence-10: a C2 input of 10 um, ladder 4e-3 .. 2.5e-4 s)
#: must observe. Measured: MuJoCo Euler 1.01, implicitfast 1.00, RK4 3.92 (local orders 5.1,
#: 4.0, 3.9, 2.7: the last halving reaches the reference's 3e-9), Exudyn generalized-alpha
#: and trapezoidal 2.00.
EXPECTED_ORDERS = {
    ("mujoco", "euler"): OrderRange(0.9, 1.1, "semi-implicit Euler is first order"),
    ("mujoco", "implicitfast"): OrderRange(0.9, 1.1, "implicit-in-velocity Euler: first order"),
    ("mujoco", "rk4"): OrderRange(3.5, 4.5, "fourth order on a C2 input, with the road "
                                  "prescribed inside RK4's sub-stages by the road actuators"),
    ("exudyn", "generalized-alpha"): OrderRange(1.9, 2.1, "generalized-alpha is second order"),
    ("exudyn", "trapezoidal"): OrderRange(1.9, 2.1, "the trapezoidal rule is second order"),
}
