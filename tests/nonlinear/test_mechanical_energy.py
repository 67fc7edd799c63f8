"""The exact mechanical energy against a closed form: the pendulum of ``test_anchor`` (a body
pitching on two zero-length springs), whose energy is derived by hand, independently of the
reference's sympy objects.

With free lengths 0 the springs store ``c (z_b^2 + 2 b^2 (1 - cos theta))`` (``z_b`` the
body's height above the road, the cross terms of the two springs cancelling) and gravity
``m g z_b``; at rest in heave (``z_b = -m g / (2 c)``) and pitched by ``theta0`` the energy is
``2 c b^2 (1 - cos theta0) - (m g)^2 / (4 c)``, and the swing keeps it.
"""

from pathlib import Path

import numpy as np

from harness.engines.geometry import layout
from harness.inputs.excitation import Excitation
from harness.model.toml import load_model
from harness.nonlinear.energy import MechanicalEnergy
from harness.nonlinear.integrate import METHODS, STANDARD_GRAVITY, trajectory

PENDULUM = Path(__file__).with_name("pendulum.toml")
#: A large swing, as the anchor's: the energy's nonlinear terms (M(q), the lengths' and the
#: potential's dependence on theta) are all of order one.
THETA0 = 1.0
#: The closed form at the start is a sum of terms of order the swing's energy; round-off of the
#: compiled functions' evaluation stays near 1e-15 of it, so 1e-12 leaves margin.
CLOSED_FORM_RTOL = 1e-12
#: The swing's energy may drift this much [-, of the swing's energy]: DOP853 at rtol 1e-12
#: over two periods holds the pitch to 2.3e-12 of the swing (the anchor), the energy, quadratic
#: in the state, to about twice that; 1e-10 is the anchor's own bound.
SWING_DRIFT = 1e-10


def _setup():
    model = load_model(PENDULUM)
    v = model.values
    height = layout(model, "test").bodies[0].z
    rest = -height - v["m"] * STANDARD_GRAVITY / (2.0 * v["c"])
    energy = MechanicalEnergy(model, free_lengths=np.zeros(len(model.elements)))
    swing = 2.0 * v["c"] * v["b"] ** 2 * (1.0 - np.cos(THETA0))
    closed = swing - (v["m"] * STANDARD_GRAVITY) ** 2 / (4.0 * v["c"])
    return model, energy, rest, swing, closed


def test_the_energy_is_the_closed_form_and_the_swing_keeps_it():
    model, energy, rest, swing, closed = _setup()
    t = np.arange(2001) * 1e-3  # two periods and a third
    motion = trajectory(model, Excitation.zero(model.input_names), t,
                        constants=energy.constants, method=METHODS[0],
                        initial=np.array([rest, THETA0, 0.0, 0.0]))
    e = energy.of(motion)
    assert abs(e[0] - closed) < CLOSED_FORM_RTOL * swing
    assert np.max(np.abs(e - e[0])) < SWING_DRIFT * swing


def test_control_a_missing_kinetic_or_gravity_term_misses_the_closed_form():
    model, energy, rest, swing, closed = _setup()
    start = np.array([[rest, THETA0]])
    zero_u = np.zeros((1, 2))
    # moving at 0.1 rad/s the kinetic energy 1/2 J theta'^2 enters, and nothing else changes
    moving = energy(start, np.array([[0.0, 0.1]]), zero_u)[0]
    kinetic = 0.5 * model.values["J"] * 0.1 ** 2
    assert abs(moving - closed - kinetic) < CLOSED_FORM_RTOL * swing
    assert abs(moving - closed) > 1e3 * CLOSED_FORM_RTOL * swing
    # without gravity's potential the closed form is missed by m g z_b
    without = energy(start, np.zeros((1, 2)), zero_u)[0] - energy.gravity(start[0])
    assert abs(without - closed) > 1e3 * CLOSED_FORM_RTOL * swing
