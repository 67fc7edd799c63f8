"""The Drake plant against the deformation-method assembler, and the adapter's contract.

Every comparison goes through ``assert_close`` with a named tolerance (``Tolerance``: name,
value, reason); every kind of check has a negative control that must fail.
"""

from __future__ import annotations

import dataclasses
import textwrap

import numpy as np
import pytest

from harness.analysis.linear import exact_response, state_space
from harness.check.compare import Tolerance
from harness.check.convergence import observed_order, study
from harness.check.tolerances import CONVERGENCE_REFERENCE_SUBSTEPS as REFERENCE_SUBSTEPS
from harness.engines import Engine, engine
from harness.engines import drake as dk
from harness.engines.drake.bench import drake_step
from harness.engines.drake.linearise import vehicle_matrices
from harness.equations.deformation import assemble
from harness.equations.matrices import MATRIX_NAMES
from harness.errors import BadInput
from harness.inputs.excitation import Excitation
from harness.inputs.scenarios import CONVERGENCE_SCENARIO, get_scenario
from harness.model.kinematics import point_motion
from harness.model.toml import load_model
from harness.model.zoo import load_vehicle, vehicle_names
from harness.testing import assert_close, relative_error

MASS = Tolerance("DRAKE_MASS_RTOL", 1e-14,
                 "CalcMassMatrix sums the same float64 masses and inertias (measured <= 1.1e-16)")
AUTODIFF = Tolerance("DRAKE_AUTODIFF_RTOL", 1e-13,
                     "FirstOrderTaylorApproximation differentiates exactly; only round-off of "
                     "M_d A over the largest entry remains (measured <= 3.6e-16 on every "
                     "shipped vehicle)")
CENTRAL = Tolerance("DRAKE_CENTRAL_DIFFERENCE_RTOL", 1e-9,
                    "central differences of CalcTimeDerivatives at h = 1e-5: truncation "
                    "(sin of the pitch) ~h^2/6 and round-off ~1e-16 |x'| / h of the kN "
                    "preloads (measured <= 2.1e-10)")
EIGENVALUE = Tolerance("DRAKE_EIGENVALUE_RTOL", 1e-10,
                       "eigenvalues of matrices equal to 1e-15, by one eigensolver "
                       "(condition of the basis < 1e3)")
MAPPING = Tolerance("DRAKE_MAPPING_RTOL", 1e-9,
                    "slides move points by exactly their displacement; a pitch of 1e-6 rad "
                    "moves a point by sin(1e-6) x, 2e-13 relative off x * 1e-6")
EQUILIBRIUM = Tolerance("DRAKE_EQUILIBRIUM_RTOL", 1e-12,
                        "residual acceleration at the reference pose over g: preloads solved "
                        "to round-off of weight-sized forces (measured 5e-14)")
GRAVITY_FREE = Tolerance("DRAKE_GRAVITY_FREE_RTOL", 1e-13,
                         "vertical springs with their points at the pitch axis' height: the "
                         "preload adds no geometric stiffness, only round-off differs "
                         "(measured 0)")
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


def _assert_matrices(ours, reference, label: str, tolerance: Tolerance) -> None:
    assert_close(f"M of drake ({label})", ours.M, reference.M, MASS)
    for name in ("K", "S", "G", "H", "F"):
        assert_close(f"{name} of drake ({label})", ours.matrix(name), reference.matrix(name),
                     tolerance)
    assert ours.loads == reference.loads


# -- the engine interface ------------------------------------------------------------------
def test_engine_satisfies_the_protocol():
    drake = engine("drake")
    assert isinstance(drake, Engine) and drake is dk.ENGINE
    assert drake.name == "drake" and drake.default_integrator in drake.Integrator
    assert dk.Integrator.parse("RK3") is dk.Integrator.RK3


def test_unknown_integrator_is_one_line_bad_input(half_car):
    with pytest.raises(BadInput, match="drake: --integrator") as info:
        dk.simulate(half_car, Excitation.zero(half_car.input_names), t_end=0.01, dt=1e-3,
                    integrator="leapfrog")
    assert "\n" not in str(info.value)


@pytest.mark.crosscheck
# -- matrices ------------------------------------------------------------------------------
@pytest.mark.parametrize("name", vehicle_names())
@pytest.mark.parametrize("route", list(dk.Route))
def test_matrices_equal_the_assembler_on_every_vehicle(name, route):
    model = load_vehicle(name)
    ours = dk.matrices(model, route=route)
    assert ours.source == "drake" and ours.coordinates == model.coordinate_names
    tolerance = AUTODIFF if route is dk.Route.AUTODIFF else CENTRAL
    _assert_matrices(ours, assemble(model), f"{name}, {route.value}", tolerance)


