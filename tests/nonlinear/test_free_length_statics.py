"""The exact reference with given free lengths: its static equilibrium, the linearisation
there, and the motion measured from it."""

from pathlib import Path

import numpy as np
import pytest

from harness.engines.geometry import layout
from harness.equations.deformation import assemble
from harness.errors import BadInput
from harness.inputs.excitation import Excitation
from harness.model.toml import load_model, model_from_dict
from harness.model.zoo import load_vehicle
from harness.nonlinear.compiled import compiled
from harness.nonlinear.equations import derive
from harness.nonlinear.integrate import STANDARD_GRAVITY, exact_motion
from harness.nonlinear.linearise import linearise, linearise_at, paper_gap_entries
from harness.nonlinear.statics import EQUILIBRIUM_RTOL, statics
from harness.sources import paper_exact, reference_matrices

FREE = Path(__file__).with_name("free.toml")
#: The closed-form sag against Newton's: both exact, so round-off of 0.3 m lengths [m].
SAG_ATOL = 1e-14
#: Static tensions against their closed forms [-]: sums of weights, exact up to round-off.
TENSION_RTOL = 1e-12
#: The test vehicle settles visibly off its described pose [m, rad]: 41 mm of body heave and
#: 7.76 mrad of pitch (measured); these bounds hold a solver that stayed put for a failure.
SAG_AT_LEAST, PITCH_AT_LEAST = 0.03, 5e-3
#: The front suspension's tension against its share of the body's weight by moments [-]:
#: the pitched body tilts its lines and shifts its arms by cos(7.76 mrad), 3e-5; 1e-4 holds it.
SHARE_RTOL = 1e-4
#: The numeric linearisation at the described pose against sympy's symbolic one, relative to
#: each matrix's largest entry [-]: the same derivatives compiled, round-off (measured 1e-15).
LINEARISATION_RTOL = 1e-14
#: The paper's matrices are this close to the linearisation at the equilibrium at most [-]:
#: a pitch of 7.76 mrad changes K44 by sin^2, 6e-5, and the lines' tilt S by less; 1e-3 tells
#: a gap of the pose from a linearisation of another vehicle.
PAPER_GAP_AT_MOST = 1e-3
#: At rest in the equilibrium on a still road the motion stays put [m, m/s]: the residual
#: force EQUILIBRIUM_RTOL of the weight over 0.2 s moves it by about 2e-13 m (estimated); a
#: start at the described pose would fall by centimetres.
STILL_ATOL, STILL_RATE_ATOL = 1e-12, 1e-10
#: The hand formula of K44's gap, relative [-]: it leaves out the lines' tilt, 4e-7 of K44.
HAND_RTOL = 1e-2
#: The potential's gradient at the equilibrium, relative to the weight [-]: central
#: differences at 1e-6 m of a 6.4 kN weight's potential, round-off eps W L / h, about 1e-9
#: of W (estimated).
GRADIENT_RTOL = 1e-6


def _held(model):
    equations = derive(model)
    return statics(model, equations, compiled(equations), STANDARD_GRAVITY)


def _quarter_car(lengths: dict[str, float]):
    """The quarter car with the given free lengths [m] on its two springs."""
    import tomllib

    data = tomllib.loads(open(load_vehicle("quarter_car").origin, encoding="utf-8").read())
    for row in data["elements"]:
        row["free_length"] = lengths[row["name"]]
    return model_from_dict(data, "quarter car with free lengths")


def test_the_quarter_car_sags_by_m_g_over_c():
    plain = load_vehicle("quarter_car")
    described = {e.name: e.length for e in layout(plain, "nonlinear").elements}
    model = _quarter_car(described)  # the described lengths unloaded: it sags by m g / c
    held, v, g = _held(model), model.values, STANDARD_GRAVITY
    wheel = -(v["mw"] + v["mb"]) * g / v["ct"]
    body = wheel - v["mb"] * g / v["cs"]
    assert held.iterations > 0
    np.testing.assert_allclose(held.pose, [wheel, body], rtol=0, atol=SAG_ATOL)
    np.testing.assert_allclose(held.tensions, [-(v["mw"] + v["mb"]) * g, -v["mb"] * g],
                               rtol=TENSION_RTOL)


def test_the_half_car_settles_off_its_described_pose():
    model = load_model(FREE)
    held = _held(model)
    functions = compiled(derive(model))
    residual = functions.forcing(held.pose, np.zeros(4), np.zeros(4), held.constants).ravel()
    weight = sum(model.values[m] for m in ("m1", "m2", "m3")) * STANDARD_GRAVITY
    assert np.max(np.abs(residual)) <= EQUILIBRIUM_RTOL * weight
    assert held.pose[2] < -SAG_AT_LEAST and abs(held.pose[3]) > PITCH_AT_LEAST
    np.testing.assert_array_equal(held.free_lengths, [0.31, 0.31, 0.72, 0.69])
    # each suspension holds its share of the body's weight, by moments about the other axle
    v = model.values
    front = v["m3"] * STANDARD_GRAVITY * v["b2"] / (v["b1"] + v["b2"])
    assert held.tensions[2] == pytest.approx(-front, rel=SHARE_RTOL)


