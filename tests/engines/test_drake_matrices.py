"""The Drake plant's matrices, coordinate map and equilibrium against the deformation-method
assembler, the engine interface, and what the plant refuses.

Every comparison goes through ``assert_close`` with a named tolerance (``Tolerance``: name,
value, reason); every kind of check has a negative control that must fail.
"""

from __future__ import annotations

import dataclasses
import textwrap

import numpy as np
import pytest
from shared_tolerances import EIGENVALUE, MAPPING

from harness.analysis.linear import state_space
from harness.check.compare import Tolerance
from harness.engines import Engine, engine
from harness.engines import drake as dk
from harness.engines.drake.linearise import vehicle_matrices
from harness.equations.deformation import assemble
from harness.equations.matrices import MATRIX_NAMES
from harness.errors import BadInput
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




EQUILIBRIUM = Tolerance("DRAKE_EQUILIBRIUM_RTOL", 1e-12,
                        "residual acceleration at the reference pose over g: preloads solved "
                        "to round-off of weight-sized forces (measured 5e-14)")


GRAVITY_FREE = Tolerance("DRAKE_GRAVITY_FREE_RTOL", 1e-13,
                         "vertical springs with their points at the pitch axis' height: the "
                         "preload adds no geometric stiffness, only round-off differs "
                         "(measured 0)")


@pytest.fixture(scope="module")
def half_car():
    return load_vehicle("half_car")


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
    with pytest.raises(AssertionError, match="MAPPING_RTOL"):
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
    with pytest.raises(BadInput, match="elements.coupling: its ends are on two pitching bodies"):
        dk.build(model)
