"""The MuJoCo half car against the deformation-method assembler, and the adapter's contract.

Tests that compare the engine with the assembler are marked ``crosscheck``.
"""

from __future__ import annotations

import dataclasses
from pathlib import Path

import mujoco
import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from harness.analysis.linear import exact_response, state_space
from harness.benchmarks import mujoco_step_benchmark
from harness.check.compare import Tolerance, compare_matrices, relative_error
from harness.engines import engine
from harness.engines import mujoco as mj
from harness.engines.mujoco import diagnostics
from harness.equations.deformation import assemble
from harness.equations.matrices import MATRIX_NAMES
from harness.errors import BadInput
from harness.inputs.excitation import Excitation, InputSample
from harness.model.description import Parameter, load_vehicle
from harness.testing import assert_close

MASS = Tolerance("MASS_RTOL", 1e-14, "M is read from mj_fullM, no differencing: the same "
                 "float64 sums as the assembler (measured 0)")
MATRIX = Tolerance("MATRIX_RTOL", 1e-8, "central differences at FD_STEP: truncation (sin of "
                   "the pitch) ~4e-11, round-off of the kN preloads over the step ~1e-11 "
                   "(measured 3.5e-11 worst, S); the ceiling the issue allows")
EIGENVALUE = Tolerance("EIGENVALUE_RTOL", 1e-8, "eigenvalues of two matrix sets that agree to "
                       "~1e-10, by one eigensolver (measured 1e-11)")
INVERSE_FD = Tolerance("INVERSE_FD_RTOL", 1e-9, "mjd_inverseFD differences the same forces "
                       "with its own (partly one-sided) steps: M by differences of qacc "
                       "(measured 4e-11), the rest 1e-12 or better")
STATE_MATRIX = Tolerance("STATE_MATRIX_RTOL", 1e-10, "A and B from qacc differences against "
                         "M^-1 of the same engine's forces: round-off only (measured 2e-16)")
EQUILIBRIUM_QACC = Tolerance("EQUILIBRIUM_QACC_ATOL", 1e-10, "residual acceleration at the "
                             "reference pose: preloads solved to round-off of weight-sized "
                             "forces over the masses (measured 1e-13 m/s^2)")
GRAVITY_FREE = Tolerance("GRAVITY_FREE_RTOL", 1e-9, "loaded and gravity-free linearisations "
                         "differ only by the truncation of the same differences at slightly "
                         "different tendon lengths (measured 1.4e-11)")
#: Unit-state test: slides move by exactly their displacement; a 1e-6 rad pitch moves a point
#: at x by sin(1e-6) x, which differs from 1e-6 x by 2e-13 relative.
MAPPING_PITCH = 1e-6
MAPPING = Tolerance("MAPPING_RTOL", 1e-9, "a 1e-6 rad pitch moves a point by sin(1e-6) x, "
                    "2e-13 relative from 1e-6 x; slides move exactly")
RK4_RESPONSE = Tolerance("RK4_RESPONSE_RTOL", 1e-7, "RK4 at dt = 1e-3 on a smooth 10 um road: "
                         "fourth order (measured 2e-9, floored by the reference's input hold "
                         "at 1e-5 s); geometric nonlinearity (~theta^2) below 1e-10")
#: Error ratio for dt 4e-3 -> 2e-3: 16 for fourth order, 4 for second (measured 14.5; a
#: constant road force per step gives 3-6).
RK4_ORDER_RATIO = 10.0
FIRST_ORDER_RESPONSE = Tolerance("FIRST_ORDER_RESPONSE_RTOL", 3e-2, "explicit/semi-implicit "
                                 "first-order integrators at dt = 1e-3 on the same road: O(dt) "
                                 "(measured 5.6e-3 euler, 7.8e-3 implicitfast, 1.3e-2 "
                                 "discrete)")
REST = Tolerance("REST_ATOL", 1e-12, "zero road: the vehicle must not move from the "
                 "equilibrium beyond round-off [m, rad]")
