"""Time responses: every shipped scenario on every engine against the exact linear response,
engine against engine, and the observed orders of accuracy."""

import io

import numpy as np
import pytest

from harness.analysis.linear import exact_response, modes
from harness.check.compare import EXPECTED_ORDERS, Verdict, compare_responses, response_tolerance
from harness.check.convergence import study
from harness.cli import main
from harness.equations.deformation import assemble
from harness.inputs.scenarios import CONVERGENCE_SCENARIO, get_scenario, scenario_names
from harness.model.description import load_vehicle, vehicle_names
from harness.sources import ENGINES, Source, respond

#: Engine against engine: each is within its own bound of the exact response, so their
#: difference is within the sum of the two bounds (triangle inequality).
ENGINE_PAIR_FACTOR = 1.0


#: Every engine: a missing engine is a failure of the tests, never a skip.
ENGINES_HERE = ENGINES


@pytest.fixture(scope="module")
def vehicle():
    model = load_vehicle()
    mat = assemble(model)
    omega = 2 * np.pi * max(m.frequency_hz for m in modes(mat).modes)
    return model, mat, omega


@pytest.mark.crosscheck
@pytest.mark.parametrize("name", scenario_names())
def test_crosscheck_scenario_on_every_engine(vehicle, name):
    model, mat, omega = vehicle
    scenario = get_scenario(name)
    exc = scenario.excitation(model)
    ref = exact_response(mat, exc, t_end=scenario.duration, dt=scenario.dt, substeps=8)
    responses, tolerances = {}, {}
    for engine in ENGINES_HERE:
        resp = respond(engine, model, exc, t_end=scenario.duration, dt=scenario.dt)
        tol = response_tolerance(engine.value, resp.integrator, scenario.dt,
                                 scenario.smoothness, omega)
        result = compare_responses(name, resp, ref, tol)
        assert result.verdict is Verdict.PASS, (engine, result.worst, tol)
        np.testing.assert_array_equal(resp.t, ref.t)
        responses[engine], tolerances[engine] = resp, tol.value
    assert len(responses) == 2
    (a, ra), (b, rb) = responses.items()
    pair = compare_responses(name, rb, ra, None).worst
    bound = ENGINE_PAIR_FACTOR * (tolerances[a] + tolerances[b])
    assert pair <= bound, (pair, bound)


@pytest.mark.crosscheck
@pytest.mark.parametrize("vehicle_name", vehicle_names())
def test_crosscheck_every_vehicle_responds_like_the_assembler(vehicle_name):
    """Each shipped vehicle over a bump (its wheels delayed by their spacing) in both engines."""
    model = load_vehicle(vehicle_name)
    mat = assemble(model)
    omega = 2 * np.pi * max(m.frequency_hz for m in modes(mat).modes)
    scenario = get_scenario("bump-10")
    exc = scenario.excitation(model)
    ref = exact_response(mat, exc, t_end=scenario.duration, dt=scenario.dt, substeps=8)
    for engine in ENGINES:
        resp = respond(engine, model, exc, t_end=scenario.duration, dt=scenario.dt)
        tol = response_tolerance(engine.value, resp.integrator, scenario.dt,
                                 scenario.smoothness, omega)
        result = compare_responses(scenario.name, resp, ref, tol)
        assert result.verdict is Verdict.PASS, (vehicle_name, engine, result.worst, tol)


@pytest.mark.slow
@pytest.mark.crosscheck
@pytest.mark.parametrize(("source", "integrator"), list(EXPECTED_ORDERS))
def test_crosscheck_convergence_order(source, integrator):
    model = load_vehicle()
    scenario = get_scenario(CONVERGENCE_SCENARIO)
    result = study(model, scenario.excitation(model), scenario=scenario.name,
                   source=Source(source), integrator=integrator, t_end=scenario.duration)
    expected = EXPECTED_ORDERS[(source, integrator)]
    assert expected.low <= result.order <= expected.high, (result.order, result.errors)


@pytest.mark.slow
@pytest.mark.crosscheck
def test_crosscheck_half_sine_lowers_the_order():
    """u' jumps at the half-sine's ends: the input, not the engine, limits the order."""
    model = load_vehicle()
    rough, smooth = get_scenario("bump-10"), get_scenario(CONVERGENCE_SCENARIO)
    ladder = (4e-3, 2e-3, 1e-3)
    orders = [study(model, s.excitation(model), scenario=s.name, source=Source.EXUDYN,
                    integrator="generalized-alpha", t_end=s.duration, ladder=ladder).order
              for s in (rough, smooth)]
    assert orders[1] > 1.9
    rk4 = [study(model, s.excitation(model), scenario=s.name, source=Source.MUJOCO,
                 integrator="rk4", t_end=s.duration, ladder=ladder).order
           for s in (rough, smooth)]
    assert rk4[0] < 2.0 < 3.5 < rk4[1], rk4


def test_response_csv_columns(capsys):
    assert main(["response", "--scenario", "bump-10", "--source", "linear",
                 "--format", "csv"]) == 0
    text = capsys.readouterr().out
    head = text.splitlines()[0].split(",")
    assert head[:9] == ["t", "u1", "u2", "u1d", "u2d", "q1", "q2", "q3", "q4"]
    assert "acc_body_cg" in head and "travel_suspension_front" in head
    assert "force_tyre_rear" in head
    data = np.loadtxt(io.StringIO(text), delimiter=",", skiprows=1)
    assert data.shape == (3001, len(head))


def test_scenarios_command(capsys):
    assert main(["scenarios", "--format", "json"]) == 0
    assert capsys.readouterr().out.count('"name"') >= len(scenario_names())


@pytest.mark.parametrize("argv", [
    ["response", "--scenario", "moon", "--source", "linear"],
    ["response", "--scenario", "bump-10", "--source", "mujoco", "--integrator", "leapfrog"],
    ["response", "--scenario", "bump-10", "--source", "exudyn", "--integrator", "leapfrog"],
    ["response", "--scenario", "bump-10", "--source", "linear", "--dt", "-1"],
    ["response", "--scenario", "bump-10", "--source", "newton"],
])
def test_response_bad_input(capsys, argv):
    assert main(argv) == 2
    assert capsys.readouterr().err.count("\n") == 1
