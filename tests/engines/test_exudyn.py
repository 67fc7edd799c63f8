"""The Exudyn half-car against the deformation-method assembler, and the adapter's contract.

Tests that compare the engine with the assembler are marked ``crosscheck``.
"""

from __future__ import annotations

import dataclasses
import math

import exudyn as exu
import numpy as np
import pytest
import scipy.linalg
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st
from shared_tolerances import EIGENVALUE, MAPPING, MAPPING_STEP

from exudyn_models import half_car
from exudyn_models.roads import RoadFunctions, RoadTable, breakpoints
from harness.analysis.linear import exact_response, state_space
from harness.check.compare import Tolerance
from harness.engines import Engine, engine
from harness.engines import exudyn as ex
from harness.engines.bench import bench_road
from harness.engines.exudyn import diagnostics
from harness.engines.exudyn import system as exudyn_system
from harness.engines.exudyn.bench import exudyn_step_benchmark, same_final_state
from harness.engines.exudyn.integrate import integration_settings
from harness.engines.exudyn.system import quiet
from harness.equations.deformation import assemble
from harness.equations.matrices import MATRIX_NAMES
from harness.errors import BadInput
from harness.inputs.excitation import Excitation, InputSample
from harness.inputs.profiles import OneMinusCosine
from harness.inputs.road import excitation
from harness.model.description import BodyKind, Motion
from harness.model.kinematics import point_motion
from harness.model.zoo import load_vehicle, vehicle_names
from harness.testing import assert_close

EXUDYN_ROUTE = Tolerance("EXUDYN_ROUTE_RTOL", 1e-12, "ComputeLinearizedSystem uses analytic "
                         "Jacobians of linear spring-dampers: round-off only (measured 0)")
RESIDUAL_ROUTE = Tolerance("RESIDUAL_ROUTE_RTOL", 1e-9, "central differences of the residual: "
                           "truncation ~1e-11 at a 1e-5 step, round-off of the ~4 kN preloads "
                           "over the step ~1e-11 (measured 3e-11)")
EQUILIBRIUM = Tolerance("EQUILIBRIUM_RTOL", 1e-12, "residual force at the reference pose "
                        "relative to the weight: round-off of sums of weight-sized forces "
                        "(measured 1e-16)")
RESPONSE = Tolerance("RESPONSE_RTOL", 2e-4, "generalized-alpha and the trapezoidal rule are "
                     "second order; on a 5 mm (1 - cos) bump at dt = 1e-3 s the error against "
                     "the exact response is 6e-5 of the peak (measured), the geometric "
                     "nonlinearity of 5 mm ~1e-5")
ROAD_FUNCTIONS = Tolerance("ROAD_FUNCTIONS_ATOL", 1e-12, "symbolic and Python road functions "
                           "interpolate the same table: round-off only [m]")
ROAD = Tolerance("ROAD_ATOL", 1e-12, "the index-3 road constraint holds u to Newton's "
                 "tolerance [m]")
REST = Tolerance("REST_ATOL", 1e-12, "at rest on a flat road the vehicle stays in its "
                 "equilibrium to round-off [m, rad]")
REST_ACCELERATION = Tolerance("REST_ACCELERATION_ATOL", 1e-9, "accelerations at rest: "
                              "Newton's residual of kN forces over the masses [m/s^2]")
BREAKPOINTS = Tolerance("BREAKPOINTS_ATOL", 1e-13, "the thinned table reproduces every sample "
                        "to BREAKPOINT_RTOL of its magnitude (1)")
EXACT = Tolerance("EXACT", 0.0, "a selection of the same numbers: no arithmetic")

PARAMETER_SCALE = st.floats(min_value=0.5, max_value=2.0, allow_nan=False)
SCALED = ("m1", "m2", "m3", "J", "c1", "c2", "c3", "c4", "k1", "k2", "k3", "k4", "b1", "b2")


@pytest.fixture(scope="module")
def model():
    return load_vehicle("half_car")


def _assert_matrices(got, want, tolerance: Tolerance, label: str) -> None:
    assert got.source == "exudyn"
    assert got.coordinates == want.coordinates and got.inputs == want.inputs
    for name in MATRIX_NAMES:
        assert_close(f"{label} {name}", got.matrix(name), want.matrix(name), tolerance)