PLAIN_MJCF_QACC = Tolerance("PLAIN_MJCF_QACC_ATOL", 1e-9, "the hand-written MJCF's "
                            "springlengths are printed to 7-12 digits (measured 1.5e-10 m/s^2)")
EXACT = Tolerance("EXACT", 0.0, "a copy or a map of the same numbers: no arithmetic")
MJCF_DEFAULTS = Tolerance("MJCF_DEFAULTS_RTOL", 1e-11, "the shipped MJCF's numbers are the "
                          "TOML defaults printed to 12 digits (springlengths)")


@pytest.fixture(scope="module")
def vehicle():
    return load_vehicle("half_car")


@pytest.fixture(scope="module")
def reference(vehicle):
    return assemble(vehicle)


def _assert_matrices(ours, reference, label: str) -> None:
    assert_close(f"{label} M", ours.M, reference.M, MASS)
    for name in ("K", "S", "G", "H"):
        assert_close(f"{label} {name}", ours.matrix(name), reference.matrix(name), MATRIX)


def _sorted_eigenvalues(matrices) -> np.ndarray:
    return np.sort_complex(np.linalg.eigvals(state_space(matrices).A))


def _assert_eigenvalues(ours: np.ndarray, theirs: np.ndarray) -> None:
    """Complex eigenvalues as (real, imaginary) pairs, relative to the largest."""
    assert_close("eigenvalues", np.column_stack([ours.real, ours.imag]),
                 np.column_stack([theirs.real, theirs.imag]), EIGENVALUE)


def _smooth_road(amplitude: float, delay: float = 0.25) -> Excitation:
    """A C-infinity-at-start road: amplitude (1 - cos)^2 / 4 at 2 Hz, rear delayed [m]."""
    omega = 2.0 * np.pi * 2.0

    def function(t: np.ndarray) -> InputSample:
        phase = omega * (t[:, None] - np.array([0.0, delay]))
        on = phase > 0.0
        c, s = np.cos(phase), np.sin(phase)
        u = amplitude * (1.0 - c) ** 2 / 4.0
        ud = amplitude * omega * (1.0 - c) * s / 2.0
        udd = amplitude * omega**2 * (s * s + (1.0 - c) * c) / 2.0
        return InputSample(*(np.where(on, x, 0.0) for x in (u, ud, udd)))
    return Excitation(("u1", "u2"), function, f"smooth {amplitude} m")


# -- the MJCF on its own -------------------------------------------------------------------
def test_mjcf_loads_in_plain_mujoco_at_equilibrium():
    m = mujoco.MjModel.from_xml_path(str(mj.MJCF_PATH))
    d = mujoco.MjData(m)
    mujoco.mj_forward(m, d)
    names = {mujoco.mj_id2name(m, mujoco.mjtObj.mjOBJ_GEOM, i) for i in range(m.ngeom)}
    assert {"body_shell", "front_wheel", "rear_wheel", "road_front", "road_rear"} <= names
    assert m.ntendon == 4 and m.nq == 6
    vehicle = [m.joint(a.joint).dofadr[0] for a in mj.COORDINATES]
    assert_close("qacc at rest in the plain MJCF", d.qacc[vehicle], np.zeros(4),
                 PLAIN_MJCF_QACC)


def test_mjcf_defaults_are_the_toml_defaults(vehicle):
    plain = mujoco.MjModel.from_xml_path(str(mj.MJCF_PATH))
    built = mj.build(vehicle)
    for field in ("body_mass", "body_inertia", "body_pos", "site_pos", "tendon_stiffness",
                  "tendon_damping", "tendon_lengthspring"):
        assert_close(field, getattr(built, field), getattr(plain, field), MJCF_DEFAULTS)


# -- the mapping ---------------------------------------------------------------------------
def _site_z(m, d, name: str) -> float:
    return float(d.site_xpos[mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_SITE, name)][2])


