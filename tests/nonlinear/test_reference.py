"""The nonlinear reference's own error bar (its two integrators' disagreement) and its statics."""

import numpy as np
import pytest

from harness.inputs.scenarios import get_scenario
from harness.model.zoo import load_vehicle
from harness.nonlinear import integrate
from harness.nonlinear.kinks import kink_times

#: The largest error bar the reference may carry [-]: a tenth of the tightest bound it serves,
#: the engines' 1e-8 .. 1e-7 at their finest steps (Exudyn at 2.5e-5 s on bump-10: 1.8e-7).
ERROR_BAR_LIMIT = 1e-9


def _bump(model, duration=1.0):
    scenario = get_scenario("bump-10")
    return integrate.respond(model, scenario.excitation(model), t_end=duration, dt=scenario.dt,
                             kinks=kink_times(scenario, model))


def test_the_two_integrators_agree_far_inside_the_tightest_bound():
    reference = _bump(load_vehicle("half_car"))
    assert reference.worst_error_bar < ERROR_BAR_LIMIT
    assert np.all(reference.error_bar > 0.0)  # two independent results, not one copied


def test_control_loose_integrators_show_in_the_error_bar(monkeypatch):
    monkeypatch.setattr(integrate, "RTOL", 1e-6)
    monkeypatch.setattr(integrate, "ATOL", 1e-9)
    assert _bump(load_vehicle("half_car")).worst_error_bar > ERROR_BAR_LIMIT


@pytest.mark.parametrize("name", ["half_car", "three_axle"])
def test_the_reference_pose_is_at_rest(name):
    """No road, from the reference pose: nothing moves (the free lengths hold it)."""
    model = load_vehicle(name)
    from harness.inputs.excitation import Excitation

    reference = integrate.respond(model, Excitation.zero(model.input_names), t_end=0.5,
                                  dt=1e-2)
    assert np.max(np.abs(reference.response.q)) < 1e-12


def test_control_unstretched_springs_let_the_body_sag():
    """Free lengths equal to the lengths at the pose (no preload): gravity moves it."""
    from harness.inputs.excitation import Excitation
    from harness.nonlinear.compiled import compiled
    from harness.nonlinear.equations import derive
    from harness.nonlinear.statics import statics

    model = load_vehicle("half_car")
    equations = derive(model)
    held = statics(model, equations, compiled(equations), integrate.STANDARD_GRAVITY)
    constants = held.constants.copy()
    constants[len(model.values):-1] = held.lengths
    sag = integrate.trajectory(model, Excitation.zero(model.input_names),
                               np.arange(51) * 1e-2, constants=constants,
                               method=integrate.METHODS[0])
    assert np.max(np.abs(sag.q)) > 1e-3
