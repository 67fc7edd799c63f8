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
from harness.model.description import Motion, Parameter
from harness.model.kinematics import point_motion
from harness.model.zoo import load_vehicle, vehicle_names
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
EXPORTED_QACC = Tolerance("EXPORTED_QACC_ATOL", 1e-2, "MjSpec.to_xml writes springlengths to "
                          "6 digits: up to 5e-7 m times c / m = 2e5 / 40 s^-2 gives 2.5e-3 "
                          "m/s^2 (measured 2.9e-3 worst, tractor_semitrailer)")
ANCHOR = Tolerance("ANCHOR_RTOL", 1e-12, "the generated and the hand-written half car are the "
                   "same MuJoCo model (same bodies, sites, tendons, values): round-off of "
                   "differently ordered sums at most (measured 0)")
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


def _smooth_road(amplitude: float, inputs=("u1", "u2"), delay: float = 0.25) -> Excitation:
    """A C-infinity-at-start road: amplitude (1 - cos)^2 / 4 at 2 Hz, each wheel ``delay`` [s]
    after the one before it [m]."""
    omega = 2.0 * np.pi * 2.0

    def function(t: np.ndarray) -> InputSample:
        phase = omega * (t[:, None] - delay * np.arange(len(inputs)))
        on = phase > 0.0
        c, s = np.cos(phase), np.sin(phase)
        u = amplitude * (1.0 - c) ** 2 / 4.0
        ud = amplitude * omega * (1.0 - c) * s / 2.0
        udd = amplitude * omega**2 * (s * s + (1.0 - c) * c) / 2.0
        return InputSample(*(np.where(on, x, 0.0) for x in (u, ud, udd)))
    return Excitation(tuple(inputs), function, f"smooth {amplitude} m")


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
    built = mj.build(vehicle, mjcf=mj.MJCF_PATH)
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


def _check_mapping(model, engine_model) -> None:
    """Each unit coordinate moves every site as the description's kinematics say."""
    m, d, cmap = engine_model.m, engine_model.d, engine_model.cmap
    d.qpos[:] = cmap.qpos0
    mujoco.mj_kinematics(m, d)
    rest = {p.name: _site_z(m, d, p.name) for p in model.points}
    for j, coordinate in enumerate(model.coordinates):
        q = np.zeros(len(model.coordinates))
        q[j] = MAPPING_PITCH
        d.qpos[:] = cmap.qpos_of(q, np.zeros(len(model.inputs)))
        mujoco.mj_kinematics(m, d)
        motion = {(c.body, c.motion): q[k] for k, c in enumerate(model.coordinates)}
        want, got = [], []
        for p in model.points:
            if p.body is None:
                want.append(0.0)
            else:
                want.append(point_motion(motion[(p.body, Motion.HEAVE)],
                                         model.evaluate(p.x, model.values),
                                         motion.get((p.body, Motion.PITCH))))
            got.append(_site_z(m, d, p.name) - rest[p.name])
        assert_close(f"{model.name}: sites for a unit {coordinate.name}", got, want, MAPPING)


@pytest.mark.crosscheck
@pytest.mark.parametrize("name", vehicle_names())
def test_crosscheck_mapping_of_every_vehicle(name):
    model = load_vehicle(name)
    _check_mapping(model, mj.compiled(model))


@pytest.mark.crosscheck
def test_mapping_check_catches_a_flipped_sign(vehicle):
    """Negative control: the pitch's sign flipped in the map fails the mapping check."""
    engine_model = mj.compiled(vehicle)
    flipped = dataclasses.replace(engine_model.cmap, sign=engine_model.cmap.sign * [1, 1, 1, -1])
    with pytest.raises(AssertionError, match="unit q4"):
        _check_mapping(vehicle, dataclasses.replace(engine_model, cmap=flipped))


@pytest.mark.crosscheck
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


@pytest.mark.crosscheck
def test_mjd_inverse_fd_agrees(vehicle):
    ours = mj.matrices(vehicle)
    theirs = diagnostics.inverse_fd_matrices(vehicle)
    for name in MATRIX_NAMES:
        assert_close(f"mjd_inverseFD {name}", theirs.matrix(name), ours.matrix(name), INVERSE_FD)


@pytest.mark.crosscheck
def test_qacc_state_matrix_agrees(vehicle):
    system = state_space(mj.matrices(vehicle))
    fd = diagnostics.qacc_state_matrices(vehicle)
    assert_close("A from qacc", fd.A, system.A, STATE_MATRIX)
    assert_close("B from qacc", fd.B, system.B, STATE_MATRIX)


