"""Three-way verdicts: the one source that disagrees with the others is named, and only it."""

import dataclasses
import json

import pytest

from harness import engines
from harness.check.faults import FaultyEngine, catalogue, find_fault
from harness.check.vote import vote
from harness.cli import main
from harness.nightly import pipeline
from harness.nightly.job import write_recordings
from harness.nightly.pipeline import RunConfig, run
from harness.nightly.record import read_back
from harness.nightly.verdicts import Check, headline, scenario_report, verdict_rows

SOURCES = ("deformation", "mujoco", "exudyn", "drake")
#: The fault of the three-way test: the front suspension stiffness x (1 + 1e-3) in one engine.
#: The matrix check sees 1e-3 against its 1e-8; on smooth-bump-10 MuJoCo's RK4 response errs by
#: 5.5e-4 against a bound of 2.3e-4 (measured), and differs from Drake's (bound 2.4e-4) by more
#: than the two bounds, so the response vote names it too (Exudyn's bound, 1.4e-3, cannot tell).
FAULT, SIZE, SCENARIO = "c3", 1e-3, "smooth-bump-10"


@pytest.mark.parametrize(("pairs", "outlier"), [
    ((), None),
    ((("mujoco", "deformation"), ("mujoco", "exudyn"), ("mujoco", "drake")), "mujoco"),
    ((("deformation", "mujoco"), ("deformation", "exudyn"), ("deformation", "drake")),
     "deformation"),
    # two sources against the rest: no single outlier
    ((("mujoco", "deformation"), ("mujoco", "exudyn"), ("drake", "deformation"),
      ("drake", "exudyn")), None),
    # disagreeing with only one other source is not being the outlier
    ((("mujoco", "deformation"),), None),
    # two outvote it, a third with a wide bound cannot tell
    ((("mujoco", "deformation"), ("mujoco", "drake")), "mujoco"),
])
def test_the_outlier_disagrees_with_all_others_which_agree(pairs, outlier):
    result = vote("bump-10", SOURCES, pairs)
    assert result.outlier == outlier, result
    assert result.agreed is (not pairs)
    assert (outlier or "no single outlier" if pairs else "agree") in result.message


def test_two_sources_name_no_outlier():
    assert vote("x", ("deformation", "mujoco"), [("mujoco", "deformation")]).outlier is None


def _faulty(monkeypatch, model, name: str) -> None:
    """Register ``name`` as the real engine with the stiffness fault (undone after the test)."""
    fault = find_fault(catalogue(model, parameter_size=SIZE), FAULT)
    monkeypatch.setitem(engines._LOADED, name, FaultyEngine(engines.engine(name), fault))


@pytest.mark.slow  # a short nightly run on three engines
@pytest.mark.crosscheck
def test_a_faulty_engine_is_named_the_outlier_everywhere(tmp_path, monkeypatch, capsys):
    _faulty(monkeypatch, RunConfig().model(), "mujoco")
    out = tmp_path / "run"
    assert main(["run", "--out", str(out), "--scenarios", SCENARIO, "--no-convergence",
                 "--no-record", "--no-sensitivity"]) == 1
    line = capsys.readouterr().out
    assert f"outlier mujoco (matrices, {SCENARIO})" in line, line
    summary = json.loads((out / "summary.json").read_text())
    assert summary["outliers"] == {"mujoco": ["matrices", SCENARIO]}
    assert [v["outlier"] for v in summary["votes"]] == ["mujoco", "mujoco"]
    text = (out / "summary.md").read_text()
    assert "**outlier mujoco**" in text and f"outlier mujoco (matrices, {SCENARIO})" in text


@pytest.mark.slow  # two short runs of the pipeline on three engines
@pytest.mark.crosscheck
def test_the_outlier_is_in_the_recordings_report_and_none_without_a_fault(tmp_path,
                                                                          monkeypatch):
    config = RunConfig(scenarios=(SCENARIO,), convergence=False, sensitivity=False)
    clean = run(config)
    assert all(v.agreed and v.outlier is None for v in clean.votes), clean.votes
    assert len(clean.votes) == 2  # the matrices and the one scenario
    rows = verdict_rows(clean)
    assert not any(r.check is Check.THREE_WAY for r in rows)
    assert headline(rows) == "PASSED"
    assert "outlier" not in scenario_report(clean.run_id, clean.scenarios[0], clean.votes[:1])

    _faulty(monkeypatch, config.model(), "mujoco")
    faulty = run(config)
    assert [v.outlier for v in faulty.votes] == ["mujoco", "mujoco"], faulty.votes
    report = scenario_report(faulty.run_id, faulty.scenarios[0], faulty.votes[:1])
    assert report.count("| three-way |") == 2
    assert "mujoco disagrees with deformation, exudyn, drake, which agree" in report
    assert "mujoco disagrees with linear, " in report  # exudyn's bound may be too wide
    infos, failures = write_recordings(faulty, tmp_path)
    assert infos and not failures, failures
    contents = read_back(tmp_path / f"{SCENARIO}.rrd")
    assert contents.texts["/report"].startswith(report)  # the Report tab
    assert any(e.startswith("/vehicle/drake/") for e in contents.entity_paths)  # 3D Drake


@pytest.mark.slow
@pytest.mark.crosscheck
def test_a_wrong_assembler_is_the_outlier_when_every_engine_agrees(monkeypatch):
    """Negative control of the reference: every engine against a stiffer assembler."""
    real = pipeline.assemble

    def stiffer(model):
        mat = real(model)
        return dataclasses.replace(mat, S=mat.S * (1 + 1e-6))

    monkeypatch.setattr(pipeline, "assemble", stiffer)
    result = run(RunConfig(scenarios=(SCENARIO,), convergence=False, sensitivity=False))
    assert result.votes[0].outlier == "deformation", result.votes[0]
    assert "outlier deformation (matrices)" in headline(verdict_rows(result))
