"""The nonlinear reference against an exact closed form: a body pitching on two zero-length
springs (``pendulum.toml``), whose pitch is a pendulum and whose heave stays at rest.

With free lengths 0 the springs' potential is ``c (H + z)^2 + 2 c b^2 (1 - cos theta)``
(H the body's height above the road, the cross terms of the two springs cancelling), so the
heave rests at ``z* = -H - m g / (2 c)`` whatever the pitch, and the pitch from ``theta0`` at rest
is ``theta(t) = 2 arcsin(k sn(K(k) - omega0 t | k^2))`` with ``k = sin(theta0 / 2)`` and
``omega0^2 = 2 c b^2 / J``: Jacobi's elliptic sine, derived by hand, independent of the
reference's sympy equations and of scipy's integrators.
"""

from pathlib import Path

import numpy as np
import pytest
import scipy.special

from harness.engines.geometry import layout
from harness.inputs.excitation import Excitation
from harness.model.toml import load_model
from harness.nonlinear.integrate import METHODS, STANDARD_GRAVITY, trajectory

#: The issue's bound for the reference against the closed form [-, of the amplitude].
ANCHOR_RTOL = 1e-10
#: A large swing: K(k) is 5.6 % above pi / 2, so a linear pendulum would be a period off.
THETA0 = 1.0
PENDULUM = Path(__file__).with_name("pendulum.toml")


def _exact(model, t):
    v = model.values
    omega0 = np.sqrt(2.0 * v["c"] * v["b"] ** 2 / v["J"])
    k2 = np.sin(THETA0 / 2.0) ** 2
    sn, *_ = scipy.special.ellipj(scipy.special.ellipk(k2) - omega0 * t, k2)
    height = layout(model, "test").bodies[0].z
    rest = -height - v["m"] * STANDARD_GRAVITY / (2.0 * v["c"])
    return rest, 2.0 * np.arcsin(np.sqrt(k2) * sn)


def _swing(model, method, t, *, stiffness_error=1.0):
    values = dict(model.values)
    values["c"] *= stiffness_error
    constants = np.array([*values.values(), 0.0, 0.0, STANDARD_GRAVITY])
    rest, _ = _exact(model, t[:1])
    return trajectory(model, Excitation.zero(model.input_names), t, constants=constants,
                      method=method, initial=np.array([rest, THETA0, 0.0, 0.0]))


@pytest.mark.parametrize("method", METHODS)
def test_pitch_is_the_elliptic_pendulum_and_heave_stays(method):
    model = load_model(PENDULUM)
    t = np.arange(2001) * 1e-3  # two periods and a third
    response = _swing(model, method, t)
    rest, theta = _exact(model, t)
    assert np.max(np.abs(response.q[:, 1] - theta)) / THETA0 < ANCHOR_RTOL
    assert np.max(np.abs(response.q[:, 0] - rest)) / abs(rest) < ANCHOR_RTOL


def test_control_a_stiffness_off_by_1e_8_fails_the_anchor():
    """The anchor resolves a change far below any engine's error: 1e-8 on c moves the
    pitch by about 1e-8 of the swing after two periods, beyond ANCHOR_RTOL."""
    model = load_model(PENDULUM)
    t = np.arange(2001) * 1e-3
    response = _swing(model, METHODS[0], t, stiffness_error=1.0 + 1e-8)
    _, theta = _exact(model, t)
    assert np.max(np.abs(response.q[:, 1] - theta)) / THETA0 > ANCHOR_RTOL
