"""The nightly job: run the cross-check, write recordings and the report, choose the exit status.

Exit status 0 when everything is within tolerance, 1 when any check failed or erred (an engine
that raised, is missing or diverged included), any stage failed, or a key error drifted since
the previous run, 2 for bad input (raised as ``BadInput`` before anything is computed), 130 on
SIGINT and 143 on SIGTERM (the workers terminated, only complete files left, the summary marked
interrupted). The stdout line is the verdict table's headline (``harness.nightly.verdicts``):
``FAILED: 3 failures (matrices mujoco K, S; ...)``.

The output folder is claimed atomically (``harness.nightly.folder``): the run that creates its
``summary.json`` exclusively owns it, so two runs given one ``--out`` never both write there.
summary.json is written at once (status ``running``), again when the computation is done, and
last with everything. The computation runs in this process; with ``--jobs N`` its units run in
worker processes (``harness.nightly.workers``), where a unit that kills its worker costs only
that unit.
"""

from __future__ import annotations

import contextlib
import dataclasses
import json
import os
import sys
import time
from collections.abc import Callable, Mapping
from pathlib import Path
from typing import TYPE_CHECKING

from harness.errors import BadInput
from harness.nightly.files import write_atomic
from harness.nightly.folder import PARTIAL, SUMMARY, claim, mark_interrupted
from harness.nightly.pipeline import Failure, RunResult, ScenarioResult, run
from harness.nightly.provenance import new_run_id
from harness.nightly.signals import handled
from harness.nightly.workers import Lost, Workers

if TYPE_CHECKING:
    from harness.nightly.config import RunConfig

__all__ = ["job", "record_one", "write_recordings"]


class _Progress:
    """One updating line on a terminal, plain lines otherwise (both on stderr)."""

    def __init__(self) -> None:
        self.tty = sys.stderr.isatty()
        self.start = time.perf_counter()
        self.last = ""  # the latest line: the unit an interrupted job was at

    def __call__(self, message: str) -> None:
        self.last = message
        text = f"[{time.perf_counter() - self.start:6.1f} s] {message}"
        if self.tty:
            sys.stderr.write("\r\033[K" + text)
        else:
            sys.stderr.write(text + "\n")
        sys.stderr.flush()

    def done(self) -> None:
        if self.tty:
            sys.stderr.write("\n")


def _properties(result: RunResult, scenario: ScenarioResult) -> dict:
    """The run's provenance and the scenario's seed (its definition is the recording's own
    ``scenario`` property, ``scenario_info``: not recorded twice)."""
    return {**result.provenance, "seed": scenario.definition.get("seed")}


@dataclasses.dataclass(frozen=True)
class RecordingTask:
    """One scenario's .rrd, written to a temporary name in its folder and renamed into place
    (a unit of the job's workers: a killed writer leaves no file under the final name)."""

    path: Path
    scenario: ScenarioResult
    result: RunResult  # the run's model, matrices and modes (its scenarios left out)
    report_text: str
    properties: Mapping
    studies: tuple = ()  # the convergence scenario's: its Work-precision tab

    @property
    def label(self) -> str:
        return f"recording {self.scenario.name}"

    def run(self) -> dict | Failure:
        s = self.scenario
        partial = self.path.with_name(f".{self.path.name}{PARTIAL}")
        try:  # lazily: rerun is the one optional sink; a broken install must not stop the job
            from harness.nightly import record

            info = record.record_scenario(
                partial, scenario_name=s.name, scenario_info=s.definition,
                model=self.result.model, responses=s.responses,
                comparisons=s.comparisons + s.cross, matrices=self.result.matrices,
                matrix_checks=self.result.matrix_checks, modal=self.result.modal,
                report_text=self.report_text, properties=self.properties,
                studies=self.studies)
            os.replace(partial, self.path)
        except Exception as exc:  # noqa: BLE001 - the report must still be written
            with contextlib.suppress(OSError):
                partial.unlink()
            return Failure("rerun", f"recording {s.name}",
                           f"{type(exc).__name__}: {exc}".splitlines()[0])
        return {"file": self.path.name, "bytes": info.bytes, "seconds": info.seconds}


@dataclasses.dataclass(frozen=True)
class FrequencyRecordingTask:
    """The run's frequency checks as ``frequency.rrd`` (``record.studies.record_frequency``),
    written like a scenario's (a temporary name, renamed into place)."""

    path: Path
    checks: tuple
    report_text: str
    properties: Mapping
    label: str = "recording frequency"
    coordinates: tuple[str, ...] = ()

    def run(self) -> dict | Failure:
        partial = self.path.with_name(f".{self.path.name}{PARTIAL}")
        try:
            from harness.nightly.record.studies import record_frequency

            info = record_frequency(partial, self.checks, report_text=self.report_text,
                                    properties=self.properties,
                                    coordinates=self.coordinates)
            os.replace(partial, self.path)
        except Exception as exc:  # noqa: BLE001 - the report must still be written
            with contextlib.suppress(OSError):
                partial.unlink()
            return Failure("rerun", self.label, f"{type(exc).__name__}: {exc}".splitlines()[0])
        return {"file": self.path.name, "bytes": info.bytes, "seconds": info.seconds}


def _frequency_text(result: RunResult) -> str:
    """The frequency recording's Report: the run's frequency verdict rows."""
    from harness.nightly.verdicts import frequency_row, markdown

    return "\n".join([f"# Frequency response of {result.model.name}, run {result.run_id}", "",
                      *markdown([frequency_row(c) for c in result.frequency]), ""])


