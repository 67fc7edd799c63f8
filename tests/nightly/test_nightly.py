"""The nightly job: complete reports, failing engines, exit codes, history and drift."""

import json
import math
import multiprocessing
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest

from harness.cli import main
from harness.errors import BadInput
from harness.nightly import files, folder, history, jobsbench
from harness.sources import EngineUnavailable
from harness.testing import wait_until

FAST = ["--scenarios", "smooth-bump-10", "--no-convergence", "--no-record", "--no-sensitivity"]


def _summary(folder):
    return json.loads((folder / "summary.json").read_text())


@pytest.mark.slow
def test_nightly_run_passes_and_reports(tmp_path, capsys):
    out = tmp_path / "run"
    assert main(["run", "--out", str(out), "--scenarios", "bump-10", "convergence-10"]) == 0
    summary = _summary(out)
    assert summary["passed"] is True
    assert {m["source"] for m in summary["matrices"]} == {"newton", "lagrange", "mujoco",
                                                          "exudyn", "drake"}
    assert summary["convergence"]["studies"] and summary["audit"]
    assert set(summary["timings_s"]) >= {"matrices", "simulations", "judgement", "recordings",
                                         "plots", "sensitivity"}
    assert summary["sensitivity"]["targets"]["met"]  # the detection stage, on every engine
    markdown = (out / "summary.md").read_text()
    assert markdown.startswith("# crosscheck run")
    audit = markdown.split("## Paper audit")[1].split("## ")[0]
    items = [line for line in audit.splitlines() if line.startswith("- ")]
    assert len(items) == len(summary["audit"])
    assert all("printed `" in line and "derived `" in line for line in items)
    assert "| undamped [Hz] |" in markdown and "| verdict |" in markdown
    assert (out / "bump-10.rrd").exists() and (out / "convergence.png").exists()
    assert (out / "work-precision.png").exists()
    from harness.nightly.record import read_back

    # the smooth scenario's table and tab, then the bump's (its own ladder, exact motion)
    for k, (studies, file) in enumerate([(summary["convergence"]["studies"], "convergence-10"),
                                         (summary["work_precision"], "bump-10")]):
        work = markdown.split("## Work-precision")[k + 1].split("## ")[0]
        rows = [r for r in work.splitlines() if r.startswith("| ") and "source" not in r]
        assert len(rows) == len(studies) == 8
        cells = [c.strip().rstrip("*") for r in rows for c in r.strip("|").split("|")[2:]]
        assert cells and all(float(c) > 0 and math.isfinite(float(c)) for c in cells)
        drawn = read_back(out / f"{file}.rrd").diagrams["/work_precision"]
        assert set(drawn) == {f"{c['source']} {c['integrator']}" for c in studies}
    assert all(c["scenario"] == "bump-10" and len(c["dts"]) == 3
               for c in summary["work_precision"])
    frequency = read_back(out / "frequency.rrd").diagrams
    assert {f"{c['source']} {c['integrator']}" for c in summary["frequency"]} <= \
        set(frequency["/frequency/ratio"])
    assert {r["file"] for r in summary["recordings"]} == {"bump-10.rrd", "convergence-10.rrd",
                                                          "frequency.rrd"}
    lines = (tmp_path / "history.jsonl").read_text().splitlines()
    assert len(lines) == 1 and json.loads(lines[0])["passed"] is True
    assert summary["drift"]["checked"] is False and summary["verdict"] == "PASSED"
    assert "PASSED; drift not checked (first run" in capsys.readouterr().out


@pytest.mark.slow  # a whole (short) nightly run
def test_failing_engine_still_writes_report(tmp_path, monkeypatch, capsys):
    from harness.engines import engine

    def broken(*_args, **_kwargs):
        raise RuntimeError("solver exploded")

    monkeypatch.setattr(engine("mujoco"), "simulate_fn", broken)
    out = tmp_path / "run"
    assert main(["run", "--out", str(out), *FAST]) == 1
    summary = _summary(out)
    assert summary["passed"] is False
    assert any(f["source"] == "mujoco" and "solver exploded" in f["message"]
               for f in summary["failures"])
    # the other engine's result is still there
    comps = summary["scenarios"][0]["comparisons"]
    assert [c["source"] for c in comps] == ["exudyn", "drake"]
    assert all(c["verdict"] == "pass" for c in comps)
    # every stage that runs the broken engine fails alone: the response and the frequency drive
    assert ("FAILED: 2 failures (response smooth-bump-10 mujoco (error); frequency mujoco "
            "(error))") in capsys.readouterr().out


