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
from collections.abc import Mapping

from harness.analysis.linear import exact_response
from harness.analysis.response import Response
from harness.check.compare import ResponseComparison, compare_responses
from harness.check.error_model import InputScale, input_scale, response_tolerance
from harness.check.reference import FIRST_SUBSTEPS, REFERENCE_MARGIN, Reference, reference
from harness.check.tolerances import Tolerance
from harness.equations.matrices import Matrices
from harness.inputs.excitation import Excitation
from harness.inputs.roads import Smoothness
from harness.model.description import Model

__all__ = ["Judgement", "judge_responses"]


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


def judge_responses(name: str, model: Model, matrices: Matrices, excitation: Excitation, *,
                    smoothness: Smoothness, t_end: float, dt: float,
                    responses: Mapping[str, Response],
                    omega_max: Mapping[str, float], pairs: bool = True) -> Judgement:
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
        The responses to judge, by any label (an engine may appear with several integrators).
    omega_max : mapping of str to float
        Each engine's highest natural frequency, from its own matrices [rad/s], by source
        (a missing engine gets a NaN bound: its verdict is FAIL, never a bound borrowed from
        the assembler).
    pairs : bool
        Whether to compare each pair of responses too.
    """
    coarse = exact_response(matrices, excitation, t_end=t_end, dt=dt, substeps=FIRST_SUBSTEPS)
    scale = input_scale(model, excitation, coarse, smoothness)
    tolerances: dict[str, Tolerance] = {
        label: response_tolerance(r.source, r.integrator, dt, smoothness,
                                  omega_max.get(r.source, math.nan),
                                  omega_input=scale.frequency, pitch=scale.pitch)
        for label, r in responses.items()}
    bounds = [t.value for t in tolerances.values() if math.isfinite(t.value)]
    target = min(bounds, default=math.inf) / REFERENCE_MARGIN
    ref = reference(matrices, excitation, t_end=t_end, dt=dt, target=target, coarse=coarse)
    comparisons = tuple(compare_responses(name, r, ref.response, tolerances[label])
                        for label, r in responses.items())
    labels = list(responses) if pairs else []
    cross = tuple(compare_responses(name, responses[b], responses[a], None)
                  for i, a in enumerate(labels) for b in labels[i + 1:])
    return Judgement(ref, scale, comparisons, cross)