def write_recordings(result: RunResult, out: Path, paths: dict[str, Path] | None = None, *,
                     workers: Workers | None = None,
                     progress: Callable[[str], None] = lambda _m: None
                     ) -> tuple[list[dict], list[Failure]]:
    """One .rrd per scenario (``out/<scenario>.rrd`` unless ``paths`` names it), the
    convergence scenario's and the bump's each with its Work-precision tab, and
    ``out/frequency.rrd`` when the run checked frequencies and ``paths`` is None; each a unit
    for ``workers``
    (default: in this process); a recorder error becomes a failure, not a lost report."""
    from harness.check.convergence import WORK_PRECISION_SCENARIO
    from harness.inputs.scenarios import CONVERGENCE_SCENARIO
    from harness.nightly.report import BUMP_TITLE, SMOOTH_TITLE, work_precision_lines
    from harness.nightly.verdicts import scenario_report

    try:  # lazily: rerun is the one optional sink, and a broken install must not stop the job
        from harness.nightly import record  # noqa: F401 - fail here once, not per scenario
    except Exception as exc:  # noqa: BLE001 - a broken rerun install raises more than ImportError
        return [], [Failure("rerun", "recording",
                            f"{type(exc).__name__}: {exc}".splitlines()[0])]
    matrix_votes = [v for v in result.votes if v.check == "matrices"]
    lean = dataclasses.replace(result, scenarios=())
    def task(s: ScenarioResult) -> RecordingTask:
        text = scenario_report(result.run_id, s, matrix_votes, result.sensitivity)
        studies, title = {CONVERGENCE_SCENARIO: (result.convergence, SMOOTH_TITLE),
                          WORK_PRECISION_SCENARIO: (result.work_precision, BUMP_TITLE)
                          }.get(s.name, ((), ""))
        if not studies:
            return RecordingTask(paths.get(s.name, out / f"{s.name}.rrd"), s, lean, text,
                                 _properties(result, s))
        text = "\n".join([text.rstrip(), "", *work_precision_lines(studies, title)])
        return RecordingTask(paths.get(s.name, out / f"{s.name}.rrd"), s, lean, text,
                             _properties(result, s), studies)

    paths = paths or {}
    tasks: list = [task(s) for s in result.scenarios]
    if result.frequency and not paths:
        tasks.append(FrequencyRecordingTask(out / "frequency.rrd", tuple(result.frequency),
                                            _frequency_text(result), result.provenance,
                                            coordinates=result.model.coordinate_names))
    infos, failures = [], []
    for task, done in zip(tasks, (workers or Workers(1)).map(tasks, progress), strict=True):
        if isinstance(done, Lost):
            done = Failure("rerun", task.label, done.message)
        (failures if isinstance(done, Failure) else infos).append(done)
    return infos, failures


def _load_recorder() -> None:
    """Import the recorder before the workers fork, so that each inherits it instead of
    importing rerun again; a broken install is reported by ``write_recordings``."""
    with contextlib.suppress(Exception):
        from harness.nightly import record  # noqa: F401


def job(config: RunConfig, *, out: str | None = None, record: bool = True,
        history: str | None = None) -> int:
    """Run the nightly cross-check and write its report; return the exit status.

    Parameters
    ----------
    config : RunConfig
    out : str, optional
        The run's folder (default ``reports/<run id>``).
    record : bool
        Whether to write the rerun recordings.
    history : str, optional
        The history file (default ``<out>/../history.jsonl``).
    """
    run_id = new_run_id()
    folder = claim(out, run_id)
    history_path = Path(history) if history else folder.parent / "history.jsonl"
    progress = _Progress()
    stage = "start"
    try:
        with handled(), Workers(config.jobs) as workers:
            write_atomic(folder / SUMMARY, json.dumps({"run_id": run_id, "status": "running",
                                                       "passed": False}, indent=1))
            stage = "computation"
            result = run(config, run_id=run_id, progress=progress, workers=workers)
            from harness.nightly.report import write_report, write_summary

            write_summary(result, folder, status="computed")
            recordings: list[dict] = []
            if record:
                if config.jobs > 1:
                    _load_recorder()
                stage = "recordings"
                progress(stage)
                start = time.perf_counter()
                recordings, failures = write_recordings(result, folder, workers=workers,
                                                        progress=progress)
                timings = {**result.timings, "recordings": time.perf_counter() - start}
                result = dataclasses.replace(result, failures=result.failures + tuple(failures),
                                             timings=timings)
            stage = "report"
            progress(stage)
            report = write_report(result, folder, history_path, recordings, workers=workers)
    except KeyboardInterrupt as exc:
        progress.done()
        return mark_interrupted(folder, run_id, exc, stage, progress.last)
    progress.done()
    for warning in report.warnings:
        print(f"crosscheck: warning: {warning}", file=sys.stderr)
    unchecked = "" if report.drift.checked else f"; drift not checked ({report.drift.note})"
    print(f"crosscheck run {run_id}: {report.verdict}{unchecked}; report {folder / 'summary.md'}")
    return 0 if report.passed else 1


def record_one(config: RunConfig, *, out: str | None = None) -> int:
    """``crosscheck record``: one scenario, one recording, no report."""
    name = config.scenarios[0]
    path = Path(out) if out else Path(f"{name}.rrd")
    if path.suffix != ".rrd":
        raise BadInput(f"--out {path}: a recording's name ends in .rrd")
    # neither study is recorded in one scenario's file: not computed
    result = run(dataclasses.replace(config, convergence=False, frequency=False),
                 progress=_Progress())
    infos, failures = write_recordings(result, path.parent, {name: path})
    for f in (*result.failures, *failures):
        print(f"crosscheck: {f.source} failed ({f.stage}): {f.message}", file=sys.stderr)
    if infos:
        print(f"{path}: {infos[0]['bytes'] / 1e6:.2f} MB in {infos[0]['seconds']:.2f} s")
    return 0 if infos and not failures and not result.failures else 1