@pytest.mark.crosscheck
@pytest.mark.parametrize("index", range(4))
def test_crosscheck_mapping_moves_the_paper_points(vehicle, index):
    """A unit state of one paper coordinate moves the attachment points as the paper says."""
    b1, b2 = vehicle.values["b1"], vehicle.values["b2"]
    engine_model = mj.compiled(vehicle)
    m, d, cmap = engine_model.m, engine_model.d, engine_model.cmap
    mujoco.mj_kinematics(m, d)
    sites = ("hub_front", "hub_rear", "body_front", "body_rear", "road_front", "road_rear")
    rest = {s: _site_z(m, d, s) for s in sites}
    q = np.zeros(4)
    q[index] = MAPPING_PITCH if index == 3 else 1.0
    d.qpos[:] = cmap.qpos_of(q, np.zeros(2))
    mujoco.mj_kinematics(m, d)
    moved = np.array([_site_z(m, d, s) - rest[s] for s in sites])
    # paper: hub_i moves by q_i; body point at x moves by q3 + x q4 (front x = -b1, rear +b2)
    want = np.array([q[0], q[1], q[2] - b1 * q[3], q[2] + b2 * q[3], 0.0, 0.0])
    assert_close(f"site heights for q{index + 1}", moved, want, MAPPING)
    assert_close("q read back", cmap.q(d.qpos), q, MAPPING)


@pytest.mark.parametrize("index", range(2))
def test_mapping_moves_the_road(vehicle, index):
    engine_model = mj.compiled(vehicle)
    m, d, cmap = engine_model.m, engine_model.d, engine_model.cmap
    mujoco.mj_kinematics(m, d)
    site = ("road_front", "road_rear")[index]
    rest = _site_z(m, d, site)
    u = np.zeros(2)
    u[index] = 1.0
    d.qpos[:] = cmap.qpos_of(np.zeros(4), u)
    mujoco.mj_kinematics(m, d)
    assert_close(f"{site} height", _site_z(m, d, site) - rest, 1.0, MAPPING)
    assert_close("u read back", cmap.u(d.qpos), u, EXACT)


def test_integrator_enum_is_mujocos_list():
    assert {i.mjt for i in mj.Integrator} == set(mujoco.mjtIntegrator.__members__.values())
    assert mj.Integrator.parse("RK4") is mj.Integrator.RK4


def test_engine_object_is_registered():
    from harness.engines import Engine

    assert engine("mujoco") is mj.ENGINE and isinstance(mj.ENGINE, Engine)
    assert mj.ENGINE.default_integrator in mj.ENGINE.Integrator


# -- matrices ------------------------------------------------------------------------------
@pytest.mark.crosscheck
def test_crosscheck_matrices_default(vehicle, reference):
    ours = mj.ENGINE.matrices(vehicle)
    assert ours.source == "mujoco"
    assert ours.coordinates == reference.coordinates and ours.inputs == reference.inputs
    _assert_matrices(ours, reference, "default half_car")


@pytest.mark.crosscheck
def test_crosscheck_matrix_check_catches_a_stiffness_error(vehicle, reference):
    """Negative control: one tyre stiffness x (1 + 1e-6) in the engine's model fails."""
    wrong = mj.matrices(vehicle.with_values({"c1": vehicle.values["c1"] * (1 + 1e-6)}))
    with pytest.raises(AssertionError, match="S"):
        _assert_matrices(wrong, reference, "c1 x (1 + 1e-6)")
    assert compare_matrices(wrong, reference).verdict.value == "fail"


_FACTOR = st.floats(min_value=0.5, max_value=2.0, allow_nan=False)