def _bump(model, height: float = 0.005) -> Excitation:
    """A smooth 1-cos bump of ``height`` [m], 2 m long, met at 0.5 s at 10 m/s."""
    return excitation(OneMinusCosine(height=height, length=2.0, start=5.0), model, 10.0)


def test_engine_object_is_registered():
    assert engine("exudyn") is ex.ENGINE and isinstance(ex.ENGINE, Engine)
    assert ex.ENGINE.default_integrator in ex.ENGINE.Integrator


# -- cross-engine: matrices -----------------------------------------------------------------
@pytest.mark.crosscheck
@pytest.mark.parametrize(("method", "tolerance"), [
    (ex.LinearisationMethod.EXUDYN, EXUDYN_ROUTE),
    (ex.LinearisationMethod.RESIDUAL, RESIDUAL_ROUTE),
])
def test_crosscheck_matrices_default(model, method, tolerance):
    _assert_matrices(ex.matrices(model, method=method), assemble(model), tolerance,
                     method.value)


@pytest.mark.crosscheck
def test_crosscheck_matrix_check_catches_a_stiffness_error(model):
    """Negative control: a suspension stiffness x (1 + 1e-6) in the engine's model fails."""
    wrong = ex.matrices(model.with_values({"c3": model.values["c3"] * (1 + 1e-6)}))
    with pytest.raises(AssertionError, match="S"):
        _assert_matrices(wrong, assemble(model), RESIDUAL_ROUTE, "c3 x (1 + 1e-6)")


@pytest.mark.crosscheck
@settings(max_examples=6, deadline=None,
          suppress_health_check=[HealthCheck.function_scoped_fixture])
@given(scales=st.fixed_dictionaries({name: PARAMETER_SCALE for name in SCALED}))
def test_crosscheck_matrices_random(model, scales):
    varied = model.with_values({name: model.values[name] * f for name, f in scales.items()})
    want = assemble(varied)
    for method, tolerance in ((ex.LinearisationMethod.EXUDYN, EXUDYN_ROUTE),
                              (ex.LinearisationMethod.RESIDUAL, RESIDUAL_ROUTE)):
        _assert_matrices(ex.matrices(varied, method=method), want, tolerance, method.value)


@pytest.mark.crosscheck
def test_crosscheck_eigenvalues(model):
    want = assemble(model)
    got = diagnostics.eigenvalues(model)
    omega2 = np.sort(scipy.linalg.eigh(want.S, want.M, eigvals_only=True))
    assert_close("undamped omega^2", got.omega_squared, omega2, EIGENVALUE)
    damped = np.linalg.eigvals(state_space(want).A)
    damped = damped[np.lexsort((damped.real, damped.imag))]
    assert_close("damped eigenvalues (real)", got.damped.real, damped.real,
                 EIGENVALUE)
    assert_close("damped eigenvalues (imag)", got.damped.imag, damped.imag, EIGENVALUE)


@pytest.mark.crosscheck
def test_crosscheck_response_bump(model):
    road = _bump(model)
    want = exact_response(assemble(model), road, t_end=2.0, dt=1e-3, substeps=4)
    for integrator in ex.Integrator:
        got = ex.simulate(model, road, t_end=2.0, dt=1e-3, integrator=integrator)
        assert got.integrator == integrator.value and got.finite
        for j, name in enumerate(got.coordinates):
            assert_close(f"{integrator.value} {name}", got.q[:, j], want.q[:, j], RESPONSE)


@pytest.mark.crosscheck
def test_crosscheck_response_converges_second_order(model):
    road = _bump(model)
    want = exact_response(assemble(model), road, t_end=2.0, dt=2e-3, substeps=8)
    errors = []
    for dt in (2e-3, 1e-3):
        got = ex.ENGINE.simulate(model, road, t_end=2.0, dt=dt)
        q = got.q[::round(2e-3 / dt)]
        errors.append(np.max(np.abs(q[:, 0] - want.q[:, 0])))
    assert 3.0 < errors[0] / errors[1] < 5.0, f"order ratio {errors[0] / errors[1]:.2f}"


