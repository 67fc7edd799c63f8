"""Engines on large roads against the nonlinear reference, by the integrator terms alone."""

import dataclasses

import numpy as np
import pytest

from harness.analysis.linear import modes
from harness.check.compare import Verdict
from harness.check.faults import Fault, FaultKind, FaultyEngine, catalogue, find_fault
from harness.check.judgement import judge_responses
from harness.check.large_roads import (
    LARGE_ROADS,
    LINEAR_TARGET,
    check_large_road,
    large_road,
)
from harness.check.reference import reference as linear_reference
from harness.check.substeps import simulate
from harness.engines import engine
from harness.equations.deformation import assemble
from harness.errors import BadInput
from harness.inputs.scenarios import get_scenario
from harness.model.zoo import load_vehicle

ENGINES = ("mujoco", "exudyn", "drake")


@pytest.mark.crosscheck
@pytest.mark.slow
@pytest.mark.parametrize("road", ["bump-100", "kerb-150"])
def test_every_engine_follows_the_exact_nonlinear_motion(road):
    check = check_large_road(load_vehicle("half_car"), large_road(road),
                             [engine(n) for n in ENGINES])
    assert check.error_bar_ok
    assert check.verdict is Verdict.PASS, [(c.source, c.worst, c.tolerance.value)
                                           for c in check.comparisons]
    # no geometric floor: each bound is the step's alone
    assert all("no geometric floor" in c.tolerance.reason for c in check.comparisons)
    if road == "kerb-150":
        # the control: the linear reference is 3e-3 of the peak from the exact motion on a
        # 150 mm kerb, above every engine's bound: only the nonlinear reference can judge there
        assert check.linear_gap > max(c.tolerance.value for c in check.comparisons)


@pytest.mark.crosscheck
@pytest.mark.slow
def test_control_a_damping_fault_inside_exudyn_fails_the_large_bump():
    model = load_vehicle("half_car")
    fault = find_fault(catalogue(model, parameter_size=0.05), "k3")
    check = check_large_road(model, large_road("bump-100"),
                             [FaultyEngine(engine("exudyn"), fault)])
    assert check.verdict is Verdict.FAIL


#: The height fault: the front suspension's body point 3 mm above the pitch axis inside MuJoCo.
HEIGHT_FAULT = Fault("height-body_front", FaultKind.HEIGHT, 3e-3, "raised 3 mm",
                     ("body_front",))


def _kerb_climb():
    """The kerb's first 0.8 s (its climb), for the cost of the reference."""
    return dataclasses.replace(large_road("kerb-150"), duration=0.8)


@pytest.mark.crosscheck
@pytest.mark.slow
def test_a_wrong_height_fails_the_large_road_but_not_the_small_bump():
    """Measured: bump-10 1.5e-3 against 4.8e-3 (MuJoCo's RK4 error on the C0 bump, which the
    height leaves unchanged, under the fitted floor), the kerb's climb 4.5e-5 against 6.8e-7.
    Not every linear check is blind to it: on ``convergence-10`` (1.5e-4 against 8.1e-7) the
    raised point's preload shows as a geometric stiffness ``-T h``, linear in the amplitude."""
    model = load_vehicle("half_car")
    wrong = FaultyEngine(engine("mujoco"), HEIGHT_FAULT)
    bump = get_scenario("bump-10")
    excitation = bump.excitation(model)
    response = simulate(wrong, model, excitation, t_end=bump.duration, dt=bump.dt)
    linear = judge_responses(bump.name, model, assemble(model), excitation,
                             smoothness=bump.smoothness, t_end=bump.duration, dt=bump.dt,
                             responses={"mujoco": response},
                             omega_max={"mujoco": _omega_max(wrong, model)}, pairs=False)
    assert linear.comparisons[0].verdict is Verdict.PASS, linear.comparisons[0].worst
    check = check_large_road(model, _kerb_climb(), [wrong])
    assert check.comparisons[0].verdict is Verdict.FAIL, check.comparisons[0].worst


#: The linear "engine"'s distance from the exact motion against the check's own linear gap
#: [-]: both are the refined linear response (to ``LINEAR_TARGET``), one on the engine's grid;
#: measured equal to 3e-8 relative.
LINEAR_ENGINE_RTOL = 1e-6


class _LinearEngine:
    """An "engine" that answers with the exact linear response of its inner engine's own
    matrices: right in every linear check, blind to the geometry."""

    def __init__(self, inner) -> None:
        self.inner, self.name = inner, inner.name
        self.Integrator, self.default_integrator = inner.Integrator, inner.default_integrator

    def matrices(self, model):
        return self.inner.matrices(model)

    def simulate(self, model, excitation, *, t_end, dt, integrator=None):
        exact = linear_reference(self.matrices(model), excitation, t_end=t_end, dt=dt,
                                 target=LINEAR_TARGET).response
        return dataclasses.replace(exact, source=self.name, dt=dt,
                                   integrator=self.default_integrator.value)


@pytest.mark.crosscheck
@pytest.mark.slow
def test_control_a_linear_engine_fails_the_large_road():
    """Its distance from the exact motion on the kerb's climb is the linear gap (3.2e-3 of the
    peak), four thousand times RK4's bound of 6.8e-7."""
    model = load_vehicle("half_car")
    linear = _LinearEngine(engine("mujoco"))
    check = check_large_road(model, _kerb_climb(), [linear])
    (comparison,) = check.comparisons
    assert comparison.verdict is Verdict.FAIL
    assert comparison.worst == pytest.approx(check.linear_gap, rel=LINEAR_ENGINE_RTOL)


def _omega_max(engine_, model):
    return 2 * np.pi * max(m.frequency_hz for m in modes(engine_.matrices(model)).modes)


def test_the_large_roads_are_large_and_a_wrong_name_is_one_line():
    for scenario in LARGE_ROADS[:3]:
        peak = abs(scenario.profile.evaluate(scenario.profile.breakpoints[0] + 0.4).z)
        assert peak >= 0.05, scenario.name
    with pytest.raises(BadInput, match="not a large road"):
        large_road("bump-10")


def test_the_command_prints_each_engine_and_exits_by_the_verdict(capsys, monkeypatch):
    """On the kerb's first 0.8 s (the climb; the command runs 3 s), for its cost."""
    import json

    from harness.check import large_roads
    from harness.cli import main

    kerb = large_roads._BY_NAME["kerb-150"]
    monkeypatch.setitem(large_roads._BY_NAME, "kerb-150", dataclasses.replace(kerb, duration=0.8))
    assert main(["large-roads", "--scenarios", "kerb-150", "--engines", "mujoco",
                 "--format", "json"]) == 0
    (check,) = json.loads(capsys.readouterr().out)
    assert check["scenario"] == "kerb-150" and check["verdict"] == "pass"
    assert [c["source"] for c in check["comparisons"]] == ["mujoco"]
    assert check["lift_off"]["share"].keys() == {"tyre_front", "tyre_rear"}
    assert main(["large-roads", "--engines", "chrono"]) == 2
    assert "--engines chrono: not an engine" in capsys.readouterr().err
    assert main(["large-roads", "--scenarios", "bump-10"]) == 2
