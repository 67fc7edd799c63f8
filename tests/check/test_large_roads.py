"""Engines on large roads against the nonlinear reference, by the integrator terms alone."""

import pytest

from harness.check.compare import Verdict
from harness.check.faults import FaultyEngine, catalogue, find_fault
from harness.check.large_roads import LARGE_ROADS, check_large_road, large_road
from harness.engines import engine
from harness.errors import BadInput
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


def test_the_large_roads_are_large_and_a_wrong_name_is_one_line():
    for scenario in LARGE_ROADS[:3]:
        peak = abs(scenario.profile.evaluate(scenario.profile.breakpoints[0] + 0.4).z)
        assert peak >= 0.05, scenario.name
    with pytest.raises(BadInput, match="not a large road"):
        large_road("bump-10")


def test_the_command_prints_each_engine_and_exits_by_the_verdict(capsys, monkeypatch):
    """On the kerb's first 0.8 s (the climb; the command runs 3 s), for its cost."""
    import dataclasses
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