def test_the_described_pose_needs_no_solve():
    held = _held(load_vehicle("half_car"))
    assert held.iterations == 0 and not held.pose.any()


def test_the_default_free_lengths_given_give_the_described_pose():
    """Given the free lengths the default statics computes, Newton stays at the described
    pose: the two routes describe one vehicle."""
    plain = load_vehicle("quarter_car")
    model = _quarter_car(dict(zip((e.name for e in plain.elements), _held(plain).free_lengths,
                                  strict=True)))
    np.testing.assert_allclose(_held(model).pose, 0.0, atol=SAG_ATOL)


def test_a_spring_too_short_to_hold_is_refused():
    described = {e.name: e.length for e in layout(load_vehicle("quarter_car"),
                                                  "nonlinear").elements}
    soft = _quarter_car({**described, "suspension": 1e-3})  # the body falls through the wheel
    with pytest.raises(BadInput) as info:
        _held(soft)
    assert "\n" not in str(info.value) and "suspension turned over" in str(info.value)


def test_the_linearisation_at_the_described_pose_is_the_symbolic_one():
    model = load_vehicle("half_car")
    symbolic, numeric = linearise(model), linearise_at(model, _held(model))
    for letter in "MKSGH":
        scale = np.max(np.abs(symbolic.matrix(letter)))
        assert (np.max(np.abs(numeric.matrix(letter) - symbolic.matrix(letter)))
                <= LINEARISATION_RTOL * scale)


def test_the_reference_is_the_linearisation_at_the_equilibrium():
    model = load_model(FREE)
    assert not paper_exact(model)
    reference = reference_matrices(model)
    assert reference.source == "nonlinear"
    np.testing.assert_array_equal(reference.pose, _held(model).pose)
    gaps = paper_gap_entries(model, reference)
    assert {g.matrix for g in gaps} >= {"S"}  # the paper linearises at the described pose
    assert all("numeric" in g.term for g in gaps)
    assert max(g.relative for g in gaps) < PAPER_GAP_AT_MOST
    assert assemble(model).pose is None


def test_the_motion_starts_at_rest_in_the_equilibrium():
    model = load_model(FREE)
    t = np.arange(201) * 1e-3
    still = exact_motion(model, Excitation.zero(model.input_names), t)
    assert np.max(np.abs(still.q)) < STILL_ATOL and np.max(np.abs(still.qd)) < STILL_RATE_ATOL


def test_the_papers_pitch_damping_misses_cos_squared_of_the_sag_pitch():
    """A hand check of the gap: a suspension at x moves by x sin(theta), at the rate
    x cos(theta0) theta' about the equilibrium, so the exact K44 is the paper's times
    cos^2(theta0) (to the tilt of the lines, 4e-7 of it here)."""
    model = load_model(FREE)
    reference = reference_matrices(model)
    v, theta = model.values, reference.pose[3]
    paper = v["k3"] * v["b1"] ** 2 + v["k4"] * v["b2"] ** 2
    assert assemble(model).K[3, 3] == pytest.approx(paper, rel=1e-15)
    assert reference.K[3, 3] - paper == pytest.approx(-paper * np.sin(theta) ** 2, rel=HAND_RTOL)


def test_energy_and_tensions_are_measured_from_the_equilibrium():
    """At rest in the reference pose the potential is stationary (the equilibrium) and each
    tension is the static one: both read the coordinates from the equilibrium."""
    from harness.nonlinear.energy import MechanicalEnergy
    from harness.nonlinear.tension import tensions

    model = load_model(FREE)
    energy, held = MechanicalEnergy(model), _held(model)
    zero, u = np.zeros((1, 4)), np.zeros((1, 2))
    h = 1e-6
    gradient = [(energy(zero + h * e, zero, u)[0] - energy(zero - h * e, zero, u)[0]) / (2 * h)
                for e in np.eye(4)[:, None, :]]
    weight = sum(model.values[m] for m in ("m1", "m2", "m3")) * STANDARD_GRAVITY
    assert np.max(np.abs(gradient)) < GRADIENT_RTOL * weight
    still = exact_motion(model, Excitation.zero(model.input_names), np.arange(3) * 1e-3)
    np.testing.assert_allclose(tensions(model, still, held)[0], held.tensions,
                               rtol=TENSION_RTOL)


def test_an_unstable_equilibrium_is_refused_and_a_stable_one_is_not():
    """The stability guard on its own: the test vehicle's equilibrium with its stiffness
    turned over (forcing_q negated, S negative definite) is refused in one line; the honest
    one, the control, is kept."""
    import dataclasses

    from harness.nonlinear import statics as module

    model = load_model(FREE)
    equations = derive(model)
    functions = compiled(equations)
    held = _held(model)
    kept = module._at(model, equations, functions, held.constants, held.pose, 0)
    np.testing.assert_array_equal(kept.pose, held.pose)
    flipped = dataclasses.replace(functions, forcing_q=lambda *a: -functions.forcing_q(*a))
    with pytest.raises(BadInput) as info:
        module._at(model, equations, flipped, held.constants, held.pose, 0)
    assert "\n" not in str(info.value) and "is not stable" in str(info.value)
