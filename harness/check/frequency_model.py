"""The bound on each multisine line's gain and phase error: the step's and the geometry's.

An engine's relative error at a line of angular frequency ``omega``, on one coordinate, has two
sources, as in the time domain (``harness.check.error_model``):

- **the step**: an integrator of order p on a smooth input (the multisine is C-infinity once
  faded in) misplaces a line's gain and phase by about ``c (omega h)^p``, with ``h`` the
  engine's own step (``harness.check.substeps.steps_of``): the dispersion of the integrator.
  Where the wheels' contributions to a line cancel (a zero of the summed transfer), the
  relative error of the sum is up to ``kappa`` times each part's, with the cancellation
  ``kappa = sum_k |H_k A| / |sum_k H_k A|`` (1 for one input); the step term is
  ``kappa c (omega h)^p``, and a line with ``kappa > NEAR_ZERO_CANCELLATION`` is near a zero:
  there only the absolute amplitude error (Parseval's bound, ``harness.check.frequency``) is
  judged.
- **the geometry**: the engines rotate and stretch, the exact transfer is linear; their
  difference, over the drive, is about ``G theta^2`` of the motion (``theta`` the exact
  response's peak pitch, as ``error_model.GEOMETRIC_COEFFICIENT``; the motion the largest
  peak among the coordinates of the line's kind, translations or rotations, as the cubic
  terms couple every coordinate to the others), spread over the lines by the cubic terms'
  intermodulation: relative to a line, ``G theta^2 peak / |exact line|``.
  For a vehicle whose points leave the pitch axes the lines are judged against the exact
  nonlinear motion's and this floor is 0.
- **the read-out**: the start-up transient that remains in the read-out window, at most
  ``TRANSIENT_START`` of the motion decayed by ``frequency.SETTLE_DECADES``; its Fourier
  coefficient at a line is at most twice its largest value: relative to a line,
  ``2 TRANSIENT_START 10^-SETTLE_DECADES peak / |exact line|``. It is what is left where
  neither the step nor the geometry errs: on the quarter car (translations only, no floor
  ``G theta^2``) MuJoCo RK4's lines below 3 Hz err by 1e-10 .. 1e-9 of the line, flat in
  frequency, where its step model gives 5e-12 .. 4e-10.

Each line's ``|gain error|`` and ``|phase error|`` must lie within ``SAFETY_FACTOR`` times
this model. The orders and coefficients were measured and fitted once by
``crosscheck tolerances --fit-frequency`` (``harness.check.frequency_fit``);
``crosscheck tolerances --frequency`` prints bound / observed error per engine and integrator.
"""

from __future__ import annotations

import dataclasses

import numpy as np

__all__ = ["GEOMETRIC_LINE_COEFFICIENT", "LINE_ERRORS", "NEAR_ZERO_CANCELLATION",
           "TRANSIENT_START", "transient_scale",
           "LineCoefficients", "cancellation", "geometric_scale", "line_coefficients"]


@dataclasses.dataclass(frozen=True)
class LineCoefficients:
    """The step's relative error at a line, ``c (omega h)^order``, for gain and phase.

    Parameters
    ----------
    order : float
        The observed order [-] (a ladder of two steps on the multisine's top lines).
    c_gain : float
        Coefficient of the relative gain error [-].
    c_phase : float
        Coefficient of the phase error [rad].
    """

    order: float
    c_gain: float
    c_phase: float

    def gain(self, omega: np.ndarray, step: float) -> np.ndarray:
        """The modelled relative gain error at ``omega`` [rad/s] for the step ``step`` [s]."""
        return self.c_gain * (np.asarray(omega) * step) ** self.order

    def phase(self, omega: np.ndarray, step: float) -> np.ndarray:
        """The modelled phase error [rad] at ``omega`` [rad/s] for the step ``step`` [s]."""
        return self.c_phase * (np.asarray(omega) * step) ** self.order