@pytest.mark.crosscheck
@settings(max_examples=6, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(factors=st.lists(_FACTOR, min_size=14, max_size=14))
def test_crosscheck_matrices_randomised(factors):
    base = load_vehicle("half_car")
    names = sorted(base.values)
    model = base.with_values({n: base.values[n] * f for n, f in zip(names, factors, strict=True)})
    reference = assemble(model)
    ours = mj.matrices(model)
    _assert_matrices(ours, reference, f"randomised {model.values}")
    _assert_eigenvalues(_sorted_eigenvalues(ours), _sorted_eigenvalues(reference))


@pytest.mark.crosscheck
def test_crosscheck_eigenvalues(vehicle, reference):
    ours, theirs = _sorted_eigenvalues(mj.matrices(vehicle)), _sorted_eigenvalues(reference)
    _assert_eigenvalues(ours, theirs)


@pytest.mark.crosscheck
def test_crosscheck_step_sweep_chooses_the_step(vehicle, reference):
    """Truncation above the chosen step, round-off below it: FD_STEP sits near the bottom."""
    sweep = diagnostics.step_sweep(vehicle)
    worst = {float(h): max(relative_error(mats.matrix(n), reference.matrix(n))
                           for n in ("K", "S", "G", "H"))
             for h, mats in zip(sweep.steps, sweep.matrices, strict=True)}
    best = min(worst.values())
    assert worst[mj.FD_STEP] <= MATRIX.value
    assert worst[mj.FD_STEP] <= 10.0 * best
    assert worst[1e-2] > 100.0 * worst[mj.FD_STEP]  # truncation ~ h^2 is visible
    assert worst[1e-9] > 10.0 * worst[mj.FD_STEP]  # round-off ~ 1/h is visible


def test_mjd_inverse_fd_agrees(vehicle):
    ours = mj.matrices(vehicle)
    theirs = diagnostics.inverse_fd_matrices(vehicle)
    for name in MATRIX_NAMES:
        assert_close(f"mjd_inverseFD {name}", theirs.matrix(name), ours.matrix(name), INVERSE_FD)


def test_qacc_state_matrix_agrees(vehicle):
    system = state_space(mj.matrices(vehicle))
    fd = diagnostics.qacc_state_matrices(vehicle)
    assert_close("A from qacc", fd.A, system.A, STATE_MATRIX)
    assert_close("B from qacc", fd.B, system.B, STATE_MATRIX)


def test_equilibrium_and_gravity_free_linearisation(vehicle):
    eq = diagnostics.equilibrium(vehicle)
    assert_close("qacc at the reference pose", eq.qacc, np.zeros(4), EQUILIBRIUM_QACC)
    loaded = mj.matrices(vehicle)
    free = mj.matrices(vehicle, gravity=mj.Gravity.OFF)
    for name in MATRIX_NAMES:
        assert_close(f"{name} gravity-free vs loaded", free.matrix(name), loaded.matrix(name),
                     GRAVITY_FREE)


# -- simulation ----------------------------------------------------------------------------
def test_simulation_starts_at_rest_and_is_finite(vehicle):
    road = _smooth_road(0.01)
    r = mj.ENGINE.simulate(vehicle, road, t_end=0.5, dt=1e-3)
    assert r.source == "mujoco" and r.integrator == "rk4" and r.finite
    assert r.t.shape == (501,) and r.t[-1] == pytest.approx(0.5)
    assert_close("q at t = 0", r.q[0], np.zeros(4), EXACT)
    assert_close("q' at t = 0", r.qd[0], np.zeros(4), EXACT)
    sample = road(r.t)
    assert_close("u written", r.u, sample.u, REST)
    assert_close("u' written", r.ud, sample.ud, REST)
    assert np.max(np.abs(r.q[:, 2])) > 1e-3  # the body does move


def test_zero_road_stays_at_rest(vehicle):
    r = mj.simulate(vehicle, Excitation.zero(("u1", "u2")), t_end=1.0, dt=1e-3,
                    integrator=mj.Integrator.EULER)
    assert_close("q on a flat road", r.q, np.zeros_like(r.q), REST)


def _peak_relative(ours, exact) -> np.ndarray:
    return np.abs(ours.q - exact.q) / np.max(np.abs(exact.q), axis=0)


@pytest.mark.crosscheck
def test_crosscheck_response_rk4(vehicle, reference):
    road = _smooth_road(1e-5)
    ours = mj.simulate(vehicle, road, t_end=1.0, dt=1e-3, integrator="rk4")
    exact = exact_response(reference, road, t_end=1.0, dt=1e-3, substeps=100)
    assert_close("rk4 q / peak", _peak_relative(ours, exact), 0.0 * ours.q, RK4_RESPONSE)


@pytest.mark.crosscheck
def test_crosscheck_rk4_is_fourth_order(vehicle, reference):
    """Halving dt divides the error by about 16: the road drives keep RK4's order."""
    road = _smooth_road(1e-5)
    errors = []
    for dt in (4e-3, 2e-3):
        ours = mj.simulate(vehicle, road, t_end=1.0, dt=dt, integrator=mj.Integrator.RK4)
        exact = exact_response(reference, road, t_end=1.0, dt=dt, substeps=round(dt / 1e-5))
        errors.append(np.max(np.abs(ours.q - exact.q)))
    assert errors[0] / errors[1] >= RK4_ORDER_RATIO, errors


@pytest.mark.crosscheck
@pytest.mark.parametrize("integrator", ["euler", "implicitfast", "implicit", "discrete"])
def test_crosscheck_response_first_order(vehicle, reference, integrator):
    road = _smooth_road(1e-5)
    ours = mj.simulate(vehicle, road, t_end=1.0, dt=1e-3, integrator=integrator)
    exact = exact_response(reference, road, t_end=1.0, dt=1e-3, substeps=20)
    assert ours.integrator == integrator
    assert_close(f"{integrator} q / peak", _peak_relative(ours, exact), 0.0 * ours.q,
                 FIRST_ORDER_RESPONSE)


def test_benchmark_measures_both():
    b = mujoco_step_benchmark(t_end=0.2, repeats=1)
    assert b.name == "mujoco-step" and b.target_ratio == 2.0
    assert b.seconds > 0.0 and b.baseline_seconds > 0.0


# -- bad input -----------------------------------------------------------------------------
def test_unknown_integrator_is_bad_input(vehicle):
    with pytest.raises(BadInput, match="not a MuJoCo integrator") as info:
        mj.simulate(vehicle, Excitation.zero(("u1", "u2")), t_end=0.01, dt=1e-3,
                    integrator="leapfrog")
    assert "\n" not in str(info.value)


def test_other_vehicle_is_bad_input():
    with pytest.raises(BadInput, match="half_car vehicle only"):
        mj.build(load_vehicle("quarter_car"))


def test_parameter_without_element_is_bad_input(vehicle):
    extra = dict(vehicle.parameters)
    extra["c5"] = Parameter("c5", 1.0e4, "N/m", "a bump stop the MJCF does not have")
    elements = vehicle.elements + (dataclasses.replace(vehicle.elements[2], name="bump_stop",
                                                       stiffness="c5", damping=None),)
    model = dataclasses.replace(vehicle, parameters=extra, elements=elements)
    with pytest.raises(BadInput, match="parameter c5 of half_car has no element"):
        mj.build(model)


def test_missing_element_is_bad_input(vehicle, tmp_path: Path):
    broken = tmp_path / "half_car.xml"
    broken.write_text(mj.MJCF_PATH.read_text().replace('name="tyre_rear"', 'name="tyre_back"'))
    with pytest.raises(BadInput, match="no tendon named 'tyre_rear' for parameter c2"):
        mj.build(vehicle, mjcf=broken)


def test_compile_failure_is_bad_input(vehicle):
    with pytest.raises(BadInput, match="does not compile") as info:
        mj.build(vehicle.with_values({"J": 1e-20}))
    assert "\n" not in str(info.value)


@pytest.mark.parametrize(("t_end", "dt"), [(0.0, 1e-3), (1.0, 0.0), (1e-4, 1e-3),
                                           (float("nan"), 1e-3)])
def test_bad_grid_is_bad_input(vehicle, t_end, dt):
    with pytest.raises(BadInput):
        mj.simulate(vehicle, Excitation.zero(("u1", "u2")), t_end=t_end, dt=dt)
