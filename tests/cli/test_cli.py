"""The command line: formats, exit codes, one-line errors."""

import json

import pytest

from harness.check.error_model import ORDERS
from harness.cli import main


def test_matrices_json(capsys):
    assert main(["matrices", "--format", "json"]) == 0
    data = json.loads(capsys.readouterr().out)
    assert set(data) == {"source", "coordinates", "inputs", "parameters", "matrices"}
    assert data["coordinates"] == ["q1", "q2", "q3", "q4"]
    assert set(data["matrices"]) == set("MKSGH")
    assert data["matrices"]["S"][0][0] == 222000.0


@pytest.mark.parametrize("source", ["newton", "lagrange"])
def test_methods_give_the_same_json(capsys, source):
    main(["matrices", "--format", "json"])
    reference = json.loads(capsys.readouterr().out)["matrices"]
    main(["matrices", "--format", "json", "--source", source])
    assert json.loads(capsys.readouterr().out)["matrices"] == reference


def test_latex_closed_form(capsys):
    assert main(["matrices", "--format", "latex", "--symbolic"]) == 0
    assert r"b_{1}^{2} c_{3} + b_{2}^{2} c_{4}" in capsys.readouterr().out


def test_modes_json(capsys):
    assert main(["modes", "--format", "json"]) == 0
    table = json.loads(capsys.readouterr().out)["modes"]
    assert len(table) == 4
    assert set(table[0]) == {"frequency_hz", "damped_frequency_hz", "damping_ratio", "shape"}


def test_audit_json(capsys):
    assert main(["audit", "--format", "json"]) == 0
    assert len(json.loads(capsys.readouterr().out)) == 7


@pytest.mark.parametrize("argv", [
    ["matrices", "--set", "m1=-4"],
    ["matrices", "--set", "q=1"],
    ["matrices", "--vehicle", "bicycle"],
    ["matrices", "--model", "/nonexistent.toml"],
    ["matrices", "--source", "bullet"],
    ["matrices", "--format", "yaml"],
    ["frobnicate"],
])
def test_bad_input_exits_2_with_one_line(capsys, argv):
    assert main(argv) == 2
    err = capsys.readouterr().err
    assert err.startswith("crosscheck: error:") and err.count("\n") == 1


#: Issue 11's target for the response bounds: tolerance / observed error within 1 .. 10.
RATIO_RANGE = (1.0, 10.0)


@pytest.mark.slow
@pytest.mark.crosscheck
def test_tolerances_are_within_ten_of_the_observed_errors(capsys):
    assert main(["tolerances", "--scenarios", "bump-10", "cleat-10", "--format", "json"]) == 0
    rows = json.loads(capsys.readouterr().out)
    assert len(rows) == 2 * len(ORDERS) and all(r["verdict"] == "pass" for r in rows)
    low, high = RATIO_RANGE
    assert all(low <= r["ratio"] <= high for r in rows), [(r["scenario"], r["integrator"],
                                                           r["ratio"]) for r in rows]