@pytest.mark.slow  # a whole (short) nightly run
def test_missing_engine_and_nan_matrices(tmp_path, monkeypatch):
    import harness.nightly.pipeline as run_module
    from harness import sources
    from harness.engines import engine

    real = sources.engine_of

    def missing(source):
        if source.value == "exudyn":
            raise EngineUnavailable("engine exudyn is not available: No module named 'exudyn'")
        return real(source)

    monkeypatch.setattr(sources, "engine_of", missing)
    monkeypatch.setattr(run_module, "engine_of", missing)
    mj = engine("mujoco")
    real_matrices = mj.matrices_fn

    def nan_matrices(model, **kw):
        import dataclasses
        mat = real_matrices(model, **kw)
        return dataclasses.replace(mat, S=np.full_like(mat.S, np.nan))

    monkeypatch.setattr(mj, "matrices_fn", nan_matrices)
    out = tmp_path / "run"
    assert main(["run", "--out", str(out), *FAST]) == 1
    summary = _summary(out)
    assert any(f["source"] == "exudyn" for f in summary["failures"])
    mujoco = next(m for m in summary["matrices"] if m["source"] == "mujoco")
    assert mujoco["verdict"] == "error"


@pytest.mark.slow  # a whole (short) nightly run
def test_every_failing_verdict_counts(tmp_path, monkeypatch, capsys):
    """A verdict that fails (not an exception) counts in the headline, stdout and exit code."""
    from harness.engines import engine

    mj = engine("mujoco")
    real = mj.matrices_fn

    def stiffer(model, **kw):
        import dataclasses
        mat = real(model, **kw)
        return dataclasses.replace(mat, S=mat.S * (1 + 1e-6))

    monkeypatch.setattr(mj, "matrices_fn", stiffer)
    out = tmp_path / "run"
    assert main(["run", "--out", str(out), *FAST]) == 1
    line = capsys.readouterr().out
    assert "FAILED: 2 failures (matrices mujoco S; modes mujoco)" in line, line
    summary = _summary(out)
    assert summary["passed"] is False and summary["failure_count"] == 2
    assert summary["verdict"] in (out / "summary.md").read_text()


@pytest.mark.slow  # a whole (short) nightly run
def test_drift_fails_the_job(tmp_path, capsys):
    """A key error grown more than DRIFT_FACTOR since the last run makes the job exit 1."""
    metric = "response/smooth-bump-10/exudyn"
    (tmp_path / "history.jsonl").write_text(json.dumps(
        {"run_id": "earlier", "passed": True, "metrics": {metric: 1e-9}}) + "\n")
    out = tmp_path / "run"
    assert main(["run", "--out", str(out), *FAST]) == 1
    line = capsys.readouterr().out
    assert f"FAILED: 1 failure (drift {metric} x" in line and "not checked" not in line
    summary = _summary(out)
    assert summary["drift"]["checked"] is True and summary["drift"]["previous_run"] == "earlier"
    assert [d["metric"] for d in summary["drift"]["drifted"]] == [metric]


def test_runs_never_overwrite(tmp_path, capsys):
    out = tmp_path / "run"
    out.mkdir()
    (out / "summary.json").write_text("{}")
    assert main(["run", "--out", str(out), *FAST]) == 2
    assert "runs never overwrite" in capsys.readouterr().err


