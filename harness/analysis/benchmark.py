"""The cost of the exact response against scipy's ways to the same numbers, measured in one run.

Every way gets the same road as a table of samples (no road evaluation is timed; the solvers
look it up by linear interpolation, which is what the first-order hold assumes), and every way
is held to the same accuracy, measured against the exact response at 16 input samples per step:

- ``exact_response``: modal recursion of the first-order-hold discretisation;
- ``scipy.signal.lsim`` with ``interp=True``: the same discretisation, stepped state by state;
- ``scipy.integrate.solve_ivp`` (DOP853), its tolerance tightened by decades until its error is
  no larger than the exact response's.

The per-state cost is the time divided by the number of states (2n). Every way runs with one
BLAS thread, as every process of the nightly job does: on a shared 2-core machine a second
thread only waits for a core, and the small products of the exact response would pay for it.
"""

from __future__ import annotations

import dataclasses

import numpy as np
import scipy.signal
from scipy.integrate import solve_ivp
from threadpoolctl import threadpool_limits

from harness.analysis.linear import exact_response, state_space
from harness.equations.deformation import assemble
from harness.equations.scaling import best_time
from harness.inputs.excitation import Excitation, InputSample
from harness.inputs.scenarios import get_scenario
from harness.model.zoo import chain_model, load_vehicle
from harness.timing import Benchmark

__all__ = ["RESPONSE_TARGET_RATIO", "ResponseCost", "describe", "linear_modal_benchmark",
           "linear_response_benchmark", "response_cost", "response_costs"]

#: The exact response must cost at most this fraction of lsim and of solve_ivp (issue 16).
RESPONSE_TARGET_RATIO = 0.05
#: BLAS threads of every way (the nightly job's ``harness.nightly.workers.BLAS_THREADS``).
_BLAS_THREADS = 1
#: The road every way is given: a random road, 10 s sampled at the output step.
_SCENARIO, _T_END, _DT = "iso-d-10", 10.0, 1e-3


@dataclasses.dataclass(frozen=True)
class ResponseCost:
    """Times of the three ways on one model [s], and the accuracy they were held to.

    Parameters
    ----------
    model : str
    states : int
        Number of states 2n.
    exact, lsim : float
        Best wall time of each [s].
    ivp : float or None
        Best wall time of solve_ivp at equal accuracy [s]; None where it was not run (a
        256-mass chain takes minutes).
    error : float
        Largest relative error of the exact response against the 16-substep truth [-].
    ivp_rtol : float
        The solve_ivp tolerance that reached that error [-].
    """

    model: str
    states: int
    exact: float
    lsim: float
    ivp: float | None
    error: float
    ivp_rtol: float | None

    @property
    def per_state(self) -> float:
        """Exact response time per state [s]."""
        return self.exact / self.states


def _table(excitation: Excitation, t: np.ndarray) -> Excitation:
    """The road as a table: linear interpolation of samples taken once.

    Asked at the table's own times it gives its samples (what interpolation gives there,
    and what lsim is handed): no way pays for evaluating the road at its own grid.
    """
    sample = excitation(t)

    def function(times: np.ndarray) -> InputSample:
        if times.shape == t.shape and np.array_equal(times, t):
            return sample
        cols = [np.stack([np.interp(times, t, c) for c in a.T], axis=1)
                for a in (sample.u, sample.ud, sample.udd)]
        return InputSample(*cols)

    return Excitation(excitation.inputs, function, f"table of {excitation.description}")


def _error(q: np.ndarray, truth: np.ndarray) -> float:
    return float(np.abs(q - truth).max() / np.abs(truth).max())


def response_cost(model, *, repeat: int = 3, with_ivp: bool = True) -> ResponseCost:
    """Time the exact response, lsim and (``with_ivp``) solve_ivp on one model."""
    with threadpool_limits(_BLAS_THREADS):
        return _response_cost(model, repeat=repeat, with_ivp=with_ivp)