_L = LineCoefficients
#: Per engine and integrator: the order observed on the multisine's lines at and above
#: ``frequency_fit.ORDER_LINES_HZ`` between the grids 2e-3 and 1e-3 s (the engine's step dt/k
#: halves), and the coefficients fitted as the tightest envelope of every line's relative gain
#: and phase error (less the geometric floor, over kappa) on the road at 20 m/s (grids 1e-3 and
#: 2e-3 s) and on u1 alone (1e-3 s). Fitted by ``crosscheck tolerances --fit-frequency`` on
#: 2026-12-23, half car (``half_car``), the 1 mm multisine (``frequency.AMPLITUDE``), MuJoCo
#: 4.2.0, Exudyn 1.13.6, Drake 1.51.1 (their versions in this environment). The orders are the
#: integrators' own (the lines are C-infinity): Euler 1.04 and 1.05, RK4 4.01, RK3 3.00, RK2,
#: generalized-alpha and trapezoidal 2.00; MuJoCo's three first-order integrators give the same
#: lines on the half car (to 3e-15), hence one row thrice.
LINE_ERRORS: dict[tuple[str, str], LineCoefficients] = {
    ("mujoco", "euler"): _L(1.04, 1.08, 0.946),
    ("mujoco", "implicit"): _L(1.04, 1.08, 0.946),
    ("mujoco", "implicitfast"): _L(1.04, 1.08, 0.946),
    ("mujoco", "rk4"): _L(4.01, 0.0186, 0.0231),
    ("exudyn", "generalized-alpha"): _L(2.00, 0.289, 0.22),
    ("exudyn", "trapezoidal"): _L(2.00, 0.286, 0.217),
    ("drake", "rk3-fixed"): _L(3.00, 0.109, 0.138),
    ("drake", "rk2"): _L(2.00, 0.549, 0.441),
    ("drake", "explicit-euler"): _L(1.05, 3.26, 2.95),
}
#: G of the geometric floor ``G theta^2 peak / |line|`` [1/rad^2]: the largest distance between
#: the exact nonlinear motion's lines and the exact transfer's, over ``theta^2`` times the
#: largest peak of the coordinate's kind (``frequency_fit.geometric_coefficient``, on the road
#: at 20 m/s and on u1, the 1 mm multisine, 2026-12-23), the largest over the vehicles it was
#: computed on: half car 0.099 (1.1 Hz, u1; the coefficients above were fitted with it), three-
#: axle 0.174 (1.1 Hz, road; u1 0.17), tractor-semitrailer 0.443 (1.5 Hz, road; u1 0.205).
#: A vehicle's geometry is its own: with the half car's 0.099, MuJoCo RK4 and Drake RK3
#: failed the tractor's road at 1.5 Hz (on q6, a rotation, and q9), where their step models
#: are 1e-4 of what they measured and the errors fall as the amplitude squared (0.1 of the
#: drive: 1/20 .. 1/140): the tractor's geometry, which the exact motion measures at the same
#: 1.5 Hz.
GEOMETRIC_LINE_COEFFICIENT = 0.443
#: The start-up transient's size after the fade, relative to the motion's peak [-]: at most
#: 3e-2, measured on the tractor-semitrailer (``frequency.SETTLE_DECADES``'s own figure).
TRANSIENT_START = 3e-2
#: A line is near a zero of the summed transfer when the wheels' contributions cancel to a
#: tenth of their sum of magnitudes: each part's relative step error is amplified tenfold
#: there, more than the safety factor and the fit's envelope hold, and the line's relative
#: error says nothing of the integrator; Parseval's absolute bound judges it instead.
NEAR_ZERO_CANCELLATION = 10.0


def line_coefficients(source: str, integrator: str) -> LineCoefficients | None:
    """The fitted model of one engine and integrator (None: none fitted)."""
    return LINE_ERRORS.get((source, integrator))


def cancellation(parts: np.ndarray, total: np.ndarray) -> np.ndarray:
    """``sum_k |parts_k| / |total|`` per line and output [-] (inf at an exact zero).

    Parameters
    ----------
    parts : ndarray, shape (lines, outputs, inputs), complex
        Each driven input's contribution to every line (its transfer times its phasor).
    total : ndarray, shape (lines, outputs), complex
        Their sum.
    """
    size = np.abs(parts).sum(axis=2)
    magnitude = np.abs(total)
    return np.divide(size, magnitude, out=np.where(size > 0, np.inf, 1.0),
                     where=magnitude > 0)


def geometric_scale(exact: np.ndarray, peak: np.ndarray, pitch: float) -> np.ndarray:
    """``theta^2 peak / |exact|`` per line and output [rad^2] (inf at a zero of the line):
    the geometric floor of the relative error is ``GEOMETRIC_LINE_COEFFICIENT`` times this.

    Parameters
    ----------
    exact : ndarray, shape (lines, outputs), complex
        The exact lines [m, rad, ...].
    peak : ndarray, shape (outputs,)
        Each output's scale of motion over the read-out window [m, rad, ...] (on the
        coordinates, the largest peak of its kind: ``frequency.motion_scale``).
    pitch : float
        The exact response's peak rotation [rad].
    """
    level = pitch ** 2 * np.broadcast_to(peak[None, :], exact.shape)
    size = np.abs(exact)
    return np.divide(level, size, out=np.where(level > 0, np.inf, 0.0), where=size > 0)


def transient_scale(exact: np.ndarray, peak: np.ndarray, decades: float) -> np.ndarray:
    """The read-out floor of the relative error per line and output [-]:
    ``2 TRANSIENT_START 10^-decades peak / |exact|`` (inf at a zero of the line).

    Parameters
    ----------
    exact : ndarray, shape (lines, outputs), complex
    peak : ndarray, shape (outputs,)
        As for ``geometric_scale``.
    decades : float
        How far the transient decayed before the window [-] (``frequency.SETTLE_DECADES``).
    """
    level = 2 * TRANSIENT_START * 10.0 ** -decades * np.broadcast_to(peak[None, :], exact.shape)
    size = np.abs(exact)
    return np.divide(level, size, out=np.where(level > 0, np.inf, 0.0), where=size > 0)
