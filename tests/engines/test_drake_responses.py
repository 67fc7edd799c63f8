"""The Drake plant's time responses against the exact linear response (errors, observed orders,
the road table), bad simulation input, and the benchmark.

Every comparison goes through ``assert_close`` with a named tolerance (``Tolerance``: name,
value, reason); every kind of check has a negative control that must fail.
"""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from harness.analysis.linear import exact_response
from harness.check.compare import Tolerance
from harness.check.convergence import observed_order, study
from harness.check.tolerances import CONVERGENCE_REFERENCE_SUBSTEPS as REFERENCE_SUBSTEPS
from harness.engines import drake as dk
from harness.engines.drake.bench import drake_step
from harness.equations.deformation import assemble
from harness.errors import BadInput
from harness.inputs.excitation import Excitation
from harness.inputs.scenarios import CONVERGENCE_SCENARIO, get_scenario
from harness.model.zoo import load_vehicle
from harness.testing import assert_close

ROAD_TABLE = Tolerance("DRAKE_ROAD_TABLE_RTOL", 1e-12,
                       "the first-order hold equals u''(t) at every RK3 stage time up to the "
                       "ulp by which t + dt/2 differs from k dt/2 (measured 6e-15)")


REST = Tolerance("DRAKE_REST_ATOL", 1e-12, "zero road: the equilibrium to round-off [m, rad]")


#: Response error model on the convergence road (C2, 10 um at 10 m/s, t_end 1 s), relative to
#: each coordinate's peak: e = C dt^p with C fitted once at dt = 1e-3 and 5e-4 (values below),
#: times a safety factor 2 for the constant's spread between steps (measured <= 1.3).
ERROR_CONSTANTS = {  # integrator: (order p, fitted constant C [s^-p])
    "rk3-fixed": (3, 1.5e4),
    "rk2": (2, 3.2e3),
    "explicit-euler": (1, 47.0),
    "implicit-euler-fixed": (1, 24.0),
}


SAFETY = 2.0


#: Observed order: least-squares slope over dt = 2e-3, 1e-3, 5e-4 within this of the
#: scheme's order (measured 2.98 RK3, 2.00 RK2, 1.07 Euler, 1.01 implicit Euler).
ORDER_ATOL = 0.25


LADDER = (2e-3, 1e-3, 5e-4)


T_END = 1.0


def response_tolerance(integrator: str, dt: float) -> Tolerance:
    """The named response tolerance of a fixed-step integrator at step ``dt`` [s]."""
    order, constant = ERROR_CONSTANTS[integrator]
    return Tolerance(f"DRAKE_RESPONSE_RTOL[{integrator}]", SAFETY * constant * dt**order,
                     f"order {order}: {SAFETY:g} x C dt^{order}, C = {constant:g} fitted on "
                     f"{CONVERGENCE_SCENARIO}", integrator=integrator, dt=dt)


def _response_error(ours, exact) -> float:
    """Largest error of q relative to each coordinate's peak [-]."""
    scale = np.max(np.abs(exact.q), axis=0)
    return float(np.max(np.abs(ours.q - exact.q) / scale))


def _assert_response(label: str, ours, exact, tolerance: Tolerance) -> float:
    """``_response_error`` through ``assert_close``: q scaled by each coordinate's peak."""
    scale = np.max(np.abs(exact.q), axis=0)
    return assert_close(label, ours.q / scale, exact.q / scale, tolerance)


@pytest.fixture(scope="module")
def half_car():
    return load_vehicle("half_car")


@pytest.fixture(scope="module")
def road(half_car):
    return get_scenario(CONVERGENCE_SCENARIO).excitation(half_car)


@pytest.fixture(scope="module")
def exact(half_car, road):
    finest = min(LADDER)
    return exact_response(assemble(half_car), road, t_end=T_END, dt=finest,
                          substeps=REFERENCE_SUBSTEPS)


def _exact_on(exact, dt: float):
    stride = round(dt / (exact.t[1] - exact.t[0]))
    return dataclasses.replace(exact, t=exact.t[::stride], q=exact.q[::stride],
                               qd=exact.qd[::stride], qdd=exact.qdd[::stride],
                               u=exact.u[::stride], ud=exact.ud[::stride])


def test_unknown_integrator_is_one_line_bad_input(half_car):
    with pytest.raises(BadInput, match="drake: --integrator") as info:
        dk.simulate(half_car, Excitation.zero(half_car.input_names), t_end=0.01, dt=1e-3,
                    integrator="leapfrog")
    assert "\n" not in str(info.value)


@pytest.mark.crosscheck
# -- responses -----------------------------------------------------------------------------
@pytest.mark.slow
@pytest.mark.parametrize("integrator", sorted(ERROR_CONSTANTS))
def test_response_and_observed_order(half_car, road, exact, integrator):
    errors = []
    for dt in LADDER:
        ours = dk.simulate(half_car, road, t_end=T_END, dt=dt, integrator=integrator)
        assert ours.integrator == integrator and ours.finite
        errors.append(_assert_response(f"q of drake {integrator} at dt {dt}", ours,
                                       _exact_on(exact, dt), response_tolerance(integrator, dt)))
    order = observed_order(LADDER, errors)
    assert abs(order - ERROR_CONSTANTS[integrator][0]) <= ORDER_ATOL, (integrator, errors, order)


