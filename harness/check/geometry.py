"""The geometric floor of a time-response bound against the linear reference, computed.

The engines rotate and stretch along the elements' lines; the linear reference does not. An
engine's distance from the linear response therefore holds, besides its own step error, the
exact motion's distance from the linear one: the geometric floor. It is computed per road:

- **on the pitch axes** by perturbation (``harness.nonlinear.perturbation``): the exact
  equations' second- to fourth-order responses along the linear one, ``q2 + q3 + q4`` (``q2``
  vanishes there, ``q3`` is cubic in the road), peak-normalised, plus the forcings' hold
  error and an allowance for the higher orders (``REMAINDER_FACTOR`` times ``q4``). It costs
  a few evaluations of the symbolic derivatives along the motion and linear responses to
  them, hundredths of a second, where the exact motion costs DOP853 8-14 s on a random road;
- **off the pitch axes, or with given free lengths** (where the deformation method's matrices
  are not the exact linearisation, ``sources.paper_exact``) by the exact motion itself (DOP853
  alone: a floor needs a percent of itself, DOP853 at rtol 1e-12 gives eleven digits), whose
  distance from the linear one is first order in the road there (the preloads' geometric
  stiffness), which no perturbation about the deformation method's matrices and the described
  pose describes.

``python -m harness.check.geometry [vehicle] [scenario ...]`` prints, per scenario, the floor
by perturbation against the exact motion's departure, the off-axis method's floor and the old
fitted ``G theta^2``, with what each cost (the README's table).
"""

from __future__ import annotations

import dataclasses
import enum
import sys
import time

import numpy as np

from harness.analysis.response import Response
from harness.check.compare import compare_responses
from harness.check.error_model import GEOMETRIC_COEFFICIENT, input_scale
from harness.check.reference import FIRST_SUBSTEPS, reference
from harness.equations.matrices import Matrices
from harness.inputs.excitation import Excitation
from harness.model.description import Model
from harness.sources import paper_exact

__all__ = ["GEOMETRY_TARGET", "Floor", "FloorMethod", "exact_floor", "geometric_floor"]

#: How finely the linear reference is refined for a floor computed from the exact motion
#: [-, of the peak]: a floor is 1e-4 .. 1e-2 of the peak, so 1e-7 leaves it three digits, and
#: its own estimate is added to the floor.
GEOMETRY_TARGET = 1e-7


class FloorMethod(enum.Enum):
    """How a geometric floor was computed."""

    PERTURBATION = "perturbation"
    EXACT_MOTION = "exact motion"


@dataclasses.dataclass(frozen=True)
class Floor:
    """The geometric floor of one road.

    Parameters
    ----------
    value : float
        Peak-normalised [-], as ``compare_responses(...).worst`` of the linear response
        against the exact motion.
    method : FloorMethod
    seconds : float
        What computing it cost [CPU s].
    """

    value: float
    method: FloorMethod
    seconds: float


def exact_floor(model: Model, matrices: Matrices, excitation: Excitation, *, t_end: float,
                dt: float, kinks: tuple[float, ...], coarse: Response) -> float:
    """The exact motion's peak-normalised distance from the linear response refined to
    ``GEOMETRY_TARGET``, plus that refinement's own estimate [-] (DOP853 alone)."""
    from harness.nonlinear.integrate import exact_motion

    linear = reference(matrices, excitation, t_end=t_end, dt=dt, target=GEOMETRY_TARGET,
                       coarse=coarse)
    exact = exact_motion(model, excitation, linear.response.t, kinks=kinks)
    return compare_responses("geometry", linear.response, exact, None).worst + \
        linear.error_estimate


def geometric_floor(model: Model, matrices: Matrices, excitation: Excitation, *,
                    t_end: float, dt: float, kinks: tuple[float, ...],
                    coarse: Response) -> Floor:
    """The geometric floor of ``model`` on ``excitation`` (see the module for the method).

    Parameters
    ----------
    model, matrices, excitation
        The vehicle, its deformation-method matrices and the road.
    t_end, dt : float
        Duration and step of the judged grid [s].
    kinks : tuple of float
        Times [s] where the road or a derivative jumps (for the exact motion).
    coarse : Response
        The linear response at ``FIRST_SUBSTEPS`` on that grid: the perturbation needs it to
        a few digits only (its error enters ``q3`` relative, as ``3 x`` its own relative
        error, 5e-5 at most: below 2e-4 of the floor).
    """
    start = time.process_time()
    if paper_exact(model):
        from harness.nonlinear.perturbation import perturbation

        value = perturbation(model, matrices, excitation, coarse).floor
        return Floor(value, FloorMethod.PERTURBATION, time.process_time() - start)
    value = exact_floor(model, matrices, excitation, t_end=t_end, dt=dt, kinks=kinks,
                        coarse=coarse)
    return Floor(value, FloorMethod.EXACT_MOTION, time.process_time() - start)


