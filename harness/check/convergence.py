"""Convergence studies: an engine's error against the exact solution over a ladder of steps."""

from __future__ import annotations

import dataclasses
import functools
import math
import time

import numpy as np

from harness.analysis.linear import exact_response
from harness.analysis.response import Response
from harness.check.compare import Verdict, compare_responses
from harness.check.tolerances import CONVERGENCE_REFERENCE_SUBSTEPS, OrderRange
from harness.engines import Engine
from harness.inputs.excitation import Excitation
from harness.model.description import Model
from harness.sources import Source, paper_exact, reference_matrices, respond

__all__ = ["DEFAULT_LADDER", "WORK_PRECISION_RUNGS", "WORK_PRECISION_SCENARIO", "WORK_REPEATS",
           "WORK_REPEAT_BELOW", "ConvergenceCheck", "ConvergenceStudy", "check_order", "every",
           "ladder_reference", "observed_order", "study", "work_precision_reference"]

#: Steps of the ladder [s]: each half the one before, so that every grid is a sub-grid of
#: the finest and the order is read off one factor of two at a time.
DEFAULT_LADDER = (4e-3, 2e-3, 1e-3, 5e-4, 2.5e-4)


#: The bump of the work-precision diagrams beside the smooth convergence scenario: the shipped
#: half-sine (u' jumps at its ends), where every integrator drops to about first order.
WORK_PRECISION_SCENARIO = "bump-10"
#: Its rungs: the coarsest of each engine's convergence ladder, where the CPU time is cheap
#: (the steps 4, 2 and 1 ms cost 1.75 / 7.75 of the full five-rung ladder of the smooth study).
WORK_PRECISION_RUNGS = 3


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
    seconds : tuple of float
        CPU time of each step's simulation [s] (``time.process_time``: this process, its one
        BLAS thread), the best of up to ``WORK_REPEATS`` runs where one is cheaper than
        ``WORK_REPEAT_BELOW``; the work-precision diagrams read it.
    """

    scenario: str
    source: str
    integrator: str
    dts: tuple[float, ...]
    errors: tuple[float, ...]
    order: float
    local_orders: tuple[float, ...]
    seconds: tuple[float, ...] = ()

    def cpu_for(self, error: float) -> tuple[float, bool]:
        """The CPU time [s] for a peak-normalised ``error`` [-], read off the least-squares
        line of log(seconds) over log(error), and whether that is an extrapolation beyond the
        errors measured (NaN where fewer than two points are usable)."""
        pairs = [(e, s) for e, s in zip(self.errors, self.seconds, strict=False)
                 if e > 0 and s > 0 and math.isfinite(e) and math.isfinite(s)]
        if len(pairs) < 2:
            return math.nan, True
        e, s = np.log([p[0] for p in pairs]), np.log([p[1] for p in pairs])
        slope, offset = np.polyfit(e, s, 1)
        outside = not (min(e) <= math.log(error) <= max(e))
        return float(math.exp(offset + slope * math.log(error))), outside

    def to_json(self) -> dict:
        return dataclasses.asdict(self)


def observed_order(dts, errors) -> float:
    """Least-squares slope of ``log(error)`` against ``log(dt)``."""
    slope, _ = np.polyfit(np.log(dts), np.log(errors), 1)
    return float(slope)


#: Runs of one step's simulation at most, for its CPU time: timings on a shared machine are
#: noisy, and the cheap points (the coarse steps) are the noisiest relative to themselves.
WORK_REPEATS = 3
#: Repeat a simulation for its CPU time only when one run is cheaper than this [s]: the
#: expensive points are timed once, so the repeats add at most 2 x 0.05 s per point.
WORK_REPEAT_BELOW = 0.05


#: The last reference computed by ``ladder_reference``: (model, excitation, t_end, dt) and it.
_LAST: list = []


def ladder_reference(model: Model, excitation: Excitation, *, t_end: float, dt: float
                     ) -> Response:
    """The exact response at ``CONVERGENCE_REFERENCE_SUBSTEPS`` on the finest step ``dt`` [s]
    (the exact nonlinear motion for a vehicle whose points leave the pitch axes).

    Every study of one run shares it: the last one is kept and given again for the same
    model and excitation objects (identity, not equality: nothing else is assumed about them),
    duration and step.
    """
    key = (model, excitation, float(t_end), float(dt))
    if _LAST:
        (kept_model, kept_excitation, *grid), kept = _LAST
        if kept_model is model and kept_excitation is excitation and grid == [*key[2:]]:
            return kept
    if paper_exact(model):
        response = exact_response(reference_matrices(model), excitation, t_end=t_end, dt=dt,
                                  substeps=CONVERGENCE_REFERENCE_SUBSTEPS)
    else:  # off the pitch axes the linear response leaves the motion at first order in the
        # road's amplitude, above the finest steps' errors: the orders are measured on it
        from harness.nonlinear.integrate import exact_motion

        response = exact_motion(model, excitation, np.arange(round(t_end / dt) + 1) * dt)
    _LAST[:] = [key, response]
    return response


def work_precision_reference(model: Model, excitation: Excitation, *, t_end: float, dt: float,
                             kinks: tuple[float, ...] = ()) -> Response:
    """The exact nonlinear motion on the grid ``dt`` [s] (DOP853): on the 50 mm bump the
    engines' geometric nonlinearity (about 1e-4 of the peak) would stand above the finer
    rungs' step errors against the linear response, so the diagram measures the step alone
    against the motion of the engines' own geometry."""
    from harness.nonlinear.integrate import exact_motion

    return exact_motion(model, excitation, np.arange(round(t_end / dt) + 1) * dt, kinks=kinks)