@pytest.mark.crosscheck
def test_matrices_follow_the_geometry_not_the_name(half_car):
    """Same name, body reference at the front axle: Drake models the new coordinates."""
    moved = dataclasses.replace(load_vehicle("half_car_front_reference"), name="half_car")
    reference = assemble(moved)
    assert relative_error(reference.S, assemble(half_car).S) > 0.1  # other coordinates
    _assert_matrices(dk.matrices(moved), reference, "moved reference", AUTODIFF)


@pytest.mark.crosscheck
def test_negative_control_stiffness_error_fails_the_matrix_check(half_car):
    wrong = dk.matrices(half_car.with_values({"c3": half_car.values["c3"] * (1 + 1e-6)}))
    with pytest.raises(AssertionError, match="DRAKE_AUTODIFF_RTOL"):
        assert_close("S of drake (c3 x (1 + 1e-6))", wrong.S, assemble(half_car).S, AUTODIFF)


@pytest.mark.crosscheck
def test_modes_equal_the_assembler(half_car):
    ours = dk.modes(half_car).eigenvalues
    theirs = np.linalg.eigvals(state_space(assemble(half_car)).A)
    theirs = theirs[np.lexsort((theirs.imag, np.abs(theirs)))]
    assert_close("eigenvalues of drake (re, im)", np.column_stack([ours.real, ours.imag]),
                 np.column_stack([theirs.real, theirs.imag]), EIGENVALUE)
    assert np.all(dk.modes(half_car).damping_ratio > 0.0)


# -- the coordinate map --------------------------------------------------------------------
def _point_heights(vehicle: dk.DrakeVehicle, model, context) -> dict[str, float]:
    """Height [m] of every description point on its Drake body (paper x is Drake's -x)."""
    plant = vehicle.plant
    out = {}
    for p in model.points:
        if p.input is not None:
            body, offset = plant.GetBodyByName(f"road.{p.input}"), 0.0
        else:
            body = plant.GetBodyByName(p.body)
            offset = model.evaluate(p.x, model.values)
        position = plant.CalcPointsPositions(context, body.body_frame(),
                                             np.array([[-offset], [0.0], [0.0]]),
                                             plant.world_frame())
        out[p.name] = float(position[2, 0])
    return out


def _unit_motion_errors(vehicle, model) -> list[float]:
    """For one unit displacement per coordinate and input: point motion against the paper's."""
    n, m = len(model.coordinates), len(model.inputs)
    rest = _point_heights(vehicle, model, vehicle.context())
    errors = []
    for index in range(n + m):
        q, u = np.zeros(n), np.zeros(m)
        if index < n:
            q[index] = 1e-6 if model.coordinates[index].motion.value == "pitch" else 1.0
        else:
            u[index - n] = 1.0
        moved = _point_heights(vehicle, model, vehicle.context(q=q, u=u))
        coordinate = {(c.body, c.motion.value): q[j] for j, c in enumerate(model.coordinates)}
        for p in model.points:
            if p.input is not None:
                want = u[model.input_names.index(p.input)]
            else:
                x = model.evaluate(p.x, model.values)
                want = point_motion(coordinate[(p.body, "heave")], x,
                                    coordinate.get((p.body, "pitch")))
            scale = max(abs(want), 1e-6)
            errors.append(abs(moved[p.name] - rest[p.name] - want) / scale)
    return errors


@pytest.mark.crosscheck
@pytest.mark.parametrize("name", vehicle_names())
def test_coordinate_map_moves_the_points_as_the_paper_says(name):
    model = load_vehicle(name)
    vehicle = dk.build(model)
    errors = np.array(_unit_motion_errors(vehicle, model))
    assert_close(f"point motion per unit coordinate ({name})", errors, np.zeros_like(errors),
                 MAPPING)
    q = np.arange(1.0, len(model.coordinates) + 1)
    positions = vehicle.cmap.positions(q, np.zeros(len(model.inputs)))
    assert np.array_equal(vehicle.cmap.paper_q(positions), q)


@pytest.mark.crosscheck
def test_negative_control_flipped_sign_fails_the_map_and_the_matrices(half_car):
    vehicle = dk.build(half_car)
    sign = np.array(vehicle.cmap.sign)
    sign[3] = -1.0  # the pitch
    flipped = dataclasses.replace(vehicle, cmap=dataclasses.replace(vehicle.cmap, sign=sign))
    errors = np.array(_unit_motion_errors(flipped, half_car))
    with pytest.raises(AssertionError, match="DRAKE_MAPPING_RTOL"):
        assert_close("point motion, pitch sign flipped", errors, np.zeros_like(errors), MAPPING)
    with pytest.raises(AssertionError, match="DRAKE_AUTODIFF_RTOL"):
        assert_close("S of drake, pitch sign flipped",
                     vehicle_matrices(flipped, half_car).S, assemble(half_car).S, AUTODIFF)


