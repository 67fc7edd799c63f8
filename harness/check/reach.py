"""What a response check can see: each parameter's effect on each scenario, and the smallest
error of it that the error model predicts an engine's response check detects.

A parameter error of relative size ``s`` moves the exact response of the true vehicle by its
*effect* (peak-normalised, ``harness.check.compare``), linear in ``s`` while ``s`` is small.
An engine's response check holds the engine's error against a bound of ``SAFETY_FACTOR``
predictions of the error model (``harness.check.error_model``), and the engine's own error can
cancel up to one prediction of the effect; so the check sees the error once its effect exceeds
``SAFETY_FACTOR + 1`` predictions, that is from the size::

    smallest = RESPONSE_TARGET * predicted / (DETECTION_FRACTION * effect at RESPONSE_TARGET)

on the scenario where the ratio is least. ``Effects.of(model)`` computes the effects once per
vehicle (one exact response per parameter and shipped scenario); ``Effects.reach`` says, for
one engine, integrator and step, where a parameter is best seen and from what size.
"""

from __future__ import annotations

import dataclasses
import math
import time
from collections.abc import Iterable, Mapping

from harness.analysis.linear import exact_response, modes
from harness.check.compare import compare_responses
from harness.check.error_model import SAFETY_FACTOR, InputScale, input_scale, response_tolerance
from harness.check.geometry import geometric_floor
from harness.equations.deformation import assemble
from harness.inputs.profiles import Smoothness
from harness.inputs.scenarios import Scenario, get_scenario, scenario_names
from harness.model.description import Model
from harness.sources import paper_exact

__all__ = ["DETECTION_FRACTION", "EFFECT_SUBSTEPS", "RESPONSE_TARGET", "Effects", "Reach",
           "ScenarioEffects", "scenario_effects"]

#: The parameter error a response check should catch every parameter at [-]: a 0.1 % error in
#: one spring, damper, mass or length of an engine's model.
RESPONSE_TARGET = 1e-3
#: The engine's predicted error must stay below this fraction of the fault's effect: the bound
#: is ``SAFETY_FACTOR`` (3) times the prediction, and the engine's own error can cancel up to one
#: prediction of the effect, so 3 + 1 predictions must fit inside the effect.
DETECTION_FRACTION = 1.0 / (SAFETY_FACTOR + 1.0)
#: Input samples per output step of the exact responses the effects are read from: the hold
#: error, (dt / 8)^2, cancels between the true and the altered vehicle's responses, which are
#: sampled alike; the effect is a difference of 1e-5 .. 1e-3 of the peak.
EFFECT_SUBSTEPS = 8


@dataclasses.dataclass(frozen=True)
class ScenarioEffects:
    """One scenario: its input's scale and every parameter's effect at ``RESPONSE_TARGET``.

    Parameters
    ----------
    scenario : str
    dt : float
        The scenario's grid [s].
    smoothness : Smoothness
    scale : InputScale
    effects : mapping of str to float
        Per parameter, the peak-normalised change of the exact response when the parameter
        is ``1 + RESPONSE_TARGET`` times its value [-].
    """

    scenario: str
    dt: float
    smoothness: Smoothness
    scale: InputScale
    effects: Mapping[str, float]


@dataclasses.dataclass(frozen=True)
class Reach:
    """Where one engine's response checks see one parameter best, and from what size.

    Parameters
    ----------
    parameter, source, integrator : str
    step : float
        The engine's step ``dt / k`` on that scenario [s].
    scenario : str
        The scenario where the ratio predicted / effect is least ("" if none was given).
    predicted : float
        The error model's prediction of the engine's error there (its bound / 3) [-].
    effect : float
        The parameter's effect there at ``RESPONSE_TARGET`` [-].
    """

    parameter: str
    source: str
    integrator: str
    step: float
    scenario: str
    predicted: float
    effect: float

    @property
    def smallest(self) -> float:
        """The smallest relative error predicted detected [-] (inf: no scenario sees it)."""
        if not (self.effect > 0 and math.isfinite(self.predicted)):
            return math.inf
        return RESPONSE_TARGET * self.predicted / (DETECTION_FRACTION * self.effect)

    @property
    def reached(self) -> bool:
        """Whether a response check is predicted to see ``RESPONSE_TARGET``."""
        return bool(self.smallest <= RESPONSE_TARGET)

    def text(self) -> str:
        where = (f"{self.scenario}: predicted error {self.predicted:.2g} at "
                 f"{self.step:.3g} s vs effect {self.effect:.2g} at {RESPONSE_TARGET:g}"
                 if self.scenario else "no scenario")
        return f"{self.parameter} from {self.smallest:.2g} ({where})"

    def to_json(self) -> dict:
        return {**dataclasses.asdict(self), "smallest": float(self.smallest),
                "reached": bool(self.reached)}


