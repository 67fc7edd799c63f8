"""Drift compares a run with the last run of the same vehicle, never another vehicle's."""

from __future__ import annotations

from types import SimpleNamespace

from harness.nightly import history

METRIC = "response/bump-10/mujoco"
#: Vehicles as history lines name them (fingerprints made up: only their equality counts).
HALF_CAR = {"name": "half_car", "fingerprint": "half-car-print"}
RAISED = {"name": "half_car_raised_mounts", "fingerprint": "raised-print"}


def _result(model: dict, error: float):
    """What check_drift reads of a run: its provenance and one response comparison."""
    comparison = SimpleNamespace(source="mujoco", worst=error)
    return SimpleNamespace(provenance={"versions": {}, "model": model}, matrix_checks=(),
                           modal_checks=(), convergence=(),
                           scenarios=(SimpleNamespace(name="bump-10",
                                                      comparisons=(comparison,)),))


def _line(run_id: str, vehicle: dict | None, error: float) -> dict:
    line = {"run_id": run_id, "versions": {}, "metrics": {METRIC: error}}
    if vehicle is not None:
        line["vehicle"] = vehicle
    return line


def test_another_vehicles_last_run_is_not_compared():
    """The raised half car after a default run: its own earlier run is the one compared."""
    lines = [_line("raised-1", RAISED, 4e-3), _line("half-car-1", HALF_CAR, 2e-4)]
    check = history.check_drift(_result(RAISED, 4.1e-3), lines)
    assert check.checked and check.previous_run == "raised-1" and check.drifted == ()


def test_negative_control_the_same_vehicle_that_grew_drifts():
    lines = [_line("raised-1", RAISED, 2e-4), _line("half-car-1", HALF_CAR, 2e-4)]
    check = history.check_drift(_result(RAISED, 4e-3), lines)
    assert [d.metric for d in check.drifted] == [METRIC]


def test_first_run_of_a_vehicle_is_not_checked_and_says_so():
    check = history.check_drift(_result(RAISED, 4e-3), [_line("half-car-1", HALF_CAR, 2e-4)])
    assert not check.checked and "first run of vehicle half_car_raised_mounts" in check.note


def test_other_parameters_are_another_vehicle_and_another_checkout_the_same(tmp_path):
    """The fingerprint: the description and its values, not the path it was read from."""
    import shutil

    from harness.model.toml import load_model
    from harness.model.zoo import load_vehicle
    from harness.nightly.provenance import fingerprint

    model = load_vehicle()
    heavier = load_vehicle("half_car", {"m3": 700.0})
    assert fingerprint(heavier) != fingerprint(model)
    copy = shutil.copy(model.origin, tmp_path / "half_car.toml")
    assert fingerprint(load_model(copy)) == fingerprint(model)
    other = {**HALF_CAR, "fingerprint": fingerprint(heavier)}
    check = history.check_drift(_result(other, 4e-3), [_line("half-car-1", HALF_CAR, 2e-4)])
    assert not check.checked


def test_a_line_without_a_vehicle_counts_as_the_same():
    """History written before lines named their vehicle keeps being checked."""
    check = history.check_drift(_result(HALF_CAR, 4e-3), [_line("old", None, 2e-4)])
    assert check.checked and [d.metric for d in check.drifted] == [METRIC]


def test_every_history_line_names_its_vehicle():
    result = _result(HALF_CAR, 1e-9)
    result.run_id = "now-run"
    result.provenance.update(started="now", git_commit="abc")
    assert history.history_line(result, True)["vehicle"] == HALF_CAR
