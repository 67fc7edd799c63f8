"""The bound on a time response's error, from a model of where the error comes from.

An engine's peak-normalised error against the exact linear response has two sources:

- **the step**: an integrator of order p on this input's smoothness class errs by about
  ``C_v (omega_max dt)^p + C_in (omega_in dt)^p``: ``omega_max`` is the highest natural
  frequency of the engine's own model (from its own matrices, never the assembler's, so a
  wrong assembler cannot widen its own bound), ``omega_in = sqrt(max|u''| / max|u|)`` the
  input's own rate (a 5 cm cleat edge is faster than any mode of the vehicle);
- **the geometry**: the engines rotate and stretch, the reference is linear; their difference,
  peak-normalised, is the exact motion's distance from the linear one, computed per road
  (``harness.check.geometry``: by perturbation on the pitch axes, where it grows as the square
  of the road amplitude, from the exact motion off them). Where no computed floor is given
  (the line road's ride check, the multisine drive's lines and ``harness.check.reach``'s
  predictions for a vehicle off the pitch axes), the fitted ``G theta^2`` stands for it,
  ``theta`` the peak pitch of the exact response (which is proportional to the amplitude).

The orders and constants were measured and fitted once, by ``crosscheck tolerances --fit``
(``harness.check.calibration``), on the default vehicle; ``crosscheck tolerances`` prints
tolerance / observed error for every scenario x engine x integrator (target 1 .. 10).
"""

from __future__ import annotations

import dataclasses
import math

import numpy as np

from harness.analysis.response import Response
from harness.check.tolerances import Tolerance
from harness.inputs.excitation import Excitation, InputSample
from harness.inputs.profiles import Smoothness
from harness.model.description import Model

__all__ = ["GEOMETRIC_COEFFICIENT", "ORDERS", "SAFETY_FACTOR", "InputScale",
           "StepCoefficients", "input_scale", "response_tolerance", "scaled_excitation"]


@dataclasses.dataclass(frozen=True)
class StepCoefficients:
    """The step error ``c_vehicle (omega_max dt)^order + c_input (omega_in dt)^order``.

    Parameters
    ----------
    order : float
        Observed order on the smoothness class [-].
    c_vehicle, c_input : float
        Fitted coefficients [-].
    """

    order: float
    c_vehicle: float
    c_input: float

    def error(self, omega_max: float, omega_input: float, dt: float) -> float:
        """The modelled peak-normalised step error [-]."""
        return (self.c_vehicle * (omega_max * dt) ** self.order
                + self.c_input * (omega_input * dt) ** self.order)


_C0, _C1, _C2 = Smoothness.C0, Smoothness.C1, Smoothness.C2
_S = StepCoefficients
#: Per engine and integrator, per smoothness class of the road: the order observed on a ladder
#: 4e-3 .. 5e-4 s (C0 on bump-10, C1 on smooth-bump-10, C2 on convergence-10, each road scaled
#: by 1e-3 so that only the step error remains), and the coefficients fitted as the tightest
#: envelope of the linear step errors of every shipped scenario of the class at dt = 1e-3 s
#: (a linear programme: the model at or above every error, the largest model / error ratio
#: least). Fitted by ``crosscheck tolerances --fit`` on the default vehicle (half_car), MuJoCo
#: 4.0.1, Exudyn 1.13.6. The orders say what theory says: Euler and implicit(fast) 1,
#: generalized-alpha and trapezoidal 2 on every input; RK4 with the road prescribed inside its
#: stages 4 on C2, but 2.5 when u'' jumps (C1) and 1.5 when u' jumps (C0). The model over the
#: fitted errors: 1.0 .. 2.7. Drake (1.51.1, road joints reset onto the road after every step)
#: by ``crosscheck tolerances --fit --engines drake``, its orders on the ladder 2e-3 .. 5e-4 s
#: (``calibration.ORDER_LADDERS``): RK3 3 on C2, 2.6 on C1 and 1.4 on C0 (the reset costs
#: one step's error at a kink, as RK4's road in MuJoCo), RK2 2 on C1 and C2, 1.4 on C0,
#: explicit Euler 1.1.
ORDERS: dict[tuple[str, str], dict[Smoothness, StepCoefficients]] = {
    ("mujoco", "euler"): {_C0: _S(1.00, 0.144, 0), _C1: _S(1.02, 0.185, 0),
                          _C2: _S(1.01, 0.16, 0.0203)},
    ("mujoco", "implicit"): {_C0: _S(0.98, 0.184, 0), _C1: _S(0.99, 0.217, 0),
                             _C2: _S(0.99, 0.165, 0.0468)},
    ("mujoco", "implicitfast"): {_C0: _S(0.98, 0.188, 0), _C1: _S(0.99, 0.221, 0),
                                 _C2: _S(0.99, 0.171, 0.0437)},
    ("mujoco", "rk4"): {_C0: _S(1.49, 0.0743, 0), _C1: _S(2.47, 0.0104, 0),
                        _C2: _S(4.07, 0.00903, 0.00507)},
    ("exudyn", "generalized-alpha"): {_C0: _S(1.99, 0.0518, 0), _C1: _S(2.00, 0.0774, 0),
                                      _C2: _S(2.00, 0.0621, 0.00626)},
    ("exudyn", "trapezoidal"): {_C0: _S(1.99, 0.0512, 0), _C1: _S(2.00, 0.0765, 0),
                                _C2: _S(2.00, 0.0613, 0.00618)},
    ("drake", "rk3-fixed"): {_C0: _S(1.40, 0.0587, 0), _C1: _S(2.56, 0.0176, 0),
                             _C2: _S(3.00, 0.0395, 0.00409)},
    ("drake", "rk2"): {_C0: _S(1.41, 0.0598, 0), _C1: _S(2.01, 0.164, 0),
                       _C2: _S(2.01, 0.133, 0.0126)},
    ("drake", "explicit-euler"): {_C0: _S(1.07, 0.431, 0), _C1: _S(1.09, 0.695, 0),
                                  _C2: _S(1.08, 0.529, 0.103)},
}
#: G of the geometric floor ``G theta^2`` [1/rad^2]: the largest (full-road error - linear
#: error) / theta^2 over the scenarios where the geometry shows (full > 1.5 linear: RK4 on
#: smooth-bump-10, pothole-15, iso-b-20, iso-d-10 and both Exudyn integrators on iso-d-10);
#: they lie within 0.67 .. 0.92, so theta^2 (the amplitude squared) is the right law. Fitted by
#: ``crosscheck tolerances --fit``. Drake's own fit gives 0.71, below it: the largest is kept.
#: The judged bounds against the linear reference compute their floor instead
#: (``harness.check.geometry``); this stands in only where none is computed (the module).
GEOMETRIC_COEFFICIENT = 0.918
#: The bound is this factor above the model, which is itself at or above every error measured
#: (a tight envelope): the factor covers other seeds of the random roads and other library
#: builds, and keeps tolerance / observed error within 3 .. 8.2 on the shipped scenarios.
SAFETY_FACTOR = 3.0


