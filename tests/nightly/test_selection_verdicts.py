"""The job's detection verdict on a selection of scenarios: it judges what that selection can
catch, says what it cannot, and still fails when a check that should see a fault is blind.

A response check sees a 1e-3 parameter error only on scenarios where the parameter's effect
exceeds the engine's predicted error (``harness.check.reach``). A run narrowed to one scenario
leaves most parameters out of reach: reported, not counted. A run on scenarios that reach every
parameter, with its response checks made blind, must fail.
"""

from __future__ import annotations

import dataclasses
import json
import math

import pytest

from harness.check import judgement
from harness.check.substeps import steps_of
from harness.cli import main
from harness.model.zoo import load_vehicle

#: A narrowed run: one scenario, one engine, no convergence study, no recordings.
SUBSET = ["--engines", "mujoco", "--scenarios", "bump-10", "--no-convergence", "--no-record"]
#: Scenarios on which MuJoCo's RK4 is predicted to see every half-car parameter at 1e-3.
REACHING = ("convergence-10",)


def _summary(folder):
    return json.loads((folder / "summary.json").read_text())


@pytest.mark.crosscheck
def test_a_subset_run_passes_and_says_what_it_cannot_judge(tmp_path, capsys):
    out = tmp_path / "run"
    assert main(["run", "--out", str(out), *SUBSET]) == 0
    targets = _summary(out)["sensitivity"]["targets"]
    assert targets["met"] and targets["responses_above_target"] == []
    assert targets["out_of_reach"] and all(r.startswith("mujoco ") for r in targets["out_of_reach"])
    text = (out / "summary.md").read_text()
    assert "out of the response checks' reach on these scenarios" in text
    assert "issue 11" not in text


@pytest.mark.crosscheck
@pytest.mark.slow
@pytest.mark.parametrize("blind", [False, True], ids=["honest", "blind"])
def test_a_blind_response_check_still_fails(tmp_path, monkeypatch, blind):
    """On scenarios that reach every parameter the honest checks catch every parameter fault;
    negative control: response checks whose bound is infinite catch none, and the run fails
    naming every parameter."""
    model = load_vehicle()
    steps = steps_of(model)
    assert all(steps.reach("mujoco", "rk4", p, scenarios=REACHING).reached
               for p in model.parameters)  # the precondition: all in reach

    honest = judgement.ScenarioReference.tolerance

    def infinite(self, response, omega_max):
        return dataclasses.replace(honest(self, response, omega_max), value=math.inf)

    if blind:
        monkeypatch.setattr(judgement.ScenarioReference, "tolerance", infinite)
    out = tmp_path / "run"
    status = main(["run", "--out", str(out), "--engines", "mujoco", "--scenarios", *REACHING,
                   "--no-convergence", "--no-record", "--jobs", "1"])
    targets = _summary(out)["sensitivity"]["targets"]
    assert targets["out_of_reach"] == []
    missed = {f"mujoco {p}" for p in model.parameters} if blind else set()
    assert (status, set(targets["responses_above_target"])) == (int(blind), missed)


def test_steps_that_cannot_be_derived_lose_no_other_result(tmp_path, monkeypatch):
    """A failure deriving the engines' steps is that stage's failure: the matrices and modes
    are kept, each engine run fails alone, the job exits 1. Negative control: the same run
    with the derivation intact passes."""
    from harness.check import substeps
    from harness.nightly import pipeline

    args = ["run", *SUBSET, "--no-sensitivity"]
    assert main([*args, "--out", str(tmp_path / "good")]) == 0

    def broken(model):
        raise ValueError("no effects for this vehicle")

    monkeypatch.setattr(pipeline, "steps_of", broken)
    monkeypatch.setattr(substeps, "steps_of", broken)
    out = tmp_path / "bad"
    assert main([*args, "--out", str(out)]) == 1
    summary = _summary(out)
    assert summary["matrices"] and all(c["verdict"] == "pass" for c in summary["matrices"])
    stages = {(f["source"], f["stage"]) for f in summary["failures"]}
    assert ("linear", "steps") in stages and ("mujoco", "response bump-10") in stages
