"""The detection study judges an engine against the true vehicle's matrices: the exact
linearisation wherever the deformation method's are not exact (``sources.paper_exact``)."""

from __future__ import annotations

from pathlib import Path

import pytest

from harness.check import detection
from harness.check.compare import Verdict
from harness.engines import engine
from harness.equations.deformation import assemble
from harness.model.toml import load_model
from harness.model.zoo import load_vehicle

NONLINEAR = Path(__file__).parents[1] / "nonlinear"


@pytest.mark.parametrize("file", ["raised.toml", "free.toml"])
def test_off_the_axes_and_with_free_lengths_the_truth_is_the_exact_linearisation(file):
    study = detection.prepare(engine("mujoco"), load_model(NONLINEAR / file), ())
    assert study.reference.source == "nonlinear"


def test_control_on_the_axes_the_truth_is_the_deformation_method():
    study = detection.prepare(engine("mujoco"), load_vehicle("half_car"), ())
    assert study.reference.source == assemble(load_vehicle("half_car")).source


def test_control_the_paper_matrices_as_truth_fail_an_honest_engine_off_the_axes(monkeypatch):
    """What the study took before: the raised vehicle's own MuJoCo fails its matrices check
    against the deformation method (the preloads' stiffness the paper leaves out)."""
    monkeypatch.setattr(detection, "reference_matrices", assemble)
    model = load_model(NONLINEAR / "raised.toml")
    study = detection.prepare(engine("mujoco"), model, ())
    assert detection._matrices(study, engine("mujoco")).verdict is Verdict.FAIL
    monkeypatch.undo()
    honest = detection.prepare(engine("mujoco"), model, ())
    assert detection._matrices(honest, engine("mujoco")).verdict is Verdict.PASS