@pytest.mark.crosscheck
def test_equilibrium_and_gravity_free_linearisation(vehicle):
    eq = diagnostics.equilibrium(vehicle)
    assert_close("qacc at the reference pose", eq.qacc, np.zeros(4), EQUILIBRIUM_QACC)
    loaded = mj.matrices(vehicle)
    free = mj.matrices(vehicle, gravity=mj.Gravity.OFF)
    for name in MATRIX_NAMES:
        assert_close(f"{name} gravity-free vs loaded", free.matrix(name), loaded.matrix(name),
                     GRAVITY_FREE)


# -- every vehicle, generated from its description ----------------------------------------
@pytest.mark.crosscheck
@pytest.mark.parametrize("name", vehicle_names())
def test_crosscheck_every_vehicle_matrices(name):
    model = load_vehicle(name)
    _assert_matrices(mj.ENGINE.matrices(model), assemble(model), name)


@pytest.mark.crosscheck
def test_crosscheck_reference_point_at_the_front_axle(vehicle):
    """Same name, other geometry: modelled by its geometry, so the matrices still agree."""
    # the half car described from its front axle, under the half car's own name
    moved = dataclasses.replace(load_vehicle("half_car_front_reference"), name="half_car")
    reference = assemble(moved)
    assert relative_error(reference.M, assemble(vehicle).M) > 0.1  # other coordinates indeed
    _assert_matrices(mj.matrices(moved), reference, "reference point at the front axle")


@pytest.mark.parametrize("name", vehicle_names())
def test_shipped_mjcf_is_the_exporters_output(name):
    shipped = mj.mjcf_file(f"generated/{name}.xml")
    assert shipped.read_text() == mj.export_xml(load_vehicle(name)), (
        f"{shipped} is stale: crosscheck export --engine mujoco --vehicle {name} --out {shipped}")


@pytest.mark.parametrize("name", vehicle_names())
def test_shipped_mjcf_opens_alone_at_equilibrium(name):
    m = mujoco.MjModel.from_xml_path(str(mj.mjcf_file(f"generated/{name}.xml")))
    d = mujoco.MjData(m)
    mujoco.mj_forward(m, d)
    assert_close(f"{name} qacc at rest", d.qacc, np.zeros(m.nv), EXPORTED_QACC)


@pytest.mark.crosscheck
def test_crosscheck_generated_half_car_is_the_hand_written_one(vehicle):
    generated = mj.matrices(vehicle)
    by_hand = mj.matrices(vehicle, mjcf=mj.MJCF_PATH)
    for name in MATRIX_NAMES:
        assert_close(f"{name} generated vs hand-written", generated.matrix(name),
                     by_hand.matrix(name), ANCHOR)
    road = _smooth_road(0.01)
    for integrator in ("rk4", "euler"):
        ours = mj.simulate(vehicle, road, t_end=1.0, dt=1e-3, integrator=integrator)
        theirs = mj.simulate(vehicle, road, t_end=1.0, dt=1e-3, integrator=integrator,
                             mjcf=mj.MJCF_PATH)
        assert_close(f"{integrator} q generated vs hand-written", ours.q, theirs.q, ANCHOR)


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


@pytest.mark.parametrize("integrator", ["euler", "implicit", "implicitfast"])
def test_idle_drives_change_nothing_for_per_tree_integrators(integrator):
    """The loop leaves the road drives idle for these integrators: bit-identical response."""
    from harness.engines.mujoco.integrate import Integrator, _advance, road_plan, step_loop

    model = load_vehicle("tractor_semitrailer")
    method = Integrator.parse(integrator)
    engine_model = mj.compiled(model)
    engine_model.m.opt.timestep, engine_model.m.opt.integrator = 1e-3, method.mjt
    plan = road_plan(engine_model, _smooth_road(0.01, model.input_names), 500, 1e-3)
    driven = step_loop(engine_model, plan, _advance(method), drives=True)
    idle = step_loop(engine_model, plan, _advance(method), drives=False)
    cmap = engine_model.cmap
    assert_close("q", cmap.q(idle.qpos), cmap.q(driven.qpos), EXACT)
    assert_close("q''", cmap.v(idle.qacc), cmap.v(driven.qacc), EXACT)


def test_benchmark_measures_both():
    b = mujoco_step_benchmark(t_end=0.2, repeats=1)
    assert b.name == "mujoco-step" and b.target_ratio == 1.5
    assert b.seconds > 0.0 and b.baseline_seconds > 0.0