def study(model: Model, excitation: Excitation, *, scenario: str, source: Source | Engine,
          integrator: str, t_end: float, ladder: tuple[float, ...] = DEFAULT_LADDER,
          reference: Response | None = None) -> ConvergenceStudy:
    """Run one engine and integrator over the ladder against the exact linear response.

    ``source`` is an engine's ``Source`` or any object satisfying ``Engine`` (a faulty one).
    ``reference`` is the exact response on the ladder's finest step (default:
    ``ladder_reference``, shared by the studies of one model and excitation).
    """
    if isinstance(source, Source):
        name, simulate = source.value, functools.partial(respond, source)
    else:
        name, simulate = source.name, source.simulate
    finest = min(ladder)
    if reference is None:
        reference = ladder_reference(model, excitation, t_end=t_end, dt=finest)
    errors, seconds = [], []
    for dt in ladder:
        stride = int(round(dt / finest))
        response, cpu = _timed(lambda dt=dt: simulate(model, excitation, t_end=t_end, dt=dt,
                                                      integrator=integrator))
        seconds.append(cpu)
        errors.append(compare_responses(scenario, response, every(reference, stride),
                                        None).worst)
    local = tuple(float(np.log2(errors[k] / errors[k + 1])) for k in range(len(errors) - 1))
    return ConvergenceStudy(scenario, name, integrator, tuple(ladder), tuple(errors),
                            observed_order(ladder, errors), local, tuple(seconds))


def every(response: Response, stride: int) -> Response:
    """``response`` on every ``stride``-th sample of its grid (a positive whole number: the
    ladders' steps are whole multiples of their finest)."""
    if not (isinstance(stride, int) and stride >= 1):
        raise ValueError(f"stride {stride!r}: a positive whole number of samples")
    return dataclasses.replace(response, **{f: getattr(response, f)[::stride]
                                            for f in ("t", "q", "qd", "qdd", "u", "ud")})


def _timed(run):
    """``run()``'s result and its CPU time [s], the best of up to ``WORK_REPEATS`` runs where
    one costs less than ``WORK_REPEAT_BELOW``."""
    start = time.process_time()
    result = run()
    best = time.process_time() - start
    for _ in range(WORK_REPEATS - 1):
        if best >= WORK_REPEAT_BELOW:
            break
        start = time.process_time()
        run()
        best = min(best, time.process_time() - start)
    return result, best


@dataclasses.dataclass(frozen=True)
class ConvergenceCheck:
    """Whether a study's observed order lies in the range its integrator must show.

    Parameters
    ----------
    source, integrator : str
    order : float
        The observed order [-].
    expected : OrderRange
    verdict : Verdict
    """

    source: str
    integrator: str
    order: float
    expected: OrderRange
    verdict: Verdict

    def to_json(self) -> dict:
        return {"source": self.source, "integrator": self.integrator, "order": self.order,
                "expected": self.expected.to_json(), "verdict": self.verdict.value}


def check_order(result: ConvergenceStudy, expected: OrderRange) -> ConvergenceCheck:
    """PASS when ``expected.low <= result.order <= expected.high``."""
    ok = expected.low <= result.order <= expected.high
    return ConvergenceCheck(result.source, result.integrator, result.order, expected,
                            Verdict.PASS if ok else Verdict.FAIL)
