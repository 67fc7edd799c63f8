"""The nightly job: complete reports, failing engines, exit codes, history and drift."""

import json

import numpy as np
import pytest

from harness.cli import main
from harness.nightly import files, history
from harness.sources import EngineUnavailable

FAST = ["--scenarios", "smooth-bump-10", "--no-convergence", "--no-record"]


def _summary(folder):
    return json.loads((folder / "summary.json").read_text())


@pytest.mark.slow
def test_crosscheck_nightly_run_passes_and_reports(tmp_path, capsys):
    out = tmp_path / "run"
    assert main(["run", "--out", str(out), "--scenarios", "bump-10", "convergence-10"]) == 0
    summary = _summary(out)
    assert summary["passed"] is True
    assert {m["source"] for m in summary["matrices"]} == {"newton", "lagrange", "mujoco",
                                                          "exudyn"}
    assert summary["convergence"]["studies"] and summary["audit"]
    assert set(summary["timings_s"]) >= {"matrices", "scenarios", "convergence", "recordings"}
    assert (out / "summary.md").read_text().startswith("# crosscheck run")
    assert (out / "bump-10.rrd").exists() and (out / "convergence.png").exists()
    lines = (tmp_path / "history.jsonl").read_text().splitlines()
    assert len(lines) == 1 and json.loads(lines[0])["passed"] is True


def test_crosscheck_failing_engine_still_writes_report(tmp_path, monkeypatch):
    import harness.engines.mujoco as mj

    def broken(*_args, **_kwargs):
        raise RuntimeError("solver exploded")

    monkeypatch.setattr(mj, "simulate", broken)
    out = tmp_path / "run"
    assert main(["run", "--out", str(out), *FAST]) == 1
    summary = _summary(out)
    assert summary["passed"] is False
    assert any(f["source"] == "mujoco" and "solver exploded" in f["message"]
               for f in summary["failures"])
    # the other engine's result is still there
    comps = summary["scenarios"][0]["comparisons"]
    assert [c["source"] for c in comps] == ["exudyn"] and comps[0]["verdict"] == "pass"


def test_crosscheck_missing_engine_and_nan_matrices(tmp_path, monkeypatch):
    import harness.engines.mujoco as mj
    import harness.nightly.pipeline as run_module
    from harness import sources

    real = sources.engine_of

    def missing(source):
        if source.value == "exudyn":
            raise EngineUnavailable("engine exudyn is not available: No module named 'exudyn'")
        return real(source)

    monkeypatch.setattr(sources, "engine_of", missing)
    monkeypatch.setattr(run_module, "engine_of", missing)
    real_matrices = mj.matrices

    def nan_matrices(model, **kw):
        import dataclasses
        mat = real_matrices(model, **kw)
        return dataclasses.replace(mat, S=np.full_like(mat.S, np.nan))

    monkeypatch.setattr(mj, "matrices", nan_matrices)
    out = tmp_path / "run"
    assert main(["run", "--out", str(out), *FAST]) == 1
    summary = _summary(out)
    assert any(f["source"] == "exudyn" for f in summary["failures"])
    mujoco = next(m for m in summary["matrices"] if m["source"] == "mujoco")
    assert mujoco["verdict"] == "error"


def test_runs_never_overwrite(tmp_path, capsys):
    out = tmp_path / "run"
    out.mkdir()
    (out / "summary.json").write_text("{}")
    assert main(["run", "--out", str(out), *FAST]) == 2
    assert "runs never overwrite" in capsys.readouterr().err


@pytest.mark.parametrize("argv", [["run", "--set", "m3=-1"], ["run", "--engines", "drake"],
                                  ["run", "--scenarios", "moon"], ["run", "--jobs", "0"]])
def test_bad_input_exits_2(tmp_path, capsys, argv):
    assert main([*argv, "--out", str(tmp_path / "x")]) == 2
    assert capsys.readouterr().err.count("\n") == 1


def test_atomic_write_leaves_old_file_on_error(tmp_path):
    path = tmp_path / "summary.json"
    files.write_atomic(path, "old")

    with pytest.raises(TypeError):
        files.write_atomic(path, 42)  # not text: fails mid-write
    assert path.read_text() == "old"
    assert [p.name for p in tmp_path.iterdir()] == ["summary.json"]


def test_drift_flags_growth_within_tolerance():
    now = {"response/bump-10/mujoco": 3e-4, "matrices/mujoco": 1e-11, "order/x/y": 1.0}
    before = {"response/bump-10/mujoco": 1e-4, "matrices/mujoco": 1e-11, "order/x/y": 2.0}
    flagged = history.drift(now, before)
    assert [d["metric"] for d in flagged] == ["response/bump-10/mujoco"]
    assert history.drift(now, None) == []


@pytest.mark.slow
def test_crosscheck_jobs_give_identical_results(tmp_path):
    args = ["--scenarios", "bump-10", "iso-b-20", "--no-convergence", "--no-record"]
    assert main(["run", "--out", str(tmp_path / "a"), *args]) == 0
    assert main(["run", "--out", str(tmp_path / "b"), "--jobs", "2", *args]) == 0
    a, b = _summary(tmp_path / "a"), _summary(tmp_path / "b")
    for s in a["scenarios"] + b["scenarios"]:
        s.pop("seconds")  # wall time, the one thing allowed to differ
    assert a["scenarios"] == b["scenarios"]
