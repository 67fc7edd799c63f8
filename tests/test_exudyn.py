"""The Exudyn half-car against the deformation-method assembler, and the adapter's contract.

Cross-engine tests carry ``crosscheck`` in their names (``pytest -k crosscheck``).
"""

from __future__ import annotations

import math

import numpy as np
import pytest
import scipy.linalg
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

pytest.importorskip("exudyn")

from harness.analysis.linear import exact_response, state_space  # noqa: E402
from harness.engines import exudyn as ex  # noqa: E402
from harness.equations.deformation import assemble  # noqa: E402
from harness.equations.matrices import MATRIX_NAMES  # noqa: E402
from harness.errors import BadInput  # noqa: E402
from harness.inputs.excitation import Excitation, InputSample  # noqa: E402
from harness.model.description import BodyKind, Motion, load_vehicle  # noqa: E402

#: ComputeLinearizedSystem uses analytic Jacobians of linear spring-dampers: round-off only
#: (measured 0 on the default set).
EXUDYN_ROUTE_RTOL = 1e-12
#: Central differences of the residual: truncation ~1e-11 at a 1e-5 step, round-off of the
#: ~4 kN preloads over the step ~1e-11 (measured 3e-11 on the default set).
RESIDUAL_ROUTE_RTOL = 1e-9
#: Eigenvalues of matrices that agree to round-off, by two eigensolvers (measured 6e-15).
EIGENVALUE_RTOL = 1e-10
#: Residual force at the reference pose relative to the vehicle's weight: round-off of sums
#: of weight-sized forces (measured 1e-16).
EQUILIBRIUM_RTOL = 1e-12
#: A unit state of 1e-6 m or rad: the pitch geometry's sin differs from its argument by 2e-13.
MAPPING_STEP = 1e-6
MAPPING_RTOL = 1e-6
#: Generalized-alpha and the trapezoidal rule are second order; on a 5 mm (1 - cos) bump at
#: dt = 1e-3 s the error against the exact linear response is 6e-5 of the peak (measured), the
#: geometric nonlinearity of 5 mm ~1e-5.
RESPONSE_RTOL = 2e-4
#: Symbolic and Python road functions interpolate the same table: round-off only.
ROAD_FUNCTIONS_ATOL = 1e-12
#: The index-3 road constraint holds u to Newton's tolerance [m].
ROAD_ATOL = 1e-12
#: At rest on a flat road the vehicle stays in its equilibrium to round-off [m, rad].
REST_ATOL = 1e-12

PARAMETER_SCALE = st.floats(min_value=0.5, max_value=2.0, allow_nan=False)
SCALED = ("m1", "m2", "m3", "J", "c1", "c2", "c3", "c4", "k1", "k2", "k3", "k4", "b1", "b2")


@pytest.fixture(scope="module")
def model():
    return load_vehicle("half_car")


def _assert_close(what: str, got: np.ndarray, want: np.ndarray, rtol: float) -> None:
    """Max-norm error relative to the reference's largest entry, the quantity named."""
    scale = float(np.max(np.abs(want)))
    error = float(np.max(np.abs(np.asarray(got) - want))) / (scale or 1.0)
    assert error <= rtol, f"{what}: relative error {error:.3e} > {rtol:.1e}"


def _assert_matrices(got, want, rtol: float, label: str) -> None:
    assert got.source == "exudyn"
    assert got.coordinates == want.coordinates and got.inputs == want.inputs
    for name in MATRIX_NAMES:
        _assert_close(f"{label} {name}", got.matrix(name), want.matrix(name), rtol)


def _bump(model, height: float = 0.005) -> Excitation:
    return ex._bump(model.values["b1"] + model.values["b2"], height=height)


# -- cross-engine: matrices -----------------------------------------------------------------
@pytest.mark.parametrize(("method", "rtol"), [
    (ex.LinearisationMethod.EXUDYN, EXUDYN_ROUTE_RTOL),
    (ex.LinearisationMethod.RESIDUAL, RESIDUAL_ROUTE_RTOL),
])
def test_crosscheck_matrices_default(model, method, rtol):
    _assert_matrices(ex.matrices(model, method=method), assemble(model), rtol, method.value)


@settings(max_examples=6, deadline=None,
          suppress_health_check=[HealthCheck.function_scoped_fixture])
