"""Judging engine responses to one road input: reference, tolerances, comparisons.

Given each engine's response and the highest natural frequency of its own model, this builds
the exact reference as accurately as the tightest tolerance needs (``harness.check.reference``),
the tolerance of each engine from the error model (``harness.check.error_model``), and the
comparisons: each engine against the reference (with its verdict) and each pair of engines
(informative).
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Iterable, Mapping

from harness.analysis.linear import exact_response
from harness.analysis.response import Response
from harness.check.compare import ResponseComparison, compare_responses
from harness.check.error_model import InputScale, input_scale, response_tolerance
from harness.check.geometry import GEOMETRY_TARGET, geometric_floor
from harness.check.reference import FIRST_SUBSTEPS, REFERENCE_MARGIN, Reference, reference
from harness.check.tolerances import Tolerance
from harness.equations.matrices import Matrices
from harness.inputs.excitation import Excitation
from harness.inputs.profiles import Smoothness
from harness.model.description import Model

__all__ = ["GEOMETRY_TARGET", "Judgement", "ScenarioReference", "judge_responses",
           "scenario_reference"]

@dataclasses.dataclass(frozen=True)
class Judgement:
    """The reference and the comparisons of one scenario.

    Parameters
    ----------
    reference : Reference
    scale : InputScale
    comparisons : tuple of ResponseComparison
        Each engine against the reference, in the order of the responses given.
    cross : tuple of ResponseComparison
        Each pair of engines (informative: no tolerance).
    """

    reference: Reference
    scale: InputScale
    comparisons: tuple[ResponseComparison, ...]
    cross: tuple[ResponseComparison, ...]


@dataclasses.dataclass(frozen=True)
class ScenarioReference:
    """The exact response to one road input, and the input's scale that bounds are made from.

    Parameters
    ----------
    reference : Reference
    scale : InputScale
    dt : float
        The grid responses are judged on [s] (an engine may step finer, at ``dt / k``:
        ``harness.check.substeps``).
    """

    reference: Reference
    scale: InputScale
    dt: float

    @property
    def response(self) -> Response:
        return self.reference.response

    def bound(self, source: str, integrator: str, step: float, omega_max: float) -> Tolerance:
        """The bound on an engine and integrator stepping at ``step`` [s], at ``omega_max``
        [rad/s]."""
        return _bound(source, integrator, step, self.scale, omega_max)

    def tolerance(self, response: Response, omega_max: float) -> Tolerance:
        """The bound on ``response`` (its source, integrator and the step it reports) at
        ``omega_max`` [rad/s]."""
        return _bound(response.source, response.integrator, response.dt, self.scale, omega_max)


def _bound(source: str, integrator: str, dt: float, scale: InputScale,
           omega_max: float) -> Tolerance:
    return response_tolerance(source, integrator, dt, scale.smoothness, omega_max,
                              omega_input=scale.frequency, pitch=scale.pitch,
                              geometry=scale.geometry)


def scenario_reference(model: Model, matrices: Matrices, excitation: Excitation, *,
                       smoothness: Smoothness, t_end: float, dt: float,
                       bounds: Iterable[tuple[str, str, float]],
                       kinks: tuple[float, ...] = ()) -> ScenarioReference:
    """The exact reference, accurate to ``REFERENCE_MARGIN`` below the tightest bound it serves.

    Parameters
    ----------
    model, matrices, excitation, smoothness, t_end, dt
        As for ``judge_responses``.
    bounds : iterable of (source, integrator, step, omega_max)
        The engines and integrators it will judge, each with the step it integrates at [s]
        (``dt``, or ``dt / k`` of ``harness.check.substeps``) and its highest natural
        frequency [rad/s].
    kinks : tuple of float
        Times [s] where the road or a derivative jumps (for the exact motion of a vehicle
        whose points leave the pitch axes).

    The geometric floor is computed (``harness.check.geometry``): by perturbation where the
    deformation method's matrices are exact (``sources.paper_exact``), from the exact motion
    elsewhere.
    """
    coarse = exact_response(matrices, excitation, t_end=t_end, dt=dt, substeps=FIRST_SUBSTEPS)
    floor = geometric_floor(model, matrices, excitation, t_end=t_end, dt=dt, kinks=kinks,
                            coarse=coarse)
    scale = dataclasses.replace(input_scale(model, excitation, coarse, smoothness),
                                geometry=floor.value, geometry_method=floor.method.value)
    values = [_bound(source, integrator, step, scale, omega).value
              for source, integrator, step, omega in bounds]
    target = min((v for v in values if math.isfinite(v)), default=math.inf) / REFERENCE_MARGIN
    ref = reference(matrices, excitation, t_end=t_end, dt=dt, target=target, coarse=coarse)
    return ScenarioReference(ref, scale, dt)


def judge_responses(name: str, model: Model, matrices: Matrices, excitation: Excitation, *,
                    smoothness: Smoothness, t_end: float, dt: float,
                    responses: Mapping[str, Response],
                    omega_max: Mapping[str, float], pairs: bool = True,
                    kinks: tuple[float, ...] = ()) -> Judgement:
    """Compare every engine's response with the exact one, each within its own bound.

    Parameters
    ----------
    name : str
        The scenario, for the results.
    model : Model
    matrices : Matrices
        The assembler's (the reference's).
    excitation : Excitation
    smoothness : Smoothness
        Of the road input.
    t_end, dt : float
        Duration and step [s].
    responses : mapping of str to Response
        The responses to judge, by any label (an engine may appear with several integrators),
        each on the grid ``dt`` and at its engine's step (``harness.check.substeps.simulate``).
    omega_max : mapping of str to float
        Each engine's highest natural frequency, from its own matrices [rad/s], by source
        (a missing engine gets a NaN bound: its verdict is FAIL, never a bound borrowed from
        the assembler).
    pairs : bool
        Whether to compare each pair of responses too.
    kinks : tuple of float
        As for ``scenario_reference``.
    """
    omegas = {label: omega_max.get(r.source, math.nan) for label, r in responses.items()}
    ref = scenario_reference(model, matrices, excitation, smoothness=smoothness, t_end=t_end,
                             dt=dt, bounds=[(r.source, r.integrator, r.dt, omegas[label])
                                            for label, r in responses.items()], kinks=kinks)
    comparisons = tuple(compare_responses(name, r, ref.response,
                                          ref.tolerance(r, omegas[label]))
                        for label, r in responses.items())
    labels = list(responses) if pairs else []
    cross = tuple(compare_responses(name, responses[b], responses[a], None)
                  for i, a in enumerate(labels) for b in labels[i + 1:])
    return Judgement(ref.reference, ref.scale, comparisons, cross)