# -- mapping and equilibrium ----------------------------------------------------------------
def _paper_elongations(model, q: np.ndarray) -> dict[str, float]:
    """Element elongations of a paper state from the model description (w_b - w_a)."""
    values = model.values
    motion = {(c.body, c.motion): q[k] for k, c in enumerate(model.coordinates)}

    def w(point_name: str) -> float:
        point = model.point(point_name)
        if point.input is not None:
            return 0.0
        pitch = motion.get((point.body, Motion.PITCH))
        assert model.body(point.body).kind is BodyKind.RIGID or pitch is None
        return point_motion(motion[(point.body, Motion.HEAVE)],
                            model.evaluate(point.x, values), pitch)

    return {e.name: w(e.b) - w(e.a) for e in model.elements}


@pytest.mark.crosscheck
def test_crosscheck_mapping_unit_displacement_per_coordinate(model):
    system = ex.build(model)
    cmap = system.cmap
    assert cmap.P.shape == (4, cmap.size) and cmap.R.shape == (2, cmap.size)
    assert_close("P T", cmap.P @ cmap.T, np.eye(4), EXACT)
    assert_close("R Tu", cmap.R @ cmap.Tu, np.eye(2), EXACT)
    current = exu.ConfigurationType.Current
    rest = {name: system.mbs.GetObjectOutput(item, exu.OutputVariableType.Distance)
            for name, item in system.elements.items()}
    for j, name in enumerate(model.coordinate_names):
        q = np.zeros(4)
        q[j] = MAPPING_STEP
        system.mbs.systemData.SetODE2Coordinates(list(cmap.to_exudyn(q)), current)
        want = _paper_elongations(model, q)
        got = {element: system.mbs.GetObjectOutput(item, exu.OutputVariableType.Distance)
               - rest[element] for element, item in system.elements.items()}
        assert_close(f"elongations for {name}", [got[e] for e in want], list(want.values()),
                     MAPPING)
        assert_close(f"{name} read back", cmap.P @ cmap.to_exudyn(q), q, EXACT)


@pytest.mark.crosscheck
def test_mapping_unit_road_input(model):
    system = ex.build(model)
    cmap = system.cmap
    for k, (name, node) in enumerate((("u1", system.nodes["road_front"]),
                                      ("u2", system.nodes["road_rear"]))):
        u = np.zeros(2)
        u[k] = MAPPING_STEP
        system.mbs.systemData.SetODE2Coordinates(list(cmap.to_exudyn(np.zeros(4), u)),
                                                 exu.ConfigurationType.Current)
        position = system.mbs.GetNodeOutput(node, exu.OutputVariableType.Position)
        assert_close(f"{name} road height", position[1], MAPPING_STEP, MAPPING)


@pytest.mark.crosscheck
def test_equilibrium_at_reference_pose(model):
    state = diagnostics.equilibrium(model)
    assert state.weight > 0
    assert_close("residual force / weight", state.force / state.weight, np.zeros(4),
                 EQUILIBRIUM)
    assert_close("q'' / g", state.qdd / state.gravity, np.zeros(4), EQUILIBRIUM)


@pytest.mark.crosscheck
@pytest.mark.parametrize("method", list(ex.LinearisationMethod))
def test_linearisation_independent_of_gravity(model, method):
    loaded = ex.matrices(model, method=method)
    free = ex.matrices(model, method=method, gravity=0.0)
    for name in MATRIX_NAMES:
        assert_close(f"{method.value} {name} with/without gravity", loaded.matrix(name),
                     free.matrix(name), RESIDUAL_ROUTE)


def test_rest_on_flat_road(model):
    got = ex.simulate(model, Excitation.zero(("u1", "u2")), t_end=0.5, dt=1e-3)
    assert_close("q at rest", got.q, np.zeros_like(got.q), REST)
    assert_close("q'' at rest", got.qdd, np.zeros_like(got.qdd), REST_ACCELERATION)


# -- every vehicle, built from its description ------------------------------------------------
@pytest.mark.crosscheck
@pytest.mark.parametrize("name", vehicle_names())
def test_crosscheck_every_vehicle_matrices(name):
    vehicle = load_vehicle(name)
    want = assemble(vehicle)
    _assert_matrices(ex.ENGINE.matrices(vehicle), want, EXUDYN_ROUTE, f"{name} exudyn")
    _assert_matrices(ex.matrices(vehicle, method=ex.LinearisationMethod.RESIDUAL), want,
                     RESIDUAL_ROUTE, f"{name} residual")


