"""Negative controls: for each kind of check, a source made deliberately wrong FAILS it.

Each control pairs a wrong source with the same source unchanged, which must PASS the same
check: a check that fails everything proves as little as one that passes everything.
"""

import dataclasses

import numpy as np
import pytest

from harness.analysis.linear import modes
from harness.check.compare import Verdict, compare_matrices, compare_modes
from harness.check.judgement import judge_responses
from harness.check.substeps import simulate, steps_of
from harness.equations.deformation import assemble
from harness.equations.matrices import MATRIX_NAMES
from harness.inputs.excitation import Excitation
from harness.inputs.scenarios import get_scenario
from harness.model.zoo import load_vehicle
from harness.sources import ENGINES, Source, engine_of, matrices_of

pytestmark = pytest.mark.crosscheck

#: The matrix fault: every entry of one matrix 1 ppm off (issue 11: caught at 1e-6).
MATRIX_FAULT = 1e-6
#: The response fault: the front suspension stiffness c3 0.1 % off inside the engine's model.
STIFFNESS_FAULT = 1e-3
#: c3 x 1.001 moves the response by 5.5e-4 (peak-normalised) on convergence-10. Every engine
#: steps at its own dt / k there (``harness.check.substeps``): MuJoCo's RK4 errs by 3e-7 at
#: the scenario's 1e-3 s (k = 1), Exudyn's generalized-alpha by 5.6e-6 at 1.25e-4 s (k = 8;
#: at 1e-3 s it erred by 3.6e-4 under a bound of 1.1e-3, which hid the fault), Drake's RK3 by
#: 2e-6 at 5e-4 s (k = 2).
@pytest.fixture(scope="module")
def vehicle():
    return load_vehicle()


def _omega_max(source, model):
    return 2 * np.pi * max(m.frequency_hz for m in modes(matrices_of(source, model)).modes)


def _judge(name, model, responses, omegas):
    """Judge engine ``responses`` to scenario ``name`` against the true vehicle ``model``."""
    scenario = get_scenario(name)
    return judge_responses(name, model, assemble(model), scenario.excitation(model),
                           smoothness=scenario.smoothness, t_end=scenario.duration,
                           dt=scenario.dt, responses=responses, omega_max=omegas)


def _simulate(engine, model, name, excitation=None):
    """The engine's response as the nightly job makes it: at its own step (the true
    vehicle's, also for a faulted ``model``), on the grid."""
    scenario = get_scenario(name)
    exc = excitation or scenario.excitation(model)
    return simulate(engine_of(engine), model, exc, t_end=scenario.duration, dt=scenario.dt,
                    steps=steps_of(load_vehicle()))


@pytest.mark.parametrize("engine", ENGINES, ids=lambda e: e.value)
@pytest.mark.parametrize("name", MATRIX_NAMES)
def test_matrix_one_ppm_off_fails(vehicle, engine, name):
    reference = assemble(vehicle)
    engine_matrices = matrices_of(engine, vehicle)
    assert compare_matrices(engine_matrices, reference).verdict is Verdict.PASS
    wrong = dataclasses.replace(engine_matrices, **{
        name: engine_matrices.matrix(name) * (1 + MATRIX_FAULT)})
    result = compare_matrices(wrong, reference)
    assert result.verdict is Verdict.FAIL and result.failing == (name,), result.errors


@pytest.mark.slow
@pytest.mark.parametrize("engine", ENGINES, ids=lambda e: e.value)
def test_stiffness_one_per_mille_off_fails_a_response_check(vehicle, engine):
    """c3 x 1.001 in the engine's own model; the reference stays the true vehicle."""
    wrong_model = load_vehicle(overrides={"c3": vehicle.values["c3"] * (1 + STIFFNESS_FAULT)})
    name = "convergence-10"
    good = _judge(name, vehicle, {engine.value: _simulate(engine, vehicle, name)},
                  {engine.value: _omega_max(engine, vehicle)})
    assert good.comparisons[0].verdict is Verdict.PASS, good.comparisons[0].worst
    bad = _judge(name, vehicle, {engine.value: _simulate(engine, wrong_model, name)},
                 {engine.value: _omega_max(engine, wrong_model)})
    comparison = bad.comparisons[0]
    assert comparison.verdict is Verdict.FAIL, (comparison.worst, comparison.tolerance)


@pytest.mark.parametrize("engine", ENGINES, ids=lambda e: e.value)
def test_flipped_coordinate_sign_fails(vehicle, engine):
    """The pitch's sign flipped in the engine's map: matrices, modes and response all fail."""
    pitch = vehicle.coordinate_names.index("q4")
    flip = np.ones(len(vehicle.coordinate_names))
    flip[pitch] = -1.0
    reference = assemble(vehicle)
    mats = matrices_of(engine, vehicle)
    p = np.diag(flip)
    wrong = dataclasses.replace(mats, M=p @ mats.M @ p, K=p @ mats.K @ p, S=p @ mats.S @ p,
                                G=p @ mats.G, H=p @ mats.H)
    assert compare_matrices(wrong, reference).verdict is Verdict.FAIL
    assert compare_modes(modes(wrong), modes(reference)).verdict is Verdict.FAIL
    name = "bump-10"
    response = _simulate(engine, vehicle, name)
    flipped = dataclasses.replace(response, q=response.q * flip, qd=response.qd * flip,
                                  qdd=response.qdd * flip)
    omegas = {engine.value: _omega_max(engine, vehicle)}
    assert _judge(name, vehicle, {engine.value: response}, omegas).comparisons[0].verdict \
        is Verdict.PASS
    assert _judge(name, vehicle, {engine.value: flipped}, omegas).comparisons[0].verdict \
        is Verdict.FAIL


@pytest.mark.parametrize("engine", ENGINES, ids=lambda e: e.value)
def test_road_one_step_late_fails(vehicle, engine):
    """The engine is driven by the road delayed by one step dt."""
    name = "smooth-bump-10"
    scenario = get_scenario(name)
    true_road = scenario.excitation(vehicle)
    late = Excitation(true_road.inputs, lambda t: true_road(np.asarray(t) - scenario.dt),
                      f"{true_road.description}, one step late")
    omegas = {engine.value: _omega_max(engine, vehicle)}
    on_time = _judge(name, vehicle, {engine.value: _simulate(engine, vehicle, name)}, omegas)
    assert on_time.comparisons[0].verdict is Verdict.PASS
    delayed = _judge(name, vehicle, {engine.value: _simulate(engine, vehicle, name, late)},
                     omegas)
    assert delayed.comparisons[0].verdict is Verdict.FAIL, delayed.comparisons[0].worst


def test_engines_are_hard_dependencies():
    """A missing engine is a failure here, never a skip."""
    for engine in ENGINES:
        assert matrices_of(engine, load_vehicle()).source == engine.value
    assert {e.value for e in ENGINES} >= {"mujoco", "exudyn"}
    assert Source.MUJOCO in ENGINES and Source.EXUDYN in ENGINES
