"""Convergence studies: an engine's error against the exact solution over a ladder of steps."""

from __future__ import annotations

import dataclasses
import functools

import numpy as np

from harness.analysis.linear import exact_response
from harness.check.compare import compare_responses
from harness.engines import Engine
from harness.equations.deformation import assemble
from harness.inputs.excitation import Excitation
from harness.model.description import Model
from harness.sources import Source, respond

__all__ = ["DEFAULT_LADDER", "ConvergenceStudy", "observed_order", "study"]

#: Steps of the ladder [s]: each half the one before, so that every grid is a sub-grid of
#: the finest and the order is read off one factor of two at a time.
DEFAULT_LADDER = (4e-3, 2e-3, 1e-3, 5e-4, 2.5e-4)
#: Input samples per finest step for the reference: the first-order hold's error falls as
#: (h/substeps)^2. Measured: with 8 the RK4 study floors at 1.4e-7 (the reference's own
#: error); with 64 the reference stays below 3e-9, under every engine's finest error.
REFERENCE_SUBSTEPS = 64


@dataclasses.dataclass(frozen=True)
class ConvergenceStudy:
    """Errors of one engine and integrator over a ladder of steps.

    Parameters
    ----------
    source, integrator : str
    dts : tuple of float
        Steps [s], coarsest first.
    errors : tuple of float
        Largest peak-normalised coordinate error against the exact solution [-].
    order : float
        Observed order of accuracy: least-squares slope of log(error) over log(dt).
    local_orders : tuple of float
        ``log2(e(2h) / e(h))`` for each halving of the step.
    """

    scenario: str
    source: str
    integrator: str
    dts: tuple[float, ...]
    errors: tuple[float, ...]
    order: float
    local_orders: tuple[float, ...]

    def to_json(self) -> dict:
        return dataclasses.asdict(self)


def observed_order(dts, errors) -> float:
    """Least-squares slope of ``log(error)`` against ``log(dt)``."""
    slope, _ = np.polyfit(np.log(dts), np.log(errors), 1)
    return float(slope)


def study(model: Model, excitation: Excitation, *, scenario: str, source: Source | Engine,
          integrator: str, t_end: float, ladder: tuple[float, ...] = DEFAULT_LADDER
          ) -> ConvergenceStudy:
    """Run one engine and integrator over the ladder against the exact linear response.

    ``source`` is an engine's ``Source`` or any object satisfying ``Engine`` (a faulty one).
    """
    if isinstance(source, Source):
        name, simulate = source.value, functools.partial(respond, source)
    else:
        name, simulate = source.name, source.simulate
    finest = min(ladder)
    reference = exact_response(assemble(model), excitation, t_end=t_end, dt=finest,
                               substeps=REFERENCE_SUBSTEPS)
    errors = []
    for dt in ladder:
        stride = int(round(dt / finest))
        response = simulate(model, excitation, t_end=t_end, dt=dt, integrator=integrator)
        coarse_ref = dataclasses.replace(
            reference, t=reference.t[::stride], q=reference.q[::stride],
            qd=reference.qd[::stride], qdd=reference.qdd[::stride],
            u=reference.u[::stride], ud=reference.ud[::stride])
        errors.append(compare_responses(scenario, response, coarse_ref, None).worst)
    local = tuple(float(np.log2(errors[k] / errors[k + 1])) for k in range(len(errors) - 1))
    return ConvergenceStudy(scenario, name, integrator, tuple(ladder), tuple(errors),
                            observed_order(ladder, errors), local)