@pytest.mark.parametrize("name", vehicle_names())
def test_every_vehicle_preloaded_by_the_static_solver(name):
    state = diagnostics.equilibrium(load_vehicle(name))
    assert_close(f"{name} residual force / weight", state.force / state.weight,
                 np.zeros(len(state.force)), EQUILIBRIUM)


@pytest.mark.crosscheck
def test_crosscheck_reference_point_at_the_front_axle(model):
    """Same name, other geometry: modelled by its geometry, the map carries the cg offset."""
    # the half car described from its front axle, under the half car's own name
    moved = dataclasses.replace(load_vehicle("half_car_front_reference"), name="half_car")
    want = assemble(moved)
    _assert_matrices(ex.matrices(moved), want, EXUDYN_ROUTE, "moved reference")
    _assert_matrices(ex.matrices(moved, method=ex.LinearisationMethod.RESIDUAL), want,
                     RESIDUAL_ROUTE, "moved reference, residual")


def _anchor_matrices(model):
    """The hand-built half car of ``exudyn_models.half_car`` linearised by Exudyn, mapped by
    its own node layout (x forwards, rotation counter-clockwise: q4 = -rotation)."""
    values = {name: model.values[name] for name in half_car.PARAMETER_NAMES}
    with quiet():
        system = half_car.build_half_car(values)
        mass, stiffness, damping = (np.asarray(a) for a in system.mbs.ComputeLinearizedSystem(
            exudyn_system.silent_settings()))
    ltg = system.mbs.systemData.GetNodeLTGODE2
    rows = [(ltg(system.front_axle)[1], 1.0), (ltg(system.rear_axle)[1], 1.0),
            (ltg(system.body)[1], 1.0), (ltg(system.body)[2], -1.0)]
    roads = [(ltg(system.road_front)[1], 1.0), (ltg(system.road_rear)[1], 1.0)]
    t = np.zeros((len(mass), 4))
    tu = np.zeros((len(mass), 2))
    for j, (i, sign) in enumerate(rows):
        t[i, j] = sign
    for j, (i, sign) in enumerate(roads):
        tu[i, j] = sign
    return {"M": t.T @ mass @ t, "K": t.T @ damping @ t, "S": t.T @ stiffness @ t,
            "G": -t.T @ damping @ tu, "H": -t.T @ stiffness @ tu}


@pytest.mark.crosscheck
def test_crosscheck_generated_half_car_is_the_hand_built_one(model):
    generated = ex.matrices(model)
    for name, value in _anchor_matrices(model).items():
        assert_close(f"{name} generated vs exudyn_models.half_car", generated.matrix(name),
                     value, EXUDYN_ROUTE)


# -- simulation contract --------------------------------------------------------------------
def test_simulate_grid_and_applied_road(model):
    road = _bump(model)
    got = ex.simulate(model, road, t_end=1.0, dt=2e-3, integrator="trapezoidal")
    assert_close("grid", got.t, np.arange(501) * 2e-3, EXACT)
    assert got.q.shape == (501, 4) and got.u.shape == (501, 2) and got.dt == 2e-3
    assert_close("u applied", got.u, road(got.t).u, ROAD)


def test_symbolic_and_python_road_functions_agree(model):
    values = {name: model.values[name] for name in half_car.PARAMETER_NAMES}
    road = _bump(model)
    t = np.arange(1001) * 1e-3
    sample = road(t)
    table = RoadTable(1e-3, sample.u, sample.ud)
    final = []
    for how in (RoadFunctions.SYMBOLIC, RoadFunctions.PYTHON):
        system = half_car.build_half_car(values, road=table, road_functions=how)
        with quiet():
            system.mbs.SolveDynamic(integration_settings(
                ex.Integrator.GENERALIZED_ALPHA, 1000, 1e-3, sensors=False))
        final.append(np.array(system.mbs.systemData.GetODE2Coordinates()))
    assert_close("final state, symbolic vs python", final[0] - final[1], 0.0 * final[1],
                 ROAD_FUNCTIONS)