# -- bad input -----------------------------------------------------------------------------
def test_unknown_integrator_is_bad_input(vehicle):
    with pytest.raises(BadInput, match="not a MuJoCo integrator") as info:
        mj.simulate(vehicle, Excitation.zero(("u1", "u2")), t_end=0.01, dt=1e-3,
                    integrator="leapfrog")
    assert "\n" not in str(info.value)


def test_anchor_is_the_half_car_only():
    with pytest.raises(BadInput, match="half_car vehicle only"):
        mj.build(load_vehicle("quarter_car"), mjcf=mj.MJCF_PATH)


def test_anchor_parameter_without_element_is_bad_input(vehicle):
    model = _with_bump_stop(vehicle)
    with pytest.raises(BadInput, match="parameter c5 of half_car has no element"):
        mj.build(model, mjcf=mj.MJCF_PATH)


def _with_bump_stop(vehicle):
    """The half car with a second spring (c5) in parallel with the front suspension."""
    extra = dict(vehicle.parameters)
    extra["c5"] = Parameter("c5", 1.0e4, "N/m", "a bump stop the MJCF does not have")
    elements = vehicle.elements + (dataclasses.replace(vehicle.elements[2], name="bump_stop",
                                                       stiffness="c5", damping=None),)
    return dataclasses.replace(vehicle, parameters=extra, elements=elements)


@pytest.mark.crosscheck
def test_crosscheck_generated_model_takes_an_extra_element(vehicle):
    """What the hand-written file cannot hold, the generator builds: a parallel bump stop."""
    model = _with_bump_stop(vehicle)
    _assert_matrices(mj.matrices(model), assemble(model), "half car with a bump stop")


def test_slanted_element_is_bad_input(vehicle):
    points = tuple(dataclasses.replace(p, x="-b1 + 0.1") if p.name == "body_front" else p
                   for p in vehicle.points)
    with pytest.raises(BadInput, match="suspension_front.*would not be vertical") as info:
        mj.build(dataclasses.replace(vehicle, points=points))
    assert "\n" not in str(info.value)


def test_element_inside_one_body_is_bad_input(vehicle):
    inside = dataclasses.replace(vehicle.elements[2], name="brace", a="body_front",
                                 b="body_rear")
    with pytest.raises(BadInput, match="brace: both ends"):
        mj.build(dataclasses.replace(vehicle, elements=vehicle.elements + (inside,)))


def test_anchor_missing_element_is_bad_input(vehicle, tmp_path: Path):
    broken = tmp_path / "half_car.xml"
    broken.write_text(mj.MJCF_PATH.read_text().replace('name="tyre_rear"', 'name="tyre_back"'))
    with pytest.raises(BadInput, match="no tendon named 'tyre_rear' for parameter c2"):
        mj.build(vehicle, mjcf=broken)


def test_compile_failure_is_bad_input(vehicle):
    """A pitch inertia of 1e-20 kg m^2 is below MuJoCo's smallest value."""
    with pytest.raises(BadInput, match="does not compile") as info:
        mj.build(vehicle.with_values({"J": 1e-20}))
    assert "\n" not in str(info.value)


def test_excitation_with_loads_is_bad_input(vehicle):
    """The engines apply road inputs only: a load history is refused, never dropped."""
    zero = Excitation.zero(("u1", "u2"))

    def function(t):
        sample = zero(t)
        return InputSample(sample.u, sample.ud, sample.udd, np.ones((len(t), 1)))
    loaded = Excitation(("u1", "u2"), function, "a load", loads=("body_force",))
    with pytest.raises(BadInput, match="drives the loads body_force"):
        mj.simulate(vehicle, loaded, t_end=0.01, dt=1e-3)
    from harness.engines import exudyn as ex

    with pytest.raises(BadInput, match="drives the loads body_force"):
        ex.simulate(vehicle, loaded, t_end=0.01, dt=1e-3)


def test_export_command_writes_the_shipped_file(tmp_path: Path, capsys):
    from harness.cli import main

    out = tmp_path / "three_axle.xml"
    assert main(["export", "--engine", "mujoco", "--vehicle", "three_axle", "--out",
                 str(out)]) == 0
    assert out.read_text() == mj.mjcf_file("generated/three_axle.xml").read_text()
    assert main(["export", "--engine", "exudyn"]) == 2
    assert capsys.readouterr().err.count("\n") == 1


@pytest.mark.parametrize(("t_end", "dt"), [(0.0, 1e-3), (1.0, 0.0), (1e-4, 1e-3),
                                           (float("nan"), 1e-3)])
def test_bad_grid_is_bad_input(vehicle, t_end, dt):
    with pytest.raises(BadInput):
        mj.simulate(vehicle, Excitation.zero(("u1", "u2")), t_end=t_end, dt=dt)