@pytest.mark.crosscheck
@pytest.mark.crosscheck
@pytest.mark.slow
def test_harness_convergence_study_runs_the_drake_engine(half_car, road):
    result = study(half_car, road, scenario=CONVERGENCE_SCENARIO, source=dk.ENGINE,
                   integrator="rk3-fixed", t_end=T_END, ladder=LADDER)
    assert result.source == "drake"
    assert abs(result.order - 3.0) <= ORDER_ATOL, result


def test_negative_control_one_step_road_delay_fails_the_response(half_car, road, exact):
    dt = 1e-3
    tolerance = response_tolerance("rk3-fixed", dt)
    reference = _exact_on(exact, dt)
    good = dk.simulate(half_car, road, t_end=T_END, dt=dt)
    late = dk.simulate(half_car, road, t_end=T_END, dt=dt, road_delay=dt)
    _assert_response("q of drake rk3-fixed", good, reference, tolerance)
    with pytest.raises(AssertionError, match="DRAKE_RESPONSE_RTOL"):
        _assert_response("q of drake rk3-fixed, road one step late", late, reference, tolerance)


def test_road_table_is_the_road_function(half_car, road):
    table = dk.simulate(half_car, road, t_end=0.5, dt=1e-3, road="table")
    function = dk.simulate(half_car, road, t_end=0.5, dt=1e-3, road="function")
    assert_close("q, table road against function road", table.q, function.q, ROAD_TABLE)
    assert_close("u as applied against the excitation", function.u, road(function.t).u,
                 Tolerance("DRAKE_ROAD_RTOL", 1e-6, "the road joints integrate u''(t) with "
                           "RK3 from u(0), u'(0): O(dt^3) (measured 1e-8)"))


@pytest.mark.crosscheck
@pytest.mark.slow
def test_error_controlled_rk3_follows_its_accuracy(half_car, road, exact):
    reference = _exact_on(exact, 1e-3)
    errors = [_assert_response(f"q of drake rk3, accuracy {a}",
                               dk.simulate(half_car, road, t_end=T_END, dt=1e-3,
                                           integrator="rk3", accuracy=a),
                               reference, response_tolerance("rk3-fixed", 1e-3))
              for a in (1e-3, 1e-5)]
    assert errors[1] <= errors[0] / 10.0, errors  # measured 40x for 100x the accuracy


@pytest.mark.crosscheck
@pytest.mark.slow
def test_error_controlled_implicit_euler_is_first_order_accurate(half_car, road):
    """Drake's error control on implicit Euler: its error stays within the fixed step's bound.

    Short run: the Python road drive is evaluated in every finite-difference Jacobian.
    """
    t_end = 0.4
    reference = exact_response(assemble(half_car), road, t_end=t_end, dt=1e-3,
                               substeps=REFERENCE_SUBSTEPS)
    ours = dk.simulate(half_car, road, t_end=t_end, dt=1e-3, integrator="implicit-euler")
    _assert_response("q of drake implicit-euler (error-controlled)", ours, reference,
                     response_tolerance("implicit-euler-fixed", 1e-3))


@pytest.mark.crosscheck
@pytest.mark.slow
@pytest.mark.parametrize("integrator", [i.value for i in dk.Integrator
                                        if i is not dk.Integrator.IMPLICIT_EULER])
def test_every_integrator_is_at_least_first_order_accurate(half_car, road, integrator):
    """Each of Drake's integrators, within explicit Euler's bound at the same step.

    (Error-controlled implicit Euler has its own, tighter test below.)
    """
    t_end, dt = 0.3, 1e-3
    reference = exact_response(assemble(half_car), road, t_end=t_end, dt=dt,
                               substeps=REFERENCE_SUBSTEPS)
    ours = dk.simulate(half_car, road, t_end=t_end, dt=dt, integrator=integrator)
    _assert_response(f"q of drake {integrator}", ours, reference,
                     response_tolerance("explicit-euler", dt))


def test_zero_road_stays_at_rest(half_car):
    r = dk.simulate(half_car, Excitation.zero(half_car.input_names), t_end=0.5, dt=1e-3)
    assert np.max(np.abs(r.q)) <= REST.value


@pytest.mark.parametrize(("t_end", "dt"), [(0.0, 1e-3), (1.0, 0.0), (1e-4, 1e-3),
                                           (float("nan"), 1e-3)])
def test_bad_grid_is_bad_input(half_car, t_end, dt):
    with pytest.raises(BadInput):
        dk.simulate(half_car, Excitation.zero(half_car.input_names), t_end=t_end, dt=dt)


def test_benchmark_measures_both():
    b = drake_step(t_end=0.2, repeats=1)
    assert b.seconds > 0.0 and b.baseline_seconds > 0.0
