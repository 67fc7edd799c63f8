"""Which parameter errors a response check against the exact nonlinear motion catches.

Against the linear reference a rough road can hide every parameter: the geometric floor that
covers the engines' rotations there (``harness.check.geometry``) can exceed every
parameter's effect at 1e-3 (``iso-d-10``'s does, README). Against the exact nonlinear
motion of the same geometry (``harness.nonlinear``) there is no such floor: each engine is held
by the error model's integrator terms alone (``large_roads.integrator_bound``), so a parameter
error is caught once its effect exceeds that bound beside the engine's own error.

For one scenario, each engine runs once as shipped (it must pass) and once per parameter fault
of relative size ``size`` inside it (``faults.FaultyEngine``); a fault is caught when the
faulty engine's error exceeds the bound. For a fault that is not caught the row says why: the
parameter's effect (the exact linear responses of the true and the altered vehicle, as
``reach.scenario_effects`` computes it; the linear and nonlinear effects differ by the
geometric gap's share of the effect, second order in the road's amplitude) against
the error model's prediction, and the smallest error the check would catch
(``reach.Reach.smallest``). A miss the error model predicts is explained; a miss it does not
predict fails the study.
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Callable, Iterable

from harness.check.compare import Verdict, compare_responses
from harness.check.error_model import SAFETY_FACTOR, input_scale
from harness.check.faults import FaultKind, FaultyEngine, catalogue
from harness.check.large_roads import ERROR_BAR_MARGIN, integrator_bound
from harness.check.reach import RESPONSE_TARGET, Reach, scenario_effects
from harness.check.substeps import simulate
from harness.check.tolerances import Tolerance
from harness.inputs.scenarios import Scenario
from harness.model.description import Model
from harness.nonlinear.integrate import respond
from harness.nonlinear.kinks import kink_times

__all__ = ["EngineDetection", "ExactDetection", "ParameterDetection", "detect"]


@dataclasses.dataclass(frozen=True)
class ParameterDetection:
    """One parameter error inside one engine, against the exact nonlinear motion.

    Parameters
    ----------
    parameter : str
    size : float
        The relative error made inside the engine [-].
    error : float
        The faulty engine's peak-normalised error against the exact motion [-].
    reach : Reach
        The error model's prediction (its bound / ``SAFETY_FACTOR``) against the parameter's
        effect at ``RESPONSE_TARGET``, and the smallest error predicted caught.
    """

    parameter: str
    size: float
    error: float
    reach: Reach

    @property
    def bound(self) -> float:
        """The response check's bound [-]."""
        return self.reach.predicted * SAFETY_FACTOR

    @property
    def caught(self) -> bool:
        return bool(self.error > self.bound)

    @property
    def explained(self) -> bool:
        """Caught, or missed where the error model predicts the miss (it predicts a catch
        from ``reach.smallest`` on)."""
        return self.caught or bool(self.reach.smallest > self.size)

    def why(self) -> str:
        """"" if caught, else the numbers that say why not."""
        if self.caught:
            return ""
        return (f"effect {self.reach.effect:.2g} at {RESPONSE_TARGET:g} against the bound "
                f"{self.bound:.2g} ({SAFETY_FACTOR:g} predictions of {self.reach.predicted:.2g}"
                f"): caught from {self.reach.smallest:.2g}"
                + ("" if self.explained else "; the error model predicted a catch"))

    def to_json(self) -> dict:
        return {"parameter": self.parameter, "size": self.size, "error": self.error,
                "bound": self.bound,
                "caught": self.caught, "explained": self.explained, "why": self.why(),
                "reach": self.reach.to_json()}


@dataclasses.dataclass(frozen=True)
class EngineDetection:
    """One engine on one scenario: as shipped, and with each parameter error inside it.

    Parameters
    ----------
    source, integrator : str
    step : float
        The engine's own step [s].
    error : float
        The shipped engine's error against the exact motion [-].
    tolerance : Tolerance
        The integrator-only bound.
    rows : tuple of ParameterDetection
    """

    source: str
    integrator: str
    step: float
    error: float
    tolerance: Tolerance
    rows: tuple[ParameterDetection, ...]

    @property
    def missed(self) -> tuple[str, ...]:
        return tuple(r.parameter for r in self.rows if not r.caught)

    @property
    def verdict(self) -> Verdict:
        """PASS: the shipped engine within its bound and every miss predicted."""
        ok = self.error <= self.tolerance.value and all(r.explained for r in self.rows)
        return Verdict.PASS if ok else Verdict.FAIL

    def to_json(self) -> dict:
        return {"source": self.source, "integrator": self.integrator, "step": self.step,
                "error": self.error, "bound": self.tolerance.value,
                "reason": self.tolerance.reason, "verdict": self.verdict.value,
                "missed": list(self.missed), "rows": [r.to_json() for r in self.rows]}


