"""``crosscheck ride``: the exact ride metrics on an ISO road."""

from __future__ import annotations

import json
import math

import pytest

from harness.analysis.ride import static_loads
from harness.cli import main
from harness.equations.deformation import assemble
from harness.model.zoo import load_vehicle


def test_ride_lists_comfort_travel_and_tyre_loads(capsys):
    assert main(["ride", "--road", "C", "--speed", "20", "--format", "json"]) == 0
    rows = json.loads(capsys.readouterr().out)
    kinds = {(r["metric"], r["output"]) for r in rows}
    assert ("a_w (Wk)", "acc_body_cg") in kinds and ("RMS", "travel_suspension_front") in kinds
    assert all(math.isfinite(r["value"]) and r["value"] >= 0 for r in rows)
    model = load_vehicle()
    static = static_loads(model, assemble(model))
    got = {r["output"]: r["value"] for r in rows if r["metric"] == "static load"}
    assert got == {f"force_{k}": v for k, v in static.items()}


def test_a_rougher_road_is_less_comfortable(capsys):
    """Negative control of the ordering: class D (4x the PSD of C) doubles a_w."""
    values = {}
    for road in ("C", "D"):
        assert main(["ride", "--road", road, "--speed", "20", "--format", "json"]) == 0
        rows = json.loads(capsys.readouterr().out)
        values[road] = next(r["value"] for r in rows if r["output"] == "acc_body_cg")
    assert values["D"] / values["C"] == pytest.approx(2.0, rel=1e-9)


@pytest.mark.parametrize("argv", [["ride", "--road", "Q", "--speed", "20"],
                                  ["ride", "--road", "C", "--speed", "-1"],
                                  ["ride", "--road", "C", "--speed", "nan"]])
def test_ride_bad_input_is_one_line_and_exit_2(argv, capsys):
    assert main(argv) == 2
    err = capsys.readouterr().err.strip()
    assert err and "\n" not in err


def test_a_sprung_point_mass_is_rated_and_a_wheel_is_not(capsys):
    """The quarter car's body (q2) is a point mass: its a_w is listed; the wheel (q1), tied to
    the road by the tyre, is not (negative control)."""
    assert main(["ride", "--vehicle", "quarter_car", "--road", "C", "--speed", "20",
                 "--format", "json"]) == 0
    rated = {r["output"] for r in json.loads(capsys.readouterr().out)
             if r["metric"] == "a_w (Wk)"}
    assert rated == {"acc_q2"}


@pytest.mark.crosscheck
def test_ride_with_an_engine_prints_it_beside_the_exact(capsys):
    """``--engines mujoco``: every judged metric has MuJoCo's value, error, bound and verdict;
    exit 0 when all pass."""
    assert main(["ride", "--road", "B", "--speed", "30", "--engines", "mujoco",
                 "--format", "json"]) == 0
    out = json.loads(capsys.readouterr().out)
    judged = [r for r in out["rows"] if r["engines"]]
    assert judged and all(r["engines"][0]["source"] == "mujoco"
                          and r["engines"][0]["verdict"] == "pass" for r in judged)
    assert out["checks"][0]["verdict"] == "pass"


def test_ride_with_an_unknown_engine_is_one_line_and_exit_2(capsys):
    assert main(["ride", "--road", "B", "--speed", "30", "--engines", "bullet"]) == 2
    err = capsys.readouterr().err.strip()
    assert "bullet" in err and "\n" not in err
