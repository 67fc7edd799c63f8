"""The nightly job: run the cross-check, write recordings and the report, choose the exit status.

Exit status 0 when everything is within tolerance, 1 when anything failed or drifted out of
tolerance (an engine that raised, is missing or diverged included), 2 for bad input (raised
as ``BadInput`` before anything is computed), 130 when interrupted (nothing half-written).
"""

from __future__ import annotations

import dataclasses
import sys
import time
from pathlib import Path

from harness.errors import BadInput
from harness.nightly.pipeline import Failure, RunConfig, RunResult, ScenarioResult, run
from harness.nightly.provenance import new_run_id
from harness.nightly.report import write_report
from harness.nightly.verdicts import scenario_report

__all__ = ["DEFAULT_REPORTS", "job", "record_one"]

#: Where runs go unless ``--out`` says otherwise (relative to the working directory).
DEFAULT_REPORTS = Path("reports")


class _Progress:
    """One updating line on a terminal, plain lines otherwise (both on stderr)."""

    def __init__(self) -> None:
        self.tty = sys.stderr.isatty()
        self.start = time.perf_counter()

    def __call__(self, message: str) -> None:
        text = f"[{time.perf_counter() - self.start:6.1f} s] {message}"
        if self.tty:
            sys.stderr.write("\r\033[K" + text)
        else:
            sys.stderr.write(text + "\n")
        sys.stderr.flush()

    def done(self) -> None:
        if self.tty:
            sys.stderr.write("\n")


def _out_dir(out: str | None, run_id: str) -> Path:
    path = Path(out) if out else DEFAULT_REPORTS / run_id
    if path.exists() and any(path.iterdir()):
        raise BadInput(f"--out {path}: exists and is not empty (runs never overwrite each other)")
    path.mkdir(parents=True, exist_ok=True)
    return path


def _properties(result: RunResult, scenario: ScenarioResult) -> dict:
    return {**result.provenance, "scenario": scenario.definition,
            "seed": scenario.definition.get("seed")}


def write_recordings(result: RunResult, out: Path) -> tuple[list[dict], list[Failure]]:
    """One .rrd per scenario; a recorder error becomes a failure, not a lost report."""
    try:  # lazily: rerun is the one optional sink, and a broken install must not stop the job
        from harness.nightly import record
    except ImportError as exc:
        return [], [Failure("rerun", "recording", f"ImportError: {exc}")]
    infos, failures = [], []
    for s in result.scenarios:
        path = out / f"{s.name}.rrd"
        try:
            info = record.record_scenario(
                path, scenario_name=s.name, scenario_info=s.definition, model=result.model,
                responses=s.responses, comparisons=s.comparisons + s.cross,
                matrices=result.matrices, matrix_checks=result.matrix_checks,
                modal=result.modal,
                report_text=scenario_report(result.run_id, s), properties=_properties(result, s))
            infos.append({"file": path.name, "bytes": info.bytes, "seconds": info.seconds})
        except Exception as exc:  # noqa: BLE001 - the report must still be written
            failures.append(Failure("rerun", f"recording {s.name}",
                                    f"{type(exc).__name__}: {exc}".splitlines()[0]))
    return infos, failures


def job(config: RunConfig, *, out: str | None = None, record: bool = True) -> int:
    """Run the nightly cross-check and write its report; return the exit status."""
    run_id = new_run_id()
    folder = _out_dir(out, run_id)
    progress = _Progress()
    try:
        result = run(config, run_id=run_id, progress=progress)
        recordings: list[dict] = []
        if record:
            progress("recordings")
            start = time.perf_counter()
            recordings, failures = write_recordings(result, folder)
            timings = {**result.timings, "recordings": time.perf_counter() - start}
            result = dataclasses.replace(result, failures=result.failures + tuple(failures),
                                         timings=timings)
        progress("report")
        start = time.perf_counter()
        write_report(result, folder, folder.parent / "history.jsonl", recordings)
    except KeyboardInterrupt:
        progress.done()
        print(f"crosscheck: interrupted; {folder} holds only complete files", file=sys.stderr)
        return 130
    progress.done()
    verdict = "PASSED" if result.passed else "FAILED"
    print(f"crosscheck run {run_id}: {verdict} ({len(result.failures)} failure(s)); "
          f"report {folder / 'summary.md'}")
    return 0 if result.passed else 1


def record_one(config: RunConfig, *, out: str | None = None) -> int:
    """``crosscheck record``: one scenario, one recording, no report."""
    name = config.scenarios[0]
    path = Path(out) if out else Path(f"{name}.rrd")
    if path.suffix != ".rrd":
        raise BadInput(f"--out {path}: a recording's name ends in .rrd")
    result = run(dataclasses.replace(config, convergence=False), progress=_Progress())
    infos, failures = write_recordings(result, path.parent if path.parent != Path() else
                                       Path("."))
    written = path.parent / f"{name}.rrd"
    if written != path and written.exists():
        written.replace(path)
    for f in (*result.failures, *failures):
        print(f"crosscheck: {f.source} failed ({f.stage}): {f.message}", file=sys.stderr)
    if infos:
        print(f"{path}: {infos[0]['bytes'] / 1e6:.2f} MB in {infos[0]['seconds']:.2f} s")
    return 0 if infos and not failures and not result.failures else 1
