"""The elements' tensions along the exact motion, and the tyres' lift-off report."""

import numpy as np

from harness.inputs.excitation import Excitation
from harness.inputs.profiles import HalfSine
from harness.inputs.scenarios import Scenario
from harness.model.zoo import load_vehicle
from harness.nonlinear.integrate import respond
from harness.nonlinear.kinks import kink_times
from harness.nonlinear.tension import lift_off, tensions

#: Static tensions are weight-sized sums [N]: round-off of a few 1e3 N.
TENSION_ATOL = 1e-9


def test_at_rest_every_element_carries_its_static_tension_and_no_tyre_lifts():
    model = load_vehicle("half_car")
    rest = respond(model, Excitation.zero(model.input_names), t_end=0.1, dt=0.01)
    assert np.allclose(tensions(model, rest.response, rest.statics), rest.statics.tensions,
                       rtol=0.0, atol=TENSION_ATOL)
    assert np.all(rest.statics.tensions < 0.0)  # every spring carries the body: compressed
    assert not lift_off(model, rest.response, rest.statics).any


def test_control_a_100_mm_bump_at_10_m_s_throws_both_wheels_off_the_road():
    """The tyre's static deflection is 2 cm (3.9 kN on 200 kN/m): a 100 mm half-sine bump
    1 m long at 10 m/s (rise in 50 ms) unloads the front tyre as the wheel is thrown up."""
    model = load_vehicle("half_car")
    scenario = Scenario("bump", HalfSine(0.1, 1.0, 1.0), 10.0, 1.0, 1e-3)
    exact = respond(model, scenario.excitation(model), t_end=1.0, dt=1e-3,
                    kinks=kink_times(scenario, model))
    off = lift_off(model, exact.response, exact.statics)
    assert off.share["tyre_front"] > 0.0 and off.share["tyre_rear"] > 0.0
    assert off.first["tyre_front"] < off.first["tyre_rear"]  # the front wheel meets it first
    assert "tyre_front" in off.describe()
