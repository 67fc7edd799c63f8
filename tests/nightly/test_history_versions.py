"""History knows versions: drift names the dependency change between the compared runs."""

from __future__ import annotations

from pathlib import Path
from types import SimpleNamespace

from harness.nightly import history, report, verdicts

METRIC = "response/bump-10/mujoco"


def _result(versions: dict, error: float):
    """What check_drift reads of a run: its provenance and one response comparison."""
    comparison = SimpleNamespace(source="mujoco", worst=error)
    return SimpleNamespace(provenance={"versions": versions}, matrix_checks=(),
                           modal_checks=(), convergence=(),
                           scenarios=(SimpleNamespace(name="bump-10",
                                                      comparisons=(comparison,)),))


def _previous(versions: dict | None) -> list[dict]:
    line = {"run_id": "earlier", "metrics": {METRIC: 1e-9}}
    if versions is not None:
        line["versions"] = versions
    return [line]


def test_drift_across_versions_names_the_release_change():
    before = {"mujoco": "4.0.1", "numpy": "2.4.6"}
    now = {"mujoco": "4.2.0", "numpy": "2.4.6"}
    check = history.check_drift(_result(now, 1e-6), _previous(before))
    assert check.version_changes == ("mujoco 4.0.1 -> 4.2.0",)
    assert [(d.metric, d.versions) for d in check.drifted] == [(METRIC,
                                                                "mujoco 4.0.1 -> 4.2.0")]
    assert "mujoco 4.0.1 -> 4.2.0" in verdicts.drift_row(check.drifted[0]).message
    text = "\n".join(report._drift_lines(check, Path("history.jsonl")))
    assert "Compared across versions: mujoco 4.0.1 -> 4.2.0" in text


def test_same_versions_say_nothing_about_versions():
    """Negative control: the same versions, the same drift, no word of versions."""
    same = {"mujoco": "4.2.0", "numpy": "2.4.6"}
    check = history.check_drift(_result(same, 1e-6), _previous(same))
    assert check.version_changes == () and [d.versions for d in check.drifted] == [""]
    assert "versions" not in verdicts.drift_row(check.drifted[0]).message
    assert "version" not in "\n".join(report._drift_lines(check, Path("history.jsonl")))
    quiet = history.check_drift(_result(same, 1e-9), _previous(same))
    assert quiet.drifted == () and quiet.version_changes == ()


def test_a_history_line_without_versions_says_so():
    check = history.check_drift(_result({"mujoco": "4.2.0"}, 1e-9), _previous(None))
    assert check.version_changes == (
        "versions of the previous run unknown (its history line names none)",)


def test_every_history_line_carries_its_versions():
    result = _result({"mujoco": "4.2.0"}, 1e-9)
    result.run_id = "now-run"
    result.provenance.update(started="now", git_commit="abc")
    line = history.history_line(result, True)
    assert line["versions"] == {"mujoco": "4.2.0"} and line["metrics"] == {METRIC: 1e-9}
