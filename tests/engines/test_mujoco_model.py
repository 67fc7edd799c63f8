"""The MuJoCo model generated from a description: its MJCF, the coordinate mapping, the
shipped files,
the hand-written anchor, and bad model input.

Tests that compare the engine with the assembler are marked ``crosscheck``.
"""

from __future__ import annotations

import dataclasses
from pathlib import Path

import mujoco
import numpy as np
import pytest
from mujoco_support import EXACT, EXPORTED_QACC, assert_matrices, smooth_road
from mujoco_support import reference as reference  # a fixture
from mujoco_support import vehicle as vehicle  # a fixture
from shared_tolerances import MAPPING, MAPPING_STEP

from harness.check.compare import Tolerance, relative_error
from harness.engines import engine
from harness.engines import mujoco as mj
from harness.equations.deformation import assemble
from harness.equations.matrices import MATRIX_NAMES
from harness.errors import BadInput
from harness.model.description import Motion, Parameter
from harness.model.kinematics import point_motion
from harness.model.zoo import load_vehicle, vehicle_names
from harness.releases.lock import read_lock
from harness.testing import assert_close

PLAIN_MJCF_QACC = Tolerance("PLAIN_MJCF_QACC_ATOL", 1e-9, "the hand-written MJCF's "
                            "springlengths are printed to 7-12 digits (measured 1.5e-10 m/s^2)")
ANCHOR = Tolerance("ANCHOR_RTOL", 1e-12, "the generated and the hand-written half car are the "
                   "same MuJoCo model (same bodies, sites, tendons, values): round-off of "
                   "differently ordered sums at most (measured 0)")
MJCF_DEFAULTS = Tolerance("MJCF_DEFAULTS_RTOL", 1e-11, "the shipped MJCF's numbers are the "
                          "TOML defaults printed to 12 digits (springlengths)")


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
    q[index] = MAPPING_STEP if index == 3 else 1.0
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
        q[j] = MAPPING_STEP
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


@pytest.mark.crosscheck
def test_crosscheck_reference_point_at_the_front_axle(vehicle):
    """Same name, other geometry: modelled by its geometry, so the matrices still agree."""
    # the half car described from its front axle, under the half car's own name
    moved = dataclasses.replace(load_vehicle("half_car_front_reference"), name="half_car")
    reference = assemble(moved)
    assert relative_error(reference.M, assemble(vehicle).M) > 0.1  # other coordinates indeed
    assert_matrices(mj.matrices(moved), reference, "reference point at the front axle")


#: Whether the installed MuJoCo is the lock's, whose ``MjSpec.to_xml`` wrote the shipped files;
#: another release writes the same model in other words (3.3.x leaves out the compiler's
#: default ``inertiafromgeom``, for one).
LOCK_MUJOCO = mujoco.__version__ == read_lock().pins.get("mujoco")


def assert_same_model(ours: str, theirs: str, what: str) -> None:
    """The two MJCF texts compile to the same model: every array and option of ``MjModel``."""
    a, b = (mujoco.MjModel.from_xml_string(text) for text in (ours, theirs))
    for owner, x, y in (("", a, b), ("opt.", a.opt, b.opt)):
        for name in dir(x):
            value = getattr(x, name)
            if not name.startswith("_") and isinstance(value, np.ndarray | int | float):
                np.testing.assert_array_equal(value, getattr(y, name),
                                              err_msg=f"{what}: {owner}{name}")


@pytest.mark.parametrize("name", vehicle_names())
def test_shipped_mjcf_is_the_exporters_output(name):
    shipped = mj.mjcf_file(f"generated/{name}.xml")
    exported = mj.export_xml(load_vehicle(name))
    assert_same_model(exported, shipped.read_text(), f"{name} exported vs shipped")
    if LOCK_MUJOCO:  # the text itself, as the lock's MuJoCo writes it
        assert shipped.read_text() == exported, (
            f"{shipped} is stale: crosscheck export --engine mujoco --vehicle {name} "
            f"--out {shipped}")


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
    road = smooth_road(0.01)
    for integrator in ("rk4", "euler"):
        ours = mj.simulate(vehicle, road, t_end=1.0, dt=1e-3, integrator=integrator)
        theirs = mj.simulate(vehicle, road, t_end=1.0, dt=1e-3, integrator=integrator,
                             mjcf=mj.MJCF_PATH)
        assert_close(f"{integrator} q generated vs hand-written", ours.q, theirs.q, ANCHOR)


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
    assert_matrices(mj.matrices(model), assemble(model), "half car with a bump stop")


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


def test_export_command_writes_the_shipped_file(tmp_path: Path, capsys):
    from harness.cli import main

    out = tmp_path / "three_axle.xml"
    assert main(["export", "--engine", "mujoco", "--vehicle", "three_axle", "--out",
                 str(out)]) == 0
    shipped = mj.mjcf_file("generated/three_axle.xml").read_text()
    assert_same_model(out.read_text(), shipped, "three_axle written vs shipped")
    assert out.read_text() == shipped or not LOCK_MUJOCO
    assert main(["export", "--engine", "exudyn"]) == 2
    assert capsys.readouterr().err.count("\n") == 1