@given(scales=st.fixed_dictionaries({name: PARAMETER_SCALE for name in SCALED}))
def test_crosscheck_matrices_random(model, scales):
    varied = model.with_values({name: model.values[name] * f for name, f in scales.items()})
    want = assemble(varied)
    for method, rtol in ((ex.LinearisationMethod.EXUDYN, EXUDYN_ROUTE_RTOL),
                         (ex.LinearisationMethod.RESIDUAL, RESIDUAL_ROUTE_RTOL)):
        _assert_matrices(ex.matrices(varied, method=method), want, rtol, method.value)


def test_crosscheck_eigenvalues(model):
    want = assemble(model)
    got = ex.eigenvalues(model)
    omega2 = np.sort(scipy.linalg.eigh(want.S, want.M, eigvals_only=True))
    _assert_close("undamped omega^2", got.omega_squared, omega2, EIGENVALUE_RTOL)
    damped = np.linalg.eigvals(state_space(want).A)
    damped = damped[np.lexsort((damped.real, damped.imag))]
    _assert_close("damped eigenvalues", got.damped, damped, EIGENVALUE_RTOL)


def test_crosscheck_response_bump(model):
    excitation = _bump(model)
    want = exact_response(assemble(model), excitation, t_end=2.0, dt=1e-3, substeps=4)
    for integrator in ex.Integrator:
        got = ex.simulate(model, excitation, t_end=2.0, dt=1e-3, integrator=integrator)
        assert got.integrator == integrator.value and got.finite
        for j, name in enumerate(got.coordinates):
            _assert_close(f"{integrator.value} {name}", got.q[:, j], want.q[:, j],
                          RESPONSE_RTOL)


def test_crosscheck_response_converges_second_order(model):
    excitation = _bump(model)
    want = exact_response(assemble(model), excitation, t_end=2.0, dt=2e-3, substeps=8)
    errors = []
    for dt in (2e-3, 1e-3):
        got = ex.simulate(model, excitation, t_end=2.0, dt=dt)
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
        offset = model.evaluate(point.x, values)
        pitch = motion.get((point.body, Motion.PITCH), 0.0)
        assert model.body(point.body).kind is BodyKind.RIGID or pitch == 0.0
        return motion[(point.body, Motion.HEAVE)] + offset * pitch

    return {e.name: w(e.b) - w(e.a) for e in model.elements}


@pytest.mark.crosscheck
def test_mapping_unit_displacement_per_coordinate(model):
    import exudyn as exu

    system = ex.build(model)
    cmap = ex.coordinate_map(system)
    assert cmap.P.shape == (4, cmap.size) and cmap.R.shape == (2, cmap.size)
    np.testing.assert_array_equal(cmap.P @ cmap.P.T, np.eye(4))
    current = exu.ConfigurationType.Current
    rest = {name: system.mbs.GetObjectOutput(item, exu.OutputVariableType.Distance)
            for name, item in system.elements.items()}
    for j, name in enumerate(model.coordinate_names):
        q = np.zeros(4)
        q[j] = MAPPING_STEP
        system.mbs.systemData.SetODE2Coordinates(list(cmap.to_exudyn(q)), current)
        want = _paper_elongations(model, q)
        for element, item in system.elements.items():
            got = system.mbs.GetObjectOutput(item, exu.OutputVariableType.Distance) - rest[element]
            assert math.isclose(got, want[element], rel_tol=MAPPING_RTOL,
                                abs_tol=MAPPING_RTOL * MAPPING_STEP), (name, element, got)
        np.testing.assert_allclose(cmap.P @ cmap.to_exudyn(q), q, rtol=0, atol=0)


@pytest.mark.crosscheck
def test_mapping_unit_road_input(model):
    import exudyn as exu

    system = ex.build(model)
    cmap = ex.coordinate_map(system)
    for k, (name, node) in enumerate((("u1", system.road_front), ("u2", system.road_rear))):
        u = np.zeros(2)
        u[k] = MAPPING_STEP
        system.mbs.systemData.SetODE2Coordinates(list(cmap.to_exudyn(np.zeros(4), u)),
                                                 exu.ConfigurationType.Current)
        position = system.mbs.GetNodeOutput(node, exu.OutputVariableType.Position)
        assert math.isclose(position[1], MAPPING_STEP, rel_tol=1e-12), name