def scenario_effects(model: Model, scenario: Scenario) -> ScenarioEffects:
    """Every parameter's effect on ``scenario`` at ``RESPONSE_TARGET``: the peak-normalised
    distance of the altered vehicle's exact linear response from the true one's."""
    true = assemble(model)
    excitation = scenario.excitation(model)
    kw = {"t_end": scenario.duration, "dt": scenario.dt, "substeps": EFFECT_SUBSTEPS}
    ref = exact_response(true, excitation, **kw)
    effects = {p: compare_responses(scenario.name, exact_response(assemble(model.with_values(
        {p: model.values[p] * (1 + RESPONSE_TARGET)})), excitation, **kw), ref, None).worst
        for p in model.parameters}
    return ScenarioEffects(scenario.name, scenario.dt, scenario.smoothness,
                           _scale(model, true, excitation, ref, scenario), effects)


def _scale(model: Model, matrices, excitation, ref, scenario: Scenario) -> InputScale:
    """The input's scale with the geometric floor the judged bound will have: on the pitch
    axes the perturbation's (``harness.check.geometry``: a fraction of a second); where the
    deformation method is not exact (``sources.paper_exact``) the fitted ``G theta^2`` stands in
    for the exact motion's floor, which would cost DOP853 per scenario here (the judged bound
    still computes it)."""
    scale = input_scale(model, excitation, ref, scenario.smoothness)
    if not paper_exact(model):
        return scale
    floor = geometric_floor(model, matrices, excitation, t_end=scenario.duration,
                            dt=scenario.dt, kinks=(), coarse=ref)
    return dataclasses.replace(scale, geometry=floor.value,
                               geometry_method=floor.method.value)


@dataclasses.dataclass(frozen=True)
class Effects:
    """Every parameter's effect on every shipped scenario of one vehicle.

    Parameters
    ----------
    vehicle : str
    parameters : tuple of str
    omega_max : float
        The true vehicle's highest natural frequency [rad/s].
    scenarios : tuple of ScenarioEffects
        In registry order.
    seconds : float
        What computing them cost [s].
    """

    vehicle: str
    parameters: tuple[str, ...]
    omega_max: float
    scenarios: tuple[ScenarioEffects, ...]
    seconds: float

    @classmethod
    def of(cls, model: Model) -> Effects:
        """The effects on ``model``: one exact response per parameter and scenario."""
        start = time.perf_counter()
        omega = 2 * math.pi * max(m.frequency_hz for m in modes(assemble(model)).modes)
        rows = tuple(scenario_effects(model, get_scenario(name)) for name in scenario_names())
        return cls(model.name, tuple(model.parameters), omega, rows,
                   time.perf_counter() - start)

    def reach(self, source: str, integrator: str, parameter: str, *, substeps: int,
              scenarios: Iterable[str] | None = None) -> Reach:
        """Where ``parameter`` is best seen by ``source``'s ``integrator`` at ``dt / substeps``.

        Parameters
        ----------
        source, integrator, parameter : str
        substeps : int
            The engine's k [-].
        scenarios : iterable of str, optional
            The scenarios whose response checks run (default: every shipped one).
        """
        wanted = None if scenarios is None else set(scenarios)
        rows = []
        for s in self.scenarios:
            if wanted is not None and s.scenario not in wanted:
                continue
            step = s.dt / substeps
            predicted = response_tolerance(
                source, integrator, step, s.smoothness, self.omega_max,
                omega_input=s.scale.frequency, pitch=s.scale.pitch,
                geometry=s.scale.geometry).value / SAFETY_FACTOR
            effect = s.effects[parameter]
            ratio = predicted / effect if effect > 0 and math.isfinite(predicted) else math.inf
            rows.append((ratio, Reach(parameter, source, integrator, step, s.scenario,
                                      predicted, effect)))
        if not rows:
            return Reach(parameter, source, integrator, math.nan, "", math.nan, 0.0)
        return min(rows, key=lambda r: r[0])[1]

    def to_json(self) -> dict:
        return {"vehicle": self.vehicle, "omega_max_rad_s": self.omega_max,
                "seconds": self.seconds,
                "scenarios": [{"scenario": s.scenario, "dt": s.dt,
                               "smoothness": s.smoothness.name, "scale": s.scale.to_json(),
                               "effects": dict(s.effects)} for s in self.scenarios]}