#: Input samples per step of the linear response the validation measures the exact motion's
#: departure from: its hold error must stay below what the departure leaves beyond
#: ``q2 + q3 + q4``, so 2048 on the profiles (cheap to sample; on the C0 bump the error is
#: 3.6e-6 of the peak at the usual 128 samples, as large as ``q4``, and 2.2e-7 at 2048) and 64
#: on the random roads (thousands of cosines per sample; smooth at their 1 ms step, their hold
#: error 1e-8 of the peak at 16).
VALIDATION_SUBSTEPS = {"profile": 2048, "random road": 64}


def _row(model: Model, name: str) -> str:
    """One scenario's line of the validation table."""
    from harness.analysis.linear import exact_response
    from harness.equations.deformation import assemble
    from harness.inputs.scenarios import get_scenario
    from harness.nonlinear.integrate import exact_motion
    from harness.nonlinear.kinks import kink_times
    from harness.nonlinear.perturbation import perturbation

    scenario, matrices = get_scenario(name), assemble(model)
    excitation = scenario.excitation(model)
    kw = {"t_end": scenario.duration, "dt": scenario.dt}
    coarse = exact_response(matrices, excitation, substeps=FIRST_SUBSTEPS, **kw)
    start = time.process_time()
    found = perturbation(model, matrices, excitation, coarse)
    middle = time.process_time()
    kinks = kink_times(scenario, model)
    off_axis = exact_floor(model, matrices, excitation, kinks=kinks, coarse=coarse, **kw)
    end = time.process_time()
    fine = exact_response(matrices, excitation, substeps=VALIDATION_SUBSTEPS[
        "random road" if scenario.seed is not None else "profile"], **kw)
    motion = exact_motion(model, excitation, fine.t, kinks=kinks).q
    peak = np.max(np.abs(motion), axis=0)

    def normalised(gap: np.ndarray) -> float:
        return float(np.max(np.max(np.abs(gap), axis=0) / peak))
    exact = normalised(motion - fine.q)
    beyond = normalised(motion - fine.q - perturbation(model, matrices, excitation,
                                                         fine).difference)
    fourth = normalised(found.fourth)
    pitch = input_scale(model, excitation, coarse, scenario.smoothness).pitch
    return (f"| {name} | {normalised(found.second + found.third):.3e} | {fourth:.2e} | "
            f"{found.floor:.3e} | {exact:.3e} | {found.floor / exact:.3f} | "
            f"{beyond / fourth if fourth else 0.0:.2f} | {off_axis:.3e} | "
            f"{GEOMETRIC_COEFFICIENT * pitch ** 2:.2e} | {middle - start:.2f} | "
            f"{end - middle:.1f} |")


def main(argv: list[str]) -> None:
    """Print the validation table: ``[vehicle] [scenario ...]`` (default the half car and
    every shipped scenario but the convergence one)."""
    from harness.inputs.scenarios import CONVERGENCE_SCENARIO, scenario_names
    from harness.model.zoo import load_vehicle
    from harness.nonlinear.equations import derive
    from harness.nonlinear.perturbation import derivatives

    model = load_vehicle(*argv[:1])
    names = argv[1:] or [s for s in scenario_names() if s != CONVERGENCE_SCENARIO]
    start = time.process_time()
    derivatives(derive(model))
    print(f"{model.name}: deriving and compiling the equations and their derivatives "
          f"{time.process_time() - start:.1f} CPU s (once per process)")
    print("columns (peak-normalised): q2 + q3; q4; the perturbation floor; the exact "
          "motion's departure from the linear response at VALIDATION_SUBSTEPS; their ratio; "
          "what that departure leaves beyond q2 + q3 + q4, over q4; the floor as computed off "
          "the pitch axes (exact_floor: its linear response refined to GEOMETRY_TARGET, whose "
          "hold error it includes); the fitted G theta^2; CPU s of the perturbation and of "
          "exact_floor")
    print("| scenario | q2 + q3 | q4 | floor | exact | floor / exact | beyond / q4 | "
          "exact_floor | G theta^2 | perturbation CPU s | exact_floor CPU s |")
    print("|---|---|---|---|---|---|---|---|---|---|---|")
    for name in names:
        print(_row(model, name), flush=True)


if __name__ == "__main__":
    main(sys.argv[1:])