@pytest.mark.crosscheck
def test_equilibrium_at_reference_pose(model):
    state = ex.equilibrium(model)
    assert state.weight > 0
    assert np.max(np.abs(state.force)) <= EQUILIBRIUM_RTOL * state.weight
    assert np.max(np.abs(state.qdd)) <= EQUILIBRIUM_RTOL * state.gravity


@pytest.mark.crosscheck
@pytest.mark.parametrize("method", list(ex.LinearisationMethod))
def test_linearisation_independent_of_gravity(model, method):
    loaded = ex.matrices(model, method=method)
    free = ex.matrices(model, method=method, gravity=0.0)
    for name in MATRIX_NAMES:
        _assert_close(f"{method.value} {name} with/without gravity", loaded.matrix(name),
                      free.matrix(name), RESIDUAL_ROUTE_RTOL)


def test_rest_on_flat_road(model):
    got = ex.simulate(model, Excitation.zero(("u1", "u2")), t_end=0.5, dt=1e-3)
    assert np.max(np.abs(got.q)) <= REST_ATOL and np.max(np.abs(got.qdd)) <= 1e-9


# -- simulation contract --------------------------------------------------------------------
def test_simulate_grid_and_applied_road(model):
    excitation = _bump(model)
    got = ex.simulate(model, excitation, t_end=1.0, dt=2e-3, integrator="trapezoidal")
    np.testing.assert_array_equal(got.t, np.arange(501) * 2e-3)
    assert got.q.shape == (501, 4) and got.u.shape == (501, 2) and got.dt == 2e-3
    np.testing.assert_allclose(got.u, excitation(got.t).u, rtol=0, atol=ROAD_ATOL)


def test_symbolic_and_python_road_functions_agree(model):
    values = {name: model.values[name] for name in ex.half_car.PARAMETER_NAMES}
    excitation = _bump(model)
    t = np.arange(1001) * 1e-3
    sample = excitation(t)
    road = ex.half_car.RoadTable(1e-3, sample.u, sample.ud)
    final = []
    for how in (ex.half_car.RoadFunctions.SYMBOLIC, ex.half_car.RoadFunctions.PYTHON):
        system = ex.half_car.build_half_car(values, road=road, road_functions=how)
        with ex._quiet():
            system.mbs.SolveDynamic(ex._integration_settings(
                ex.Integrator.GENERALIZED_ALPHA, 1000, 1e-3, sensors=False))
        final.append(np.array(system.mbs.systemData.GetODE2Coordinates()))
    np.testing.assert_allclose(final[0], final[1], rtol=0, atol=ROAD_FUNCTIONS_ATOL)


def test_breakpoints_reproduce_the_table():
    samples = np.concatenate([np.zeros(50), np.sin(np.linspace(0, 3, 40)), np.zeros(30),
                              np.linspace(0, 1, 20)])
    index, value = ex.half_car.breakpoints(samples)
    assert len(index) < len(samples)
    np.testing.assert_allclose(np.interp(np.arange(len(samples)), index, value), samples,
                               rtol=0, atol=1e-13)


# -- bad input ------------------------------------------------------------------------------
@pytest.fixture
def no_engine(monkeypatch):
    """Fail the test if Exudyn would be called."""
    def refuse(*args, **kwargs):
        raise AssertionError("Exudyn was called before the input was checked")

    monkeypatch.setattr(ex.half_car, "build_half_car", refuse)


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


def test_rejects_other_models(no_engine):
    other = load_vehicle("quarter_car")
    with pytest.raises(BadInput, match="half_car"):
        ex.matrices(other)
    with pytest.raises(BadInput, match="half_car"):
        ex.simulate(other, Excitation.zero(other.input_names), t_end=1.0, dt=1e-3)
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
def test_benchmark_reports_both_costs(model):
    result = ex.benchmark(model, t_end=0.5, dt=1e-3, repeats=1)
    assert result.name == "exudyn-step" and result.target_ratio == 2.0
    assert result.seconds > 0 and result.baseline_seconds > 0
    assert set(result.to_json()) >= {"seconds", "baseline_seconds", "ratio"}
