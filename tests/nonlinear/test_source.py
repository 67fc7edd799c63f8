"""The nonlinear reference as a source: matrices and responses behind ``harness.sources``."""

import numpy as np

from harness.check.reference import reference
from harness.cli import main
from harness.equations.deformation import assemble
from harness.equations.matrices import MATRIX_NAMES
from harness.inputs.scenarios import get_scenario
from harness.model.zoo import load_vehicle
from harness.nonlinear.kinks import kink_times
from harness.sources import Source, matrices_of, respond

#: The linearisation is symbolic, evaluated in float: equal to round-off of a few products
#: (measured 0 .. 2e-16 over the zoo).
EXACT_RTOL = 1e-14


def test_its_matrices_are_the_deformation_methods():
    model = load_vehicle("half_car")
    mine, paper = matrices_of(Source.NONLINEAR, model), matrices_of(Source.DEFORMATION, model)
    for name in MATRIX_NAMES:
        scale = np.max(np.abs(paper.matrix(name)))
        assert np.max(np.abs(mine.matrix(name) - paper.matrix(name))) <= EXACT_RTOL * scale


def test_its_response_is_the_exact_motion_and_a_bad_integrator_is_one_line(capsys):
    model = load_vehicle("quarter_car")  # translates only: the exact motion is linear
    scenario = get_scenario("smooth-bump-10")
    exact = respond(Source.NONLINEAR, model, scenario.excitation(model), t_end=1.0,
                    dt=scenario.dt, kinks=kink_times(scenario, model))
    linear = reference(assemble(model), scenario.excitation(model), t_end=1.0, dt=scenario.dt,
                       target=1e-10)
    gap = np.max(np.abs(exact.q - linear.response.q)) / np.max(np.abs(exact.q))
    # equal to the linear reference's own error (Richardson's estimate, 1.1e-8 here)
    assert exact.source == "nonlinear" and gap <= 2 * linear.error_estimate
    assert main(["response", "--scenario", "bump-10", "--source", "nonlinear",
                 "--integrator", "rk4"]) == 2
    assert "the nonlinear source integrates by DOP853" in capsys.readouterr().err


def test_control_a_stiffer_vehicle_has_other_matrices():
    model = load_vehicle("half_car")
    stiff = matrices_of(Source.NONLINEAR, model.with_values({"c3": 1.01 * model.values["c3"]}))
    paper = matrices_of(Source.DEFORMATION, model)
    assert np.max(np.abs(stiff.S - paper.S)) > 1e6 * EXACT_RTOL * np.max(np.abs(paper.S))


def test_a_body_on_dampers_only_is_one_line(capsys):
    """No suspension spring: nothing holds the body up against gravity."""
    assert main(["response", "--scenario", "bump-10", "--source", "nonlinear",
                 "--vehicle", "quarter_car", "--set", "cs=0"]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "the springs cannot hold the reference pose" in err[0]