def _response_cost(model, *, repeat: int, with_ivp: bool) -> ResponseCost:
    mat = assemble(model)
    steps = round(_T_END / _DT)
    t = np.arange(steps + 1) * _DT
    fine = np.arange(16 * steps + 1) * (_DT / 16)
    road = get_scenario(_SCENARIO).excitation(model)
    table = _table(road, fine)  # exact at the fine samples; the truth sees the same road
    truth = exact_response(mat, table, t_end=_T_END, dt=_DT, substeps=16).q
    coarse = _table(road, t)
    error = _error(exact_response(mat, coarse, t_end=_T_END, dt=_DT).q, truth)
    system = state_space(mat)
    n = len(mat.coordinates)
    sample = coarse(t)
    w = np.hstack([sample.u, sample.ud])
    lti = scipy.signal.StateSpace(system.A, system.B, np.eye(2 * n)[:n], np.zeros((n, w.shape[1])))

    def ivp(rtol):
        def rhs(time_, x):
            return system.A @ x + system.B @ np.array([np.interp(time_, t, c) for c in w.T])
        sol = solve_ivp(rhs, (0.0, _T_END), np.zeros(2 * n), t_eval=t, rtol=rtol,
                        atol=rtol * 1e-6, method="DOP853")
        return sol.y[:n].T

    rtol = 1e-3
    while with_ivp and _error(ivp(rtol), truth) > error and rtol > 1e-12:
        rtol /= 10
    return ResponseCost(
        model.name, 2 * n,
        best_time(lambda: exact_response(mat, coarse, t_end=_T_END, dt=_DT), repeat),
        best_time(lambda: scipy.signal.lsim(lti, w, t, interp=True), 1),
        best_time(lambda: ivp(rtol), 1) if with_ivp else None, error, rtol if with_ivp else None)


def response_costs() -> tuple[ResponseCost, ResponseCost]:
    """The half car (n = 4, all three ways) and a 256-mass chain (exact and lsim), the exact
    response's time the best of 3 runs for both."""
    return (response_cost(load_vehicle()),
            response_cost(chain_model(256), with_ivp=False))


def describe(half: ResponseCost, chain: ResponseCost) -> str:
    """One line: the ratios against lsim and solve_ivp, and the per-state growth."""
    return (f"{half.model}: exact {half.exact:.3g} s, lsim {half.lsim:.3g} s (ratio "
            f"{half.exact / half.lsim:.3f}), solve_ivp rtol {half.ivp_rtol:.0e} {half.ivp:.3g} s "
            f"(ratio {half.exact / half.ivp:.2g}), FOH error {half.error:.1e}; {chain.model}: "
            f"exact {chain.exact:.3g} s, lsim {chain.lsim:.3g} s; per state {chain.per_state:.3g}"
            f" s vs {half.per_state:.3g} s ({chain.per_state / half.per_state:.2f}x)")


def linear_response_benchmark() -> Benchmark:
    """FOH-exact response vs scipy's solve_ivp (DOP853) at equal accuracy, 10 s at 1e-3 s.

    Fair by construction (``harness.analysis.benchmark.response_cost``): both get the road as
    one table of samples, solve_ivp looking it up by linear interpolation; its tolerance is
    tightened by decades until its error against the 16-substep truth is no larger than the
    exact response's. ``linear-modal`` holds the same response against ``scipy.signal.lsim``.
    """
    half = response_cost(load_vehicle())
    return Benchmark("linear-response", half.exact, half.ivp, RESPONSE_TARGET_RATIO,
                     f"{half.model}, iso-d-10 road as a table, 10 s at dt 1e-3: exact "
                     f"{half.exact:.3g} s (FOH error {half.error:.1e}) vs solve_ivp DOP853 rtol "
                     f"{half.ivp_rtol:.0e} {half.ivp:.3g} s at equal accuracy")


def linear_modal_benchmark() -> Benchmark:
    """The exact modal response against the faster of lsim and solve_ivp, and per state."""
    half, chain = response_costs()
    return Benchmark("linear-modal", half.exact, min(half.lsim, half.ivp), RESPONSE_TARGET_RATIO,
                     f"against the faster of lsim and solve_ivp; {describe(half, chain)}")
