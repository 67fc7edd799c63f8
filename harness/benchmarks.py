"""The benchmark suite behind ``crosscheck bench``: each number pair is measured in one run."""

from __future__ import annotations

import time

import numpy as np
from scipy.integrate import solve_ivp

from harness.analysis.linear import exact_response, state_space
from harness.analysis.response import Response
from harness.bench import Benchmark
from harness.check.compare import compare_responses
from harness.equations.deformation import assemble
from harness.equations.scaling import assemble_benchmark
from harness.errors import BadInput
from harness.model.description import load_vehicle
from harness.sources import Source, engine_module

__all__ = ["BENCHMARKS", "linear_response_benchmark", "run_benchmarks"]

#: The exact response must beat solve_ivp by this factor at equal accuracy (issue target).
LINEAR_TARGET_RATIO = 0.1


def _best(action, repeat: int = 5) -> float:
    best = float("inf")
    for _ in range(repeat):
        start = time.perf_counter()
        action()
        best = min(best, time.perf_counter() - start)
    return best


def linear_response_benchmark() -> Benchmark:
    """FOH-exact response vs scipy's solve_ivp (DOP853) at equal accuracy, 10 s at 1e-3 s.

    Accuracy of each is measured against the FOH response at 16 input samples per step;
    solve_ivp's tolerance is tightened by decades until its error is no larger than FOH's.
    """
    from harness.inputs.scenarios import get_scenario

    model = load_vehicle()
    mat = assemble(model)
    scenario = get_scenario("pothole-15")
    exc = scenario.excitation(model)
    t_end, dt = 10.0, 1e-3
    truth = exact_response(mat, exc, t_end=t_end, dt=dt, substeps=16)
    foh = exact_response(mat, exc, t_end=t_end, dt=dt)
    target = compare_responses("bench", foh, truth, None).worst
    ss = state_space(mat)
    t = truth.t
    # the solver sees the same exact road, evaluated where it asks
    def rhs(time_, x):
        s = exc(np.array([time_]))
        return ss.A @ x + ss.B @ np.concatenate([s.u[0], s.ud[0]])

    def ivp(rtol):
        sol = solve_ivp(rhs, (0.0, t_end), np.zeros(len(ss.A)), t_eval=t, rtol=rtol,
                        atol=rtol * 1e-3, method="DOP853")
        n = len(mat.coordinates)
        return Response("solve_ivp", mat.coordinates, mat.inputs, t, sol.y[:n].T,
                        sol.y[n:].T, np.zeros((len(t), n)), truth.u, truth.ud, "dop853", dt)

    rtol = 1e-3
    while compare_responses("bench", ivp(rtol), truth, None).worst > target and rtol > 1e-12:
        rtol /= 10
    seconds = _best(lambda: exact_response(mat, exc, t_end=t_end, dt=dt), 3)
    baseline = _best(lambda: ivp(rtol), 1)
    return Benchmark("linear-response", seconds, baseline, LINEAR_TARGET_RATIO,
                     f"pothole-15 road, 10 s at dt 1e-3 (10001 samples); FOH error {target:.1e}; "
                     f"solve_ivp DOP853 rtol {rtol:.0e} for equal accuracy; road evaluation "
                     "included in both")


def _engine(source: Source):
    def bench() -> Benchmark:
        return engine_module(source).benchmark()
    return bench


BENCHMARKS = {
    "mujoco-step": _engine(Source.MUJOCO),
    "exudyn-step": _engine(Source.EXUDYN),
    "linear-response": linear_response_benchmark,
    "assemble": assemble_benchmark,
}


def run_benchmarks(names: list[str] | None = None) -> list[Benchmark]:
    """Run the named benchmarks (all by default)."""
    names = names or list(BENCHMARKS)
    for name in names:
        if name not in BENCHMARKS:
            raise BadInput(f"--only {name}: no such benchmark (known: {' '.join(BENCHMARKS)})")
    return [BENCHMARKS[name]() for name in names]
