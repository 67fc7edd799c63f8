"""Parameter errors inside an engine against the exact nonlinear motion: caught at 1e-3 where
the linear reference's floor hides them, and the study's verdict with its controls."""

import dataclasses
import json

import pytest

from harness.check import exact_detection
from harness.check.compare import Verdict
from harness.check.exact_detection import (
    EngineDetection,
    ExactDetection,
    ParameterDetection,
    detect,
)
from harness.check.large_roads import large_road
from harness.engines import engine
from harness.model.zoo import load_vehicle

pytestmark = [pytest.mark.crosscheck, pytest.mark.slow]


@pytest.fixture(scope="module")
def climb():
    """The kerb's first 0.5 s (it climbs from 0.2 to 0.26 s), for the cost of the exact
    reference (the command's default, ``iso-d-10``, takes Radau about 7 minutes)."""
    return dataclasses.replace(large_road("kerb-150"), duration=0.5)


def test_every_parameter_at_a_thousandth_is_caught_and_none_at_a_billionth(climb):
    model = load_vehicle("half_car")
    study = detect(model, climb, [engine("mujoco")])
    (mujoco,) = study.engines
    assert study.verdict is Verdict.PASS and study.error_bar_ok
    assert mujoco.missed == () and len(mujoco.rows) == len(model.parameters)
    # the control: an error too small for any check is missed everywhere, and predicted so
    tiny = detect(model, climb, [engine("mujoco")], size=1e-9)
    assert set(tiny.engines[0].missed) == set(model.parameters)
    assert tiny.verdict is Verdict.PASS
    assert all("caught from" in r.why() for r in tiny.engines[0].rows)
    assert json.loads(json.dumps(tiny.to_json()))["engines"][0]["missed"] == list(
        model.parameters)


def test_control_an_engine_blind_to_the_fault_fails_where_a_catch_was_predicted(
        climb, monkeypatch):
    """The faulty engine replaced by the true one: every predicted catch becomes a miss (one
    parameter, for the cost)."""
    every = exact_detection.catalogue
    monkeypatch.setattr(exact_detection, "catalogue", lambda model, **kw: tuple(
        f for f in every(model, **kw) if f.name == "c3"))
    monkeypatch.setattr(exact_detection, "FaultyEngine", lambda inner, fault: inner)
    study = detect(load_vehicle("half_car"), climb, [engine("mujoco")])
    assert study.verdict is Verdict.FAIL
    assert "the error model predicted a catch" in study.engines[0].rows[0].why()


def _made(error: float, error_bar: float) -> ExactDetection:
    from harness.check.reach import Reach
    from harness.check.tolerances import Tolerance

    row = ParameterDetection("c3", 1e-3, 1e-3, Reach("c3", "mujoco", "rk4", 1e-3, "s", 1e-7,
                                                     5e-4))
    shipped = EngineDetection("mujoco", "rk4", 1e-3, error, Tolerance("RESPONSE", 3e-7, ""),
                              (row,))
    return ExactDetection("half_car", "s", 1e-3, error_bar, (shipped,))


def test_control_a_shipped_engine_over_its_bound_fails_and_a_coarse_reference_errs():
    """Made results: every fault caught, but the shipped engine 1e-6 from the exact motion
    against its bound of 3e-7 fails; a reference error bar of 1e-7, a third of that bound
    (not a tenth), is an error."""
    assert _made(1e-7, 1e-12).verdict is Verdict.PASS
    assert _made(1e-6, 1e-12).verdict is Verdict.FAIL
    assert _made(1e-7, 1e-7).verdict is Verdict.ERROR


@pytest.mark.parametrize(("argv", "message"), [
    (["--engines", "chrono"], "--engines chrono: not an engine"),
    (["--size", "0"], "--size 0.0: a relative error in (0, 1)"),
    (["--scenario", "moon"], "--scenario moon: unknown"),
])
def test_the_command_refuses_bad_input_in_one_line_before_computing(argv, message, capsys):
    from harness.cli import main

    assert main(["exact-detection", *argv]) == 2
    err = capsys.readouterr().err
    assert message in err and len(err.strip().splitlines()) == 1