@dataclasses.dataclass(frozen=True)
class InputScale:
    """What of an input sets the error: its smoothness, its rate and the motion it causes.

    Parameters
    ----------
    smoothness : Smoothness
    frequency : float
        ``sqrt(max|u''| / max|u|)`` over the inputs [rad/s] (0 for no input).
    pitch : float
        Peak rotation of the exact response [rad] (0 for a model without rotations).
    geometry : float or None
        The computed geometric floor [-]: the exact nonlinear response's peak-normalised
        distance from the linear one (``harness.check.geometry``); None: the fitted
        ``G theta^2``.
    geometry_method : str
        How ``geometry`` was computed (``geometry.FloorMethod``'s value; "" for none).
    """

    smoothness: Smoothness
    frequency: float
    pitch: float
    geometry: float | None = None
    geometry_method: str = ""

    def to_json(self) -> dict:
        return {"smoothness": self.smoothness.name, "frequency_rad_s": self.frequency,
                "pitch_rad": self.pitch, "geometry": self.geometry,
                "geometry_method": self.geometry_method}


def input_scale(model: Model, excitation: Excitation, exact: Response,
                smoothness: Smoothness) -> InputScale:
    """The input scale of a road input, sampled on the exact response's grid."""
    sample = excitation(exact.t)
    peak = float(np.abs(sample.u).max()) if sample.u.size else 0.0
    frequency = math.sqrt(float(np.abs(sample.udd).max()) / peak) if peak > 0 else 0.0
    rotations = [j for j, c in enumerate(model.coordinates) if c.unit == "rad"]
    pitch = float(np.abs(exact.q[:, rotations]).max()) if rotations else 0.0
    return InputScale(smoothness, frequency, pitch)


def scaled_excitation(excitation: Excitation, factor: float) -> Excitation:
    """The same road with every input multiplied by ``factor`` [-]; the loads' histories
    are the excitation's own (a load is not the road)."""
    def function(t: np.ndarray) -> InputSample:
        s = excitation(t)
        return InputSample(factor * s.u, factor * s.ud, factor * s.udd, s.w)
    return Excitation(excitation.inputs, function, f"{excitation.description} x {factor:g}",
                      excitation.loads)


def response_tolerance(source: str, integrator: str, dt: float, smoothness,
                       omega_max: float, *, omega_input: float = 0.0,
                       pitch: float = 0.0, geometry: float | None = None) -> Tolerance:
    """The bound on an engine's peak-normalised error against the exact linear response.

    Parameters
    ----------
    source, integrator : str
    dt : float
        The engine's step [s].
    smoothness : Smoothness
        Of the road input.
    omega_max : float
        Highest undamped natural frequency of the engine's own model [rad/s].
    omega_input : float
        The input's rate, ``InputScale.frequency`` [rad/s].
    pitch : float
        Peak rotation of the exact response, ``InputScale.pitch`` [rad].
    geometry : float, optional
        A computed geometric floor (``InputScale.geometry``) [-], replacing ``G theta^2``.
    """
    name = f"RESPONSE_{source.upper()}_{integrator.upper().replace('-', '_')}"
    step = ORDERS.get((source, integrator), {}).get(Smoothness(smoothness))
    if step is None:
        return Tolerance(name, float("nan"), f"no error model for {source} {integrator}",
                         integrator, dt)
    model = step.error(omega_max, omega_input, dt)
    floor = GEOMETRIC_COEFFICIENT * pitch ** 2 if geometry is None else geometry
    shape = (f"geometry {GEOMETRIC_COEFFICIENT:.3g} theta^2 at theta = {pitch:.2e} rad"
             if geometry is None else f"the computed geometric floor {geometry:.3g} (the exact "
             "motion's distance from the linear one)")
    reason = (f"{SAFETY_FACTOR:g} x (order-{step.order:g} step error on "
              f"{Smoothness(smoothness).name}: {step.c_vehicle:.3g} (omega_max dt)^p + "
              f"{step.c_input:.3g} (omega_in dt)^p with omega_max = {omega_max:.1f}, omega_in "
              f"= {omega_input:.1f} rad/s, plus {shape})")
    return Tolerance(name, SAFETY_FACTOR * (model + floor), reason, integrator, dt)
