"""Time responses: every shipped scenario on every engine against the exact linear response,
engine against engine, and the observed orders of accuracy."""

import dataclasses
import io

import numpy as np
import pytest

from harness.analysis.linear import modes
from harness.check.compare import EXPECTED_ORDERS, Verdict
from harness.check.convergence import DEFAULT_LADDER, study
from harness.check.judgement import judge_responses
from harness.check.tolerances import CONVERGENCE_LADDERS
from harness.cli import main
from harness.equations.deformation import assemble
from harness.inputs.scenarios import CONVERGENCE_SCENARIO, get_scenario, scenario_names
from harness.model.zoo import load_vehicle, vehicle_names
from harness.sources import ENGINES, Source, matrices_of, respond

#: Engine against engine: each is within its own bound of the exact response, so their
#: difference is within the sum of the two bounds (triangle inequality).
ENGINE_PAIR_FACTOR = 1.0


#: Every engine: a missing engine is a failure of the tests, never a skip.
ENGINES_HERE = ENGINES


#: The random roads' exact references cost ~10 s each (thousands of cosines per sample).
SLOW_SCENARIOS = ("iso-b-20", "iso-d-10")


def _omegas(model):
    """Each engine's highest natural frequency from its own matrices [rad/s]."""
    return {e.value: 2 * np.pi * max(m.frequency_hz for m in modes(matrices_of(e, model)).modes)
            for e in ENGINES}


def _judge(model, scenario):
    """Every engine's response to ``scenario``, judged as the nightly job judges it."""
    exc = scenario.excitation(model)
    responses = {e.value: respond(e, model, exc, t_end=scenario.duration, dt=scenario.dt)
                 for e in ENGINES_HERE}
    return responses, judge_responses(
        scenario.name, model, assemble(model), exc, smoothness=scenario.smoothness,
        t_end=scenario.duration, dt=scenario.dt, responses=responses,
        omega_max=_omegas(model))


@pytest.fixture(scope="module")
def vehicle():
    return load_vehicle()


@pytest.mark.crosscheck
@pytest.mark.parametrize("name", [pytest.param(n, marks=pytest.mark.slow) if n in SLOW_SCENARIOS
                                  else n for n in scenario_names()])
def test_crosscheck_scenario_on_every_engine(vehicle, name):
    responses, judged = _judge(vehicle, get_scenario(name))
    assert len(judged.comparisons) == len(ENGINES) >= 2
    for result in judged.comparisons:
        assert result.verdict is Verdict.PASS, (result.source, result.worst, result.tolerance)
        np.testing.assert_array_equal(responses[result.source].t, judged.reference.response.t)
    assert_pairs_within_their_bounds(judged)


def assert_pairs_within_their_bounds(judged) -> None:
    """Every pair of engines: their difference within the sum of their two bounds."""
    bound = {c.source: c.tolerance.value for c in judged.comparisons}
    pairs = {(p.reference, p.source) for p in judged.cross}
    assert len(pairs) == len(bound) * (len(bound) - 1) // 2, pairs
    for pair in judged.cross:
        limit = ENGINE_PAIR_FACTOR * (bound[pair.source] + bound[pair.reference])
        assert pair.worst <= limit, (pair.source, pair.reference, pair.worst, limit)


@pytest.mark.crosscheck
def test_crosscheck_pair_check_catches_one_engine_off(vehicle):
    """Negative control: one engine's response 1 % too large fails its pairs with the others."""
    scenario = get_scenario("bump-10")
    responses, judged = _judge(vehicle, scenario)
    off = next(iter(responses))
    responses[off] = dataclasses.replace(responses[off], q=responses[off].q * 1.01)
    exc = scenario.excitation(vehicle)
    wrong = judge_responses(scenario.name, vehicle, assemble(vehicle), exc,
                            smoothness=scenario.smoothness, t_end=scenario.duration,
                            dt=scenario.dt, responses=responses, omega_max=_omegas(vehicle))
    with pytest.raises(AssertionError, match=off):
        assert_pairs_within_their_bounds(wrong)


@pytest.mark.crosscheck
@pytest.mark.parametrize("vehicle_name", vehicle_names())
def test_crosscheck_every_vehicle_responds_like_the_assembler(vehicle_name):
    """Each shipped vehicle over a bump (its wheels delayed by their spacing) in both engines."""
    _, judged = _judge(load_vehicle(vehicle_name), get_scenario("bump-10"))
    for result in judged.comparisons:
        assert result.verdict is Verdict.PASS, (vehicle_name, result.source, result.worst,
                                                result.tolerance)


@pytest.mark.slow
@pytest.mark.crosscheck
@pytest.mark.parametrize(("source", "integrator"), list(EXPECTED_ORDERS))
def test_crosscheck_convergence_order(source, integrator):
    model = load_vehicle()
    scenario = get_scenario(CONVERGENCE_SCENARIO)
    result = study(model, scenario.excitation(model), scenario=scenario.name,
                   source=Source(source), integrator=integrator, t_end=scenario.duration,
                   ladder=CONVERGENCE_LADDERS.get(source, DEFAULT_LADDER))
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