def test_breakpoints_reproduce_the_table():
    samples = np.concatenate([np.zeros(50), np.sin(np.linspace(0, 3, 40)), np.zeros(30),
                              np.linspace(0, 1, 20)])
    index, value = breakpoints(samples)
    assert len(index) < len(samples)
    assert_close("interpolated breakpoints", np.interp(np.arange(len(samples)), index, value),
                 samples, BREAKPOINTS)


# -- bad input ------------------------------------------------------------------------------
@pytest.fixture
def no_engine(monkeypatch):
    """Fail the test if Exudyn would be called."""
    def refuse(*args, **kwargs):
        raise AssertionError("Exudyn was called before the input was checked")

    monkeypatch.setattr(exudyn_system, "_assemble", refuse)


@pytest.mark.parametrize(("kwargs", "culprit"), [
    ({"dt": 0.0}, "dt"), ({"dt": -1e-3}, "dt"), ({"dt": math.nan}, "dt"),
    ({"dt": math.inf}, "dt"), ({"t_end": 0.0}, "t_end"), ({"t_end": 1e-4}, "longer"),
    ({"integrator": "rk4"}, "integrator"), ({"integrator": None}, "integrator"),
    ({"gravity": -9.81}, "gravity"),
])
def test_simulate_rejects_bad_input(model, no_engine, kwargs, culprit):
    args = {"t_end": 1.0, "dt": 1e-3} | kwargs
    with pytest.raises(BadInput, match=culprit) as info:
        ex.simulate(model, _bump(model), **args)
    assert "\n" not in str(info.value)


def test_rejects_what_it_cannot_represent(model, no_engine):
    """Two pitching ends at different x are refused by the rule all engines share
    (``tests/engines/test_geometry.py``); here what only a spring-damper refuses."""
    inside = dataclasses.replace(model.elements[3], name="brace", a="body_front", b="body_rear")
    with pytest.raises(BadInput, match="brace: both ends"):
        ex.simulate(dataclasses.replace(model, elements=model.elements + (inside,)),
                    _bump(model), t_end=1.0, dt=1e-3)
    with pytest.raises(BadInput, match="Model"):
        ex.matrices({"m1": 40.0})


def test_rejects_bad_method_and_excitation(model, no_engine):
    with pytest.raises(BadInput, match="linearisation method"):
        ex.matrices(model, method="sympy")
    with pytest.raises(BadInput, match="excitation"):
        ex.simulate(model, Excitation.zero(("u1",)), t_end=1.0, dt=1e-3)

    def wrong(t):
        return InputSample(np.zeros((len(t), 2)), np.zeros((len(t), 2)), np.zeros((len(t), 2)))

    with pytest.raises(BadInput, match="excitation"):
        ex.simulate(model, wrong, t_end=1.0, dt=1e-3)


# -- benchmark ------------------------------------------------------------------------------
def test_benchmark_times_the_same_solve_both_ways(model):
    """The benchmark checks, before timing, that simulate and the floor end in the same state
    (to the bit); negative control: a final state one step early is refused."""
    result = exudyn_step_benchmark(model, t_end=1.0, dt=1e-3, repeats=1)  # the bump at 0.5 s
    assert result.seconds > 0 and result.baseline_seconds > 0
    response = ex.simulate(model, bench_road(model), t_end=1.0, dt=1e-3)
    same_final_state(response.q[-1], response.q[-1].copy())
    with pytest.raises(RuntimeError, match="same state"):
        same_final_state(response.q[-1], response.q[-2])


def test_a_round_off_step_at_the_end_is_dropped_and_nothing_else():
    """Exudyn records one more sample where its accumulated time falls a round-off short of
    the end (461,600 steps of 62.5 us: a step of 2.5e-10 s). That record is dropped; a
    record a whole step later is not (negative control: the length check then refuses)."""
    from harness.engines.exudyn.integrate import _without_repeated_end, time_slack

    n, dt = 461_601, 6.25e-5
    t = np.arange(n) * dt
    slack = time_slack(t)
    data = np.column_stack([t, np.sin(t)])
    extra = np.vstack([data, [t[-1] + 2.5e-10, 0.0]])
    assert _without_repeated_end(extra, n, slack).shape[0] == n
    late = np.vstack([data, [t[-1] + dt, 0.0]])
    assert _without_repeated_end(late, n, slack).shape[0] == n + 1
    assert 2.5e-10 < slack < dt / 1000  # the long run's round-off, far below a step