@pytest.mark.crosscheck
# -- equilibrium ---------------------------------------------------------------------------
@pytest.mark.parametrize("name", vehicle_names())
def test_reference_pose_is_the_loaded_equilibrium(name):
    model = load_vehicle(name)
    eq = dk.equilibrium(model)
    assert min(eq.tensions.values()) < 0.0  # the springs do carry the weight
    assert_close(f"q'' at rest / g ({name})", eq.qdd / 9.81, np.zeros_like(eq.qdd), EQUILIBRIUM)
    for matrix in MATRIX_NAMES:
        assert eq.gravity_free[matrix] <= GRAVITY_FREE.value, (matrix, eq.gravity_free)


def test_negative_control_missing_preload_fails_the_equilibrium(half_car):
    vehicle = dk.build(half_car, preload=False)
    derivatives = vehicle.plant.AllocateTimeDerivatives()
    vehicle.plant.CalcTimeDerivatives(vehicle.context(), derivatives)
    qdd = vehicle.cmap.paper_v(derivatives.CopyToVector()[vehicle.cmap.nq:])
    with pytest.raises(AssertionError, match="DRAKE_EQUILIBRIUM_RTOL"):
        assert_close("q'' at rest / g, no preload", qdd / 9.81, np.zeros_like(qdd), EQUILIBRIUM)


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


# -- what the plant refuses ----------------------------------------------------------------
_TWO_BODIES = """
[model]
name = "two_bodies"
description = "two pitching bodies coupled by an element at two longitudinal positions"
[parameters.m]
value = 500.0
unit = "kg"
description = "mass"
[parameters.J]
value = 400.0
unit = "kg m^2"
description = "pitch inertia"
[parameters.c]
value = 20000.0
unit = "N/m"
description = "stiffness"
[parameters.a]
value = 1.0
unit = "m"
description = "half distance"
{bodies}
"""


def _two_bodies_toml() -> str:
    lines = []
    for body, x in (("front", "-a"), ("rear", "a")):
        lines.append(f'[[bodies]]\nname = "{body}"\nkind = "rigid"\nmass = "m"\n'
                     f'inertia = "J"\nx = "{x}"')
    for body in ("front", "rear"):
        lines.append(f'[[coordinates]]\nname = "z_{body}"\nbody = "{body}"\nmotion = "heave"')
        lines.append(f'[[coordinates]]\nname = "p_{body}"\nbody = "{body}"\nmotion = "pitch"')
    wheels = (("front", "-a", "-0.5"), ("front", "-a", "0.5"), ("rear", "a", "-0.5"),
              ("rear", "a", "0.5"))
    for k, (body, x, dx) in enumerate(wheels):
        lines.append(f'[[inputs]]\nname = "u{k}"\nx = "{x} + {dx}"')
        lines.append(f'[[points]]\nname = "road{k}"\ninput = "u{k}"')
        lines.append(f'[[points]]\nname = "hub{k}"\nbody = "{body}"\nx = "{dx}"')
        lines.append(f'[[elements]]\nname = "tyre{k}"\na = "road{k}"\nb = "hub{k}"\n'
                     'stiffness = "c"')
    lines.append('[[points]]\nname = "front_tip"\nbody = "front"\nx = "0.5"')
    lines.append('[[points]]\nname = "rear_tip"\nbody = "rear"\nx = "-0.5"')
    lines.append('[[elements]]\nname = "coupling"\na = "front_tip"\nb = "rear_tip"\n'
                 'stiffness = "c"')
    return textwrap.dedent(_TWO_BODIES).format(bodies="\n".join(lines))


def test_inclined_element_between_pitching_bodies_is_refused(tmp_path):
    path = tmp_path / "two_bodies.toml"
    path.write_text(_two_bodies_toml())
    model = load_model(path)
    with pytest.raises(BadInput, match="element coupling: ends on two pitching bodies"):
        dk.build(model)


@pytest.mark.parametrize(("t_end", "dt"), [(0.0, 1e-3), (1.0, 0.0), (1e-4, 1e-3),
                                           (float("nan"), 1e-3)])
def test_bad_grid_is_bad_input(half_car, t_end, dt):
    with pytest.raises(BadInput):
        dk.simulate(half_car, Excitation.zero(half_car.input_names), t_end=t_end, dt=dt)


def test_benchmark_measures_both():
    b = drake_step(t_end=0.2, repeats=1)
    assert b.name == "drake-step" and b.target_ratio == 2.0
    assert b.seconds > 0.0 and b.baseline_seconds > 0.0
