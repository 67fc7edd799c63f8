"""Engines on roads of the size a vehicle really meets, judged against the nonlinear reference.

The linear reference serves small roads only: against it an engine's error carries its
geometric nonlinearity, which the error model covers with a floor
(``harness.check.geometry``). Against the exact nonlinear equations of the same geometry
(``harness.nonlinear``) there is no such floor: an engine is judged by the error model's
integrator terms alone (``response_tolerance(..., pitch=0)``), on bumps, a pothole and a kerb
of 100-150 mm and ISO classes D and E at their real amplitude. The linear reference's own
distance from the nonlinear one is reported beside it.
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Iterable

import numpy as np

from harness.analysis.linear import modes
from harness.check.compare import ResponseComparison, Verdict, compare_responses
from harness.check.error_model import input_scale, response_tolerance
from harness.check.reference import reference as linear_reference
from harness.check.substeps import simulate
from harness.check.tolerances import Tolerance
from harness.errors import BadInput
from harness.inputs.iso8608 import IsoClass
from harness.inputs.profiles import HalfSine, Pothole, Step
from harness.inputs.scenarios import Scenario, iso_road
from harness.model.description import Model
from harness.nonlinear.integrate import NonlinearResponse, respond
from harness.nonlinear.kinks import kink_times
from harness.nonlinear.tension import LiftOff, lift_off
from harness.sources import reference_matrices

__all__ = ["ERROR_BAR_MARGIN", "LARGE_ROADS", "LargeRoadCheck", "check_large_road",
           "integrator_bound", "large_road"]

#: The reference's error bar must lie this far below the tightest bound it serves (the issue:
#: a tenth), so that the reference's own error never decides a verdict.
ERROR_BAR_MARGIN = 10.0
#: The accuracy the linear reference is refined to for the reported gap [-, of the peak]: the
#: gap is 1e-4 .. 1e-2 on these roads, and the unrefined first-order hold errs by 4.7e-4 on a
#: half-sine bump at 1 ms (``check.reference``).
LINEAR_TARGET = 1e-9
#: Where each obstacle begins [m]: 0.1 s of flat road at 10 m/s, as the shipped scenarios.
_LEAD_IN = 1.0


#: The large roads, at road speed, 3 s each: the body's slowest mode (about 1.2 Hz, damping
#: ratio 0.3) settles to 1e-3 of its peak within 2 s of a bump; a random road is that long
#: because its Radau check takes about 45 000 steps per simulated second at RTOL (its lines
#: up to 5 cycles/m reach 50-100 Hz at road speed), 3 s being about 2 min.
LARGE_ROADS = (
    Scenario("bump-100", HalfSine(0.10, 1.0, _LEAD_IN), 10.0, 3.0, 1e-3,
             "half-sine bump 100 mm x 1 m at 10 m/s"),
    Scenario("pothole-100-15", Pothole(0.10, 0.8, 0.15, 1.5 * _LEAD_IN), 15.0, 3.0, 1e-3,
             "pothole 100 mm deep, 0.8 m long, 0.15 m smoothstep edges, at 15 m/s"),
    Scenario("kerb-150", Step(0.15, 0.3, _LEAD_IN), 5.0, 3.0, 1e-3,
             "kerb 150 mm high, climbed over a 0.3 m smoothstep (the tyre's envelope) at 5 m/s"),
    Scenario("iso-d-20", iso_road(IsoClass.D), 20.0, 3.0, 1e-3,
             "ISO 8608 class D random road at its real amplitude, 20 m/s"),
    Scenario("iso-e-10", iso_road(IsoClass.E), 10.0, 3.0, 1e-3,
             "ISO 8608 class E random road at its real amplitude, 10 m/s"),
)
_BY_NAME = {s.name: s for s in LARGE_ROADS}


def large_road(name: str) -> Scenario:
    """The large road called ``name`` (``BadInput`` naming the known ones otherwise)."""
    if name not in _BY_NAME:
        raise BadInput(f"--scenario {name}: not a large road (known: {' '.join(_BY_NAME)})")
    return _BY_NAME[name]


@dataclasses.dataclass(frozen=True)
class LargeRoadCheck:
    """Every engine on one large road, against the nonlinear reference.

    Parameters
    ----------
    scenario : str
    reference : NonlinearResponse
        The reference and its error bar.
    comparisons : tuple of ResponseComparison
        Each engine against the reference, within the integrator-only bound.
    linear_gap : float
        The linear reference's peak-normalised distance from the nonlinear one [-] (what the
        linear comparisons' geometric floor stands for).
    error_bar_ok : bool
        Whether the reference's error bar is ``ERROR_BAR_MARGIN`` below every finite bound.
    lift_off : LiftOff
        Where a tyre of the exact motion would have left the road (the springs are bilateral
        in the reference and in every engine: reported, not modelled).
    """

    scenario: str
    reference: NonlinearResponse
    comparisons: tuple[ResponseComparison, ...]
    linear_gap: float
    error_bar_ok: bool
    lift_off: LiftOff

    @property
    def verdict(self) -> Verdict:
        """PASS if every engine passes and the reference's error bar is small enough."""
        if not self.error_bar_ok:
            return Verdict.ERROR
        failed = [c.verdict for c in self.comparisons if c.verdict is not Verdict.PASS]
        return failed[0] if failed else Verdict.PASS

    def to_json(self) -> dict:
        return {"scenario": self.scenario, "verdict": self.verdict.value,
                "reference_error_bar": self.reference.worst_error_bar,
                "error_bar_ok": self.error_bar_ok, "linear_gap": self.linear_gap,
                "lift_off": self.lift_off.to_json(),
                "comparisons": [c.to_json() for c in self.comparisons]}