@pytest.mark.parametrize("argv", [["run", "--set", "m3=-1"], ["run", "--engines", "bullet"],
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
    """Growth beyond the factor is flagged; orders and round-off are not followed."""
    now = {"response/bump-10/mujoco": 3e-4, "matrices/mujoco": 1e-11, "order/x/y": 1.0}
    before = {"response/bump-10/mujoco": 1e-4, "matrices/mujoco": 1e-11, "order/x/y": 2.0}
    flagged = history.drift(now, before)
    assert [d["metric"] for d in flagged] == ["response/bump-10/mujoco"]
    assert history.drift(now, None) == []


@pytest.mark.slow
def test_jobs_give_identical_results(tmp_path):
    args = ["--scenarios", "bump-10", "iso-b-20", "--no-convergence", "--no-record",
            "--no-sensitivity"]
    assert main(["run", "--out", str(tmp_path / "a"), *args]) == 0
    assert main(["run", "--out", str(tmp_path / "b"), "--jobs", "2", *args]) == 0
    a, b = _summary(tmp_path / "a"), _summary(tmp_path / "b")
    assert a["scenarios"][0]["comparisons"]  # something was compared
    # every section but run id, provenance, history and times, to the last bit
    assert jobsbench.differences(a, b) == []
    b["scenarios"][0]["comparisons"][0]["worst"] *= 1 + 2 ** -52
    assert jobsbench.differences(a, b) == ["scenarios"]  # negative control: one ulp shows


#: Lines of every kind that once broke the job, numbered as the file numbers them.
DAMAGED_HISTORY = [b"\xff\xfe not utf-8", b"null", b'{"run_id": "x"}', b"[1, 2]",
                   b'{"run_id": "y", "metrics": {"response/bump-10/mujoco": 1e-4}}',
                   b'{"run_id": "cut", "metr']


def test_damaged_history_lines_are_skipped_with_their_numbers(tmp_path):
    path = tmp_path / "history.jsonl"
    path.write_bytes(b"\n".join(DAMAGED_HISTORY))  # the last line truncated, no newline
    read = history.read_history(path)
    assert [r["run_id"] for r in read.runs] == ["y"] and not read.error
    assert [w.split(" line ")[1].split(":")[0] for w in read.warnings] == ["1", "2", "3", "4",
                                                                          "6"]
    history.append_line(path, {"run_id": "new", "metrics": {}})
    again = history.read_history(path)
    assert [r["run_id"] for r in again.runs] == ["y", "new"]  # not glued onto the cut line


def _append_many(path, worker):
    for k in range(50):
        history.append_line(path, {"run_id": f"{worker}-{k}", "metrics": {"pad": "x" * 5000}})


def test_concurrent_appends_lose_nothing(tmp_path):
    path = tmp_path / "history.jsonl"
    procs = [multiprocessing.Process(target=_append_many, args=(path, w)) for w in range(4)]
    for p in procs:
        p.start()
    for p in procs:
        p.join()
    read = history.read_history(path)
    assert not read.warnings and len(read.runs) == 200


@pytest.mark.slow  # a whole (short) nightly run
def test_unreadable_history_is_a_failure_and_the_report_is_written(tmp_path, capsys):
    folder = tmp_path / "history-is-a-folder"
    folder.mkdir()
    out = tmp_path / "run"
    assert main(["run", "--out", str(out), "--history", str(folder), *FAST]) == 1
    summary = _summary(out)
    assert summary["status"] == "complete" and summary["drift"]["checked"] is False
    assert [f["stage"] for f in summary["failures"]] == ["history", "history"]
    assert "FAILED: 2 failures" in capsys.readouterr().out


@pytest.mark.slow  # a whole (short) nightly run
def test_history_file_is_chosen_explicitly(tmp_path):
    chosen = tmp_path / "elsewhere" / "h.jsonl"
    chosen.parent.mkdir()
    assert main(["run", "--out", str(tmp_path / "run"), "--history", str(chosen), *FAST]) == 0
    assert len(chosen.read_text().splitlines()) == 1
    assert not (tmp_path / "history.jsonl").exists()


def test_an_output_folder_is_claimed_once(tmp_path):
    target = tmp_path / "run"
    assert folder.claim(str(target), "a") == target
    with pytest.raises(BadInput, match="runs never overwrite"):
        folder.claim(str(target), "b")
    empty = tmp_path / "empty"
    empty.mkdir()
    assert folder.claim(str(empty), "c") == empty  # an empty folder may be given
    (tmp_path / "file").write_text("x")
    for bad in (tmp_path / "file", tmp_path / "file" / "under"):
        with pytest.raises(BadInput):
            folder.claim(str(bad), "d")


def _running(marker: str) -> list[int]:
    """Processes whose command line holds ``marker``."""
    out = []
    for entry in Path("/proc").iterdir():
        try:
            if entry.name.isdigit() and marker in (entry / "cmdline").read_text():
                out.append(int(entry.name))
        except OSError:
            continue
    return out


#: How long the job may take to stop after the signal [s]: the promise is 2 s (the job
#: terminates its workers at once); 3x that for a loaded 2-core CI machine, where the
#: terminated workers' teardown competes with the test's own processes. The time it took is
#: printed.
STOP_WAIT = 6.0
#: How long a state the tests wait for may take to arrive [s]: a stage beginning, workers
#: starting or leaving (seconds on a loaded machine; a deadline, not a pause).
STATE_WAIT = 60.0


def _start_job(out: Path, stage: str, scenarios: list[str], *options: str,
               sensitivity: bool = False) -> subprocess.Popen:
    """``crosscheck run --jobs 2`` on ``scenarios``, returned once ``stage`` has begun."""
    cmd = [sys.executable, "-m", "harness", "run", "--out", str(out), "--jobs", "2",
           "--scenarios", *scenarios, "--no-convergence",
           *(() if sensitivity else ("--no-sensitivity",)), *options]
    env = {**os.environ, "PYTHONPATH": str(Path(__file__).parents[2])}
    proc = subprocess.Popen(cmd, stderr=subprocess.PIPE, text=True, env=env)
    for line in proc.stderr:
        if stage in line:
            break
    return proc


#: What the workers are busy with when the signal comes: (the progress line to wait for, the
#: scenarios, whether the detection study runs).
BUSY = {"simulations": ("simulations", ["iso-b-20", "iso-d-10"], False),
        "sensitivity": ("sensitivity mujoco control done", ["convergence-10", "iso-b-20"], True)}


@pytest.mark.slow
@pytest.mark.parametrize("busy", list(BUSY))
@pytest.mark.parametrize(("signum", "status"), [(signal.SIGTERM, 143), (signal.SIGINT, 130)])
def test_signal_stops_the_job_and_its_workers(tmp_path, signum, status, busy):
    line, scenarios, sensitivity = BUSY[busy]
    out = tmp_path / f"run-{signum}"
    proc = _start_job(out, line, scenarios, "--no-record", sensitivity=sensitivity)
    wait_until(lambda: len(_running(str(out))) >= 3, timeout=STATE_WAIT,
               what="the job and its two workers running")
    sent = time.perf_counter()
    proc.send_signal(signum)
    assert proc.wait(timeout=STOP_WAIT) == status
    print(f"stopped {time.perf_counter() - sent:.2f} s after {signal.Signals(signum).name}")
    wait_until(lambda: _running(str(out)) == [], timeout=STOP_WAIT,
               what="no worker left behind")
    summary = _summary(out)
    assert summary["status"] == "interrupted" and summary["passed"] is False
    interrupted = summary["interrupted"]
    assert {k: interrupted[k] for k in ("signal", "stage")} == {
        "signal": signal.Signals(signum).name, "stage": "computation"}  # the job's run()
    # and the unit it was at: a progress line of the stage the workers were busy with
    assert interrupted["last"].startswith({"simulations": ("scenario ", "simulations"),
                                           "sensitivity": ("sensitivity ",)}[busy])
    assert "Traceback" not in proc.stderr.read()


@pytest.mark.slow
def test_sigterm_while_workers_write_recordings_leaves_only_complete_files(tmp_path):
    out = tmp_path / "run"
    proc = _start_job(out, "recordings", ["bump-10", "cleat-10", "pothole-15", "iso-b-20"])
    wait_until(lambda: any(p.name.startswith(".") or p.suffix == ".rrd"
                           for p in out.iterdir()), timeout=STATE_WAIT,
               what="a recording being written")
    proc.send_signal(signal.SIGTERM)
    assert proc.wait(timeout=STOP_WAIT) == 143
    wait_until(lambda: _running(str(out)) == [], timeout=STOP_WAIT,
               what="no worker left behind")
    summary = _summary(out)
    assert summary["status"] == "interrupted"
    assert {k: summary["interrupted"][k] for k in ("signal", "stage")} == {
        "signal": "SIGTERM", "stage": "recordings"}
    assert summary["interrupted"]["last"].startswith("recording")
    assert [p.name for p in out.iterdir() if p.name.startswith(".")] == []  # no partial file
    for rrd in out.glob("*.rrd"):  # a finished recording has rerun's footer: it reads back
        from harness.nightly.record import read_back

        assert read_back(rrd).entity_paths


def test_atomic_write_gives_the_ordinary_file_mode(tmp_path):
    import os

    from harness.nightly.files import write_atomic

    ordinary = tmp_path / "plain.txt"
    ordinary.write_text("x")
    write_atomic(tmp_path / "summary.json", "{}")
    assert os.stat(tmp_path / "summary.json").st_mode & 0o777 == ordinary.stat().st_mode & 0o777


def test_a_recorder_that_breaks_on_import_is_a_failure_not_a_lost_report(tmp_path, monkeypatch):
    import builtins

    from harness.nightly import job as job_module

    real_import = builtins.__import__

    def broken(name, globals=None, locals=None, fromlist=(), level=0):
        if name == "harness.nightly" and "record" in (fromlist or ()):
            raise RuntimeError("rerun's native library failed to load")
        return real_import(name, globals, locals, fromlist, level)

    monkeypatch.setattr(builtins, "__import__", broken)
    infos, failures = job_module.write_recordings(_no_scenarios(), tmp_path)
    assert infos == [] and len(failures) == 1 and "RuntimeError" in failures[0].message


def _no_scenarios():
    import types

    return types.SimpleNamespace(scenarios=())


@pytest.mark.slow  # a short whole run
def test_a_full_disk_while_plotting_loses_no_result(tmp_path, monkeypatch, capsys):
    """The PNG writer failing with ENOSPC is a failure of the plots stage, not a lost report."""
    import errno

    from harness.nightly import plots

    def full(*args, **kwargs):
        raise OSError(errno.ENOSPC, "No space left on device")

    monkeypatch.setattr(plots, "write_plots", full)
    out = tmp_path / "run"
    status = main(["run", "--out", str(out), "--scenarios", "bump-10", "--engines", "mujoco",
                   "--no-convergence", "--no-record", "--no-sensitivity"])
    summary = _summary(out)
    assert status == 1 and summary["passed"] is False
    assert any("No space left" in f["message"] for f in summary["failures"])
    assert summary["matrices"] and (out / "summary.md").exists()


@pytest.mark.slow
def test_a_refused_work_precision_reference_is_a_note_not_a_failure(tmp_path, monkeypatch):
    """The bump's ladder judges nothing: when its exact reference cannot be computed the run
    still passes, says why in summary.md and summary.json, and draws no bump panel. Its
    control: without ``bump-10`` among the scenarios the ladder is not run at all."""
    from harness.errors import BadInput
    from harness.nightly import pipeline

    def refuse(*_args, **_kwargs):
        raise BadInput("elements.x: cannot be placed")

    monkeypatch.setattr(pipeline, "work_precision_reference", refuse)
    out = tmp_path / "run"
    args = ["run", "--engines", "mujoco", "--no-sensitivity", "--no-record", "--no-frequency"]
    assert main([*args, "--out", str(out), "--scenarios", "bump-10"]) == 0
    summary = _summary(out)
    assert summary["work_precision"] == [] and summary["failures"] == []
    assert summary["notes"] == ["the bump's work-precision ladder was left out: BadInput: "
                                "elements.x: cannot be placed"]
    assert "- note: the bump's work-precision ladder was left out" in (
        out / "summary.md").read_text()
    monkeypatch.undo()
    other = tmp_path / "other"
    assert main([*args, "--out", str(other), "--scenarios", "cleat-10"]) == 0
    assert _summary(other)["work_precision"] == [] and _summary(other)["notes"] == []
