"""The run's frequency stage: each engine over the multisine road, a verdict row per engine."""

from __future__ import annotations

import json

import pytest

from harness.cli import main

RUN = ["--engines", "mujoco", "--scenarios", "bump-10", "--no-convergence", "--no-sensitivity",
       "--no-record"]


def _summary(folder):
    return json.loads((folder / "summary.json").read_text())


@pytest.mark.crosscheck
def test_the_run_checks_each_engines_frequency_response(tmp_path):
    out = tmp_path / "run"
    assert main(["run", "--out", str(out), *RUN]) == 0
    (check,) = _summary(out)["frequency"]
    assert check["source"] == "mujoco" and check["verdict"] == "pass"
    assert len(check["ratio"]) == len(check["frequency_hz"]) == 16
    text = (out / "summary.md").read_text()
    assert "| frequency | road at 20 m/s | mujoco |" in text
    assert (out / "frequency.png").read_bytes()[:4] == b"\x89PNG"


@pytest.mark.crosscheck
def test_a_damping_fault_fails_the_frequency_row(tmp_path, monkeypatch):
    """Negative control: MuJoCo simulating a vehicle whose k3 is 5 % high."""
    from harness.engines import engine

    mujoco = engine("mujoco")
    honest = mujoco.simulate

    def faulty(model, excitation, **kw):
        return honest(model.with_values({"k3": model.values["k3"] * 1.05}), excitation, **kw)

    monkeypatch.setattr(mujoco, "simulate", faulty)
    out = tmp_path / "run"
    assert main(["run", "--out", str(out), *RUN]) == 1
    (check,) = _summary(out)["frequency"]
    assert check["verdict"] == "fail" and check["worst_ratio"] > 1


def test_no_frequency_skips_the_stage(tmp_path):
    out = tmp_path / "run"
    assert main(["run", "--out", str(out), *RUN, "--no-frequency"]) == 0
    assert _summary(out)["frequency"] == []