@dataclasses.dataclass(frozen=True)
class ExactDetection:
    """Every engine's detection of parameter errors on one scenario.

    Parameters
    ----------
    vehicle, scenario : str
    size : float
        The relative parameter error [-].
    error_bar : float
        The exact reference's own error bar (DOP853 against Radau) [-].
    engines : tuple of EngineDetection
    """

    vehicle: str
    scenario: str
    size: float
    error_bar: float
    engines: tuple[EngineDetection, ...]

    @property
    def error_bar_ok(self) -> bool:
        """The error bar ``ERROR_BAR_MARGIN`` below every bound it serves."""
        tightest = min((e.tolerance.value for e in self.engines), default=math.inf)
        return bool(self.error_bar * ERROR_BAR_MARGIN <= tightest)

    @property
    def verdict(self) -> Verdict:
        if not self.error_bar_ok:
            return Verdict.ERROR
        failed = [e.verdict for e in self.engines if e.verdict is not Verdict.PASS]
        return failed[0] if failed else Verdict.PASS

    def to_json(self) -> dict:
        return {"vehicle": self.vehicle, "scenario": self.scenario, "size": self.size,
                "verdict": self.verdict.value, "error_bar": self.error_bar,
                "error_bar_ok": self.error_bar_ok,
                "engines": [e.to_json() for e in self.engines]}

    def text(self) -> list[str]:
        """The table: per engine its own error and bound, then each parameter's row."""
        lines = [f"{self.vehicle} on {self.scenario}, parameters x (1 + {self.size:g}), against "
                 f"the exact nonlinear motion (error bar {self.error_bar:.1e}): "
                 f"{self.verdict.value}"]
        for e in self.engines:
            lines.append(f"  {e.source} {e.integrator} at {e.step:.3g} s: error {e.error:.2e}, "
                         f"bound {e.tolerance.value:.2e}; caught {len(e.rows) - len(e.missed)}"
                         f" of {len(e.rows)}: {e.verdict.value}")
            lines += [f"    {r.parameter:<6} error {r.error:.2e}  "
                      f"{'caught' if r.caught else 'missed: ' + r.why()}" for r in e.rows]
        return lines


def detect(model: Model, scenario: Scenario, engines: Iterable, *,
           size: float = RESPONSE_TARGET,
           progress: Callable[[str], None] = lambda _: None) -> ExactDetection:
    """Each engine in ``engines``, as shipped and with each parameter of ``model`` off by
    ``size`` [-] inside it, over ``scenario`` against the exact nonlinear motion (both of its
    integrators, for the error bar)."""
    excitation = scenario.excitation(model)
    reference = respond(model, excitation, t_end=scenario.duration, dt=scenario.dt,
                        kinks=kink_times(scenario, model))
    exact = reference.response
    omega_input = input_scale(model, excitation, exact, scenario.smoothness).frequency
    effects = scenario_effects(model, scenario).effects
    faults = [f for f in catalogue(model, parameter_size=size) if f.kind is FaultKind.PARAMETER]
    results = []
    for engine in engines:
        progress(engine.name)
        shipped = simulate(engine, model, excitation, t_end=scenario.duration, dt=scenario.dt)
        tolerance = integrator_bound(engine, model, shipped, omega_input, scenario.smoothness)
        own = compare_responses(scenario.name, shipped, exact, tolerance).worst
        rows = []
        for fault in faults:
            faulty = simulate(FaultyEngine(engine, fault), model, excitation,
                              t_end=scenario.duration, dt=scenario.dt)
            error = compare_responses(scenario.name, faulty, exact, tolerance).worst
            reach = Reach(fault.name, engine.name, shipped.integrator, shipped.dt,
                          scenario.name, tolerance.value / SAFETY_FACTOR, effects[fault.name])
            rows.append(ParameterDetection(fault.name, size, error, reach))
        results.append(EngineDetection(engine.name, shipped.integrator, shipped.dt, own,
                                       tolerance, tuple(rows)))
    return ExactDetection(model.name, scenario.name, size, reference.worst_error_bar,
                          tuple(results))
