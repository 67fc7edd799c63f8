"""The MuJoCo half car against the deformation-method assembler, and the adapter's contract.

Cross-engine tests carry ``crosscheck`` in their names (``pytest -k crosscheck``).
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
from harness.engines import mujoco as mj
from harness.equations.deformation import assemble
from harness.equations.matrices import MATRIX_NAMES
from harness.errors import BadInput
from harness.inputs.excitation import Excitation, InputSample
from harness.model.description import Parameter, load_vehicle

#: M is read from mj_fullM, no differencing: the same float64 sums as the assembler (measured 0).
MASS_RTOL = 1e-14
#: Central differences at FD_STEP: truncation (sin of the pitch) ~4e-11, round-off of the
#: kN preloads over the step ~1e-11 (measured 3.5e-11 worst, S); the ceiling the issue allows.
MATRIX_RTOL = 1e-8
#: Eigenvalues of two matrix sets that agree to ~1e-10, by one eigensolver (measured 1e-11).
EIGENVALUE_RTOL = 1e-8
#: mjd_inverseFD differences the same forces with its own (partly one-sided) steps: M by
#: differences of qacc (measured 4e-11), the rest 1e-12 or better.
INVERSE_FD_RTOL = 1e-9
#: A and B from qacc differences against M^-1 of the same engine's forces: round-off only
#: (measured 2e-16).
STATE_MATRIX_RTOL = 1e-10
#: Residual acceleration at the reference pose: preloads solved to round-off of
#: weight-sized forces over the masses (measured 1e-13 m/s^2).
EQUILIBRIUM_QACC_ATOL = 1e-10
#: Loaded and gravity-free linearisations differ only by the truncation of the same
#: differences at slightly different tendon lengths (measured 1.4e-11).
GRAVITY_FREE_RTOL = 1e-9
#: Unit-state test: slides move by exactly their displacement; a 1e-6 rad pitch moves a point
#: at x by sin(1e-6) x, which differs from 1e-6 x by 2e-13 relative.
MAPPING_PITCH = 1e-6
MAPPING_RTOL = 1e-9
#: RK4 at dt = 1e-3 on a smooth 10 um road against the exact linear response: fourth order
#: (measured 2e-9, floored by the reference's input hold at 1e-5 s); the amplitude is small
#: enough that the engine's geometric nonlinearity (~theta^2) stays below 1e-10.
RK4_RESPONSE_RTOL = 1e-7
#: Error ratio for dt 4e-3 -> 2e-3: 16 for fourth order, 4 for second (measured 14.5; a
#: constant road force per step gives 3-6).
RK4_ORDER_RATIO = 10.0
#: Explicit/semi-implicit first-order integrators at dt = 1e-3 on the same road: O(dt)
#: (measured 5.6e-3 euler, 7.8e-3 implicitfast, 1.3e-2 discrete).
FIRST_ORDER_RESPONSE_RTOL = 3e-2
#: Zero road: the vehicle must not move from the equilibrium beyond round-off (m, rad).
REST_ATOL = 1e-12


@pytest.fixture(scope="module")
def vehicle():
    return load_vehicle("half_car")


@pytest.fixture(scope="module")
def reference(vehicle):
    return assemble(vehicle)


def _assert_matrices(ours, reference, label: str) -> None:
    errors = mj.matrix_errors(ours, reference)
    assert errors["M"] <= MASS_RTOL, f"{label}: M relative error {errors['M']:.3e}"
    for name in ("K", "S", "G", "H"):
        assert errors[name] <= MATRIX_RTOL, f"{label}: {name} relative error {errors[name]:.3e}"


def _sorted_eigenvalues(matrices) -> np.ndarray:
    return np.sort_complex(np.linalg.eigvals(state_space(matrices).A))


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
    assert np.max(np.abs(d.qacc[vehicle])) < 1e-9


def test_mjcf_defaults_are_the_toml_defaults(vehicle):
    plain = mujoco.MjModel.from_xml_path(str(mj.MJCF_PATH))
    built = mj.build(vehicle)
    for field in ("body_mass", "body_inertia", "body_pos", "site_pos", "tendon_stiffness",
                  "tendon_damping", "tendon_lengthspring"):
        np.testing.assert_allclose(getattr(built, field), getattr(plain, field), rtol=1e-11,
                                   err_msg=field)


# -- the mapping ---------------------------------------------------------------------------
def _site_z(m, d, name: str) -> float:
    return float(d.site_xpos[mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_SITE, name)][2])


@pytest.mark.crosscheck
@pytest.mark.parametrize("index", range(4))
def test_mapping_moves_the_paper_points(vehicle, index):
    """A unit state of one paper coordinate moves the attachment points as the paper says."""
    b1, b2 = vehicle.values["b1"], vehicle.values["b2"]
    m = mj.build(vehicle)
    d = mujoco.MjData(m)
    cmap = mj.CoordinateMap.of(m)
    mujoco.mj_kinematics(m, d)
    sites = ("hub_front", "hub_rear", "body_front", "body_rear", "road_front", "road_rear")
    rest = {s: _site_z(m, d, s) for s in sites}
    q = np.zeros(4)
    q[index] = MAPPING_PITCH if index == 3 else 1.0
    d.qpos[:] = cmap.qpos_of(q, np.zeros(2))
    mujoco.mj_kinematics(m, d)
    moved = {s: _site_z(m, d, s) - rest[s] for s in sites}
    # paper: hub_i moves by q_i; body point at x moves by q3 + x q4 (front x = -b1, rear +b2)
    want = {"hub_front": q[0], "hub_rear": q[1], "body_front": q[2] - b1 * q[3],
            "body_rear": q[2] + b2 * q[3], "road_front": 0.0, "road_rear": 0.0}
    for site in sites:
        assert moved[site] == pytest.approx(want[site], rel=MAPPING_RTOL, abs=1e-15), site
    np.testing.assert_allclose(cmap.q(d.qpos), q, rtol=1e-15)


@pytest.mark.crosscheck
@pytest.mark.parametrize("index", range(2))
def test_mapping_moves_the_road(vehicle, index):
    m = mj.build(vehicle)
    d = mujoco.MjData(m)
    cmap = mj.CoordinateMap.of(m)
    mujoco.mj_kinematics(m, d)
    site = ("road_front", "road_rear")[index]
    rest = _site_z(m, d, site)
    u = np.zeros(2)
    u[index] = 1.0
    d.qpos[:] = cmap.qpos_of(np.zeros(4), u)
    mujoco.mj_kinematics(m, d)
    assert _site_z(m, d, site) - rest == pytest.approx(1.0, rel=1e-15)
    np.testing.assert_array_equal(cmap.u(d.qpos), u)


def test_integrator_enum_is_mujocos_list():
    assert {i.mjt for i in mj.Integrator} == set(mujoco.mjtIntegrator.__members__.values())
    assert mj.Integrator.parse("RK4") is mj.Integrator.RK4


# -- matrices ------------------------------------------------------------------------------
def test_crosscheck_matrices_default(vehicle, reference):
    ours = mj.matrices(vehicle)
    assert ours.source == "mujoco"
    assert ours.coordinates == reference.coordinates and ours.inputs == reference.inputs
    _assert_matrices(ours, reference, "default half_car")


_FACTOR = st.floats(min_value=0.5, max_value=2.0, allow_nan=False)


@settings(max_examples=6, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(factors=st.lists(_FACTOR, min_size=14, max_size=14))
def test_crosscheck_matrices_randomised(factors):
    base = load_vehicle("half_car")
    names = sorted(base.values)
    model = base.with_values({n: base.values[n] * f for n, f in zip(names, factors, strict=True)})
    reference = assemble(model)
    ours = mj.matrices(model)
    _assert_matrices(ours, reference, f"randomised {model.values}")
    np.testing.assert_allclose(_sorted_eigenvalues(ours), _sorted_eigenvalues(reference),
                               rtol=EIGENVALUE_RTOL)


def test_crosscheck_eigenvalues(vehicle, reference):
    ours, theirs = _sorted_eigenvalues(mj.matrices(vehicle)), _sorted_eigenvalues(reference)
    scale = np.max(np.abs(theirs))
    assert np.max(np.abs(ours - theirs)) / scale <= EIGENVALUE_RTOL


@pytest.mark.crosscheck
def test_step_sweep_chooses_the_step(vehicle, reference):
    """Truncation above the chosen step, round-off below it: FD_STEP sits near the bottom."""
    sweep = mj.step_sweep(vehicle, reference)
    worst = dict(zip(sweep.steps.tolist(), sweep.worst.tolist(), strict=True))
    assert worst[mj.FD_STEP] <= MATRIX_RTOL
    assert worst[mj.FD_STEP] <= 10.0 * float(np.min(sweep.worst))
    assert worst[1e-2] > 100.0 * worst[mj.FD_STEP]  # truncation ~ h^2 is visible
    assert worst[1e-9] > 10.0 * worst[mj.FD_STEP]  # round-off ~ 1/h is visible


@pytest.mark.crosscheck
def test_mjd_inverse_fd_agrees(vehicle):
    agreement = mj.compare_inverse_fd(vehicle)
    assert set(agreement.errors) == set(MATRIX_NAMES)
    assert agreement.worst <= INVERSE_FD_RTOL, agreement


@pytest.mark.crosscheck
def test_qacc_state_matrix_agrees(vehicle):
    agreement = mj.compare_state_matrix(vehicle)
    assert agreement.worst <= STATE_MATRIX_RTOL, agreement


@pytest.mark.crosscheck
def test_equilibrium_and_gravity_free_linearisation(vehicle):
    eq = mj.equilibrium(vehicle)
    assert np.max(np.abs(eq.qacc)) <= EQUILIBRIUM_QACC_ATOL, eq.qacc
    assert max(eq.gravity_free.values()) <= GRAVITY_FREE_RTOL, eq.gravity_free


# -- simulation ----------------------------------------------------------------------------
def test_simulation_starts_at_rest_and_is_finite(vehicle):
    road = _smooth_road(0.01)
    r = mj.simulate(vehicle, road, t_end=0.5, dt=1e-3)
    assert r.source == "mujoco" and r.integrator == "rk4" and r.finite
    assert r.t.shape == (501,) and r.t[-1] == pytest.approx(0.5)
    np.testing.assert_array_equal(r.q[0], 0.0)
    np.testing.assert_array_equal(r.qd[0], 0.0)
    sample = road(r.t)
    np.testing.assert_allclose(r.u, sample.u, rtol=0, atol=1e-15)
    np.testing.assert_allclose(r.ud, sample.ud, rtol=0, atol=1e-15)
    assert np.max(np.abs(r.q[:, 2])) > 1e-3  # the body does move


def test_zero_road_stays_at_rest(vehicle):
    r = mj.simulate(vehicle, Excitation.zero(("u1", "u2")), t_end=1.0, dt=1e-3,
                    integrator=mj.Integrator.EULER)
    assert np.max(np.abs(r.q)) <= REST_ATOL


def test_crosscheck_response_rk4(vehicle, reference):
    road = _smooth_road(1e-5)
    ours = mj.simulate(vehicle, road, t_end=1.0, dt=1e-3, integrator="rk4")
    exact = exact_response(reference, road, t_end=1.0, dt=1e-3, substeps=100)
    scale = np.max(np.abs(exact.q), axis=0)
    assert np.max(np.abs(ours.q - exact.q) / scale) <= RK4_RESPONSE_RTOL


def test_crosscheck_rk4_is_fourth_order(vehicle, reference):
    """Halving dt divides the error by about 16: the road drives keep RK4's order."""
    road = _smooth_road(1e-5)
    errors = []
    for dt in (4e-3, 2e-3):
        ours = mj.simulate(vehicle, road, t_end=1.0, dt=dt, integrator=mj.Integrator.RK4)
        exact = exact_response(reference, road, t_end=1.0, dt=dt, substeps=round(dt / 1e-5))
        errors.append(np.max(np.abs(ours.q - exact.q)))
    assert errors[0] / errors[1] >= RK4_ORDER_RATIO, errors


@pytest.mark.parametrize("integrator", ["euler", "implicitfast", "implicit", "discrete"])
def test_crosscheck_response_first_order(vehicle, reference, integrator):
    road = _smooth_road(1e-5)
    ours = mj.simulate(vehicle, road, t_end=1.0, dt=1e-3, integrator=integrator)
    exact = exact_response(reference, road, t_end=1.0, dt=1e-3, substeps=20)
    scale = np.max(np.abs(exact.q), axis=0)
    assert ours.integrator == integrator
    assert np.max(np.abs(ours.q - exact.q) / scale) <= FIRST_ORDER_RESPONSE_RTOL


def test_benchmark_measures_both():
    b = mj.benchmark(t_end=0.2, repeats=1)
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