def _peak_gap(a: np.ndarray, b: np.ndarray) -> float:
    peak = np.max(np.abs(b), axis=0)
    gap = np.max(np.abs(a - b), axis=0)
    return float(np.max(np.divide(gap, peak, out=np.zeros_like(gap), where=peak > 0)))


def integrator_bound(engine, model: Model, response, omega_input: float,
                     smoothness) -> Tolerance:
    """The error model's bound on ``response`` (by ``engine``) against the nonlinear
    reference: the step's terms alone, at the engine's own highest frequency."""
    omega_max = 2 * math.pi * max(m.frequency_hz for m in modes(engine.matrices(model)).modes)
    tolerance = response_tolerance(response.source, response.integrator, response.dt,
                                   smoothness, omega_max, omega_input=omega_input, pitch=0.0)
    return dataclasses.replace(tolerance, reason=f"{tolerance.reason}; against the nonlinear "
                               "reference: no geometric floor")


def check_large_road(model: Model, scenario: Scenario, engines: Iterable) -> LargeRoadCheck:
    """Run every engine over ``scenario`` and judge it against the nonlinear reference.

    Parameters
    ----------
    model : Model
    scenario : Scenario
        A road (``LARGE_ROADS`` or any other).
    engines : iterable of Engine
        Each at its default integrator, at the vehicle's own step (``substeps.simulate``).
    """
    excitation = scenario.excitation(model)
    reference = respond(model, excitation, t_end=scenario.duration, dt=scenario.dt,
                        kinks=kink_times(scenario, model))
    exact = reference.response
    omega_input = input_scale(model, excitation, exact, scenario.smoothness).frequency
    comparisons = []
    for engine in engines:
        response = simulate(engine, model, excitation, t_end=scenario.duration, dt=scenario.dt)
        bound = integrator_bound(engine, model, response, omega_input, scenario.smoothness)
        comparisons.append(compare_responses(scenario.name, response, exact, bound))
    finite = [c.tolerance.value for c in comparisons if math.isfinite(c.tolerance.value)]
    ok = bool(reference.worst_error_bar * ERROR_BAR_MARGIN <= min(finite, default=math.inf))
    linear = linear_reference(reference_matrices(model), excitation, t_end=scenario.duration,
                              dt=scenario.dt, target=LINEAR_TARGET).response
    return LargeRoadCheck(scenario.name, reference, tuple(comparisons),
                          _peak_gap(linear.q, exact.q), ok,
                          lift_off(model, exact, reference.statics))
