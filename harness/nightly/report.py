"""The report of a run: summary.json, summary.md and the PNG plots; it appends to the history.

A sink: it reads a ``RunResult`` (and the verdict rows built from it) and writes files,
atomically (a temporary file renamed into place), so that a crash or Ctrl-C never leaves a
half-written summary. It computes no metric: every number is read from the comparisons.
"""

from __future__ import annotations

import dataclasses
import json
import math
import time
from pathlib import Path

from harness.nightly import plots
from harness.nightly.files import json_safe, write_atomic
from harness.nightly.history import (
    DRIFT_FACTOR,
    DriftCheck,
    History,
    append_history,
    check_drift,
    read_history,
)
from harness.nightly.metrics import key_metrics, key_tolerances
from harness.nightly.pipeline import Failure, RunResult
from harness.nightly.verdicts import (
    failure_count,
    headline,
    markdown,
    number_text,
    outliers,
    sensitivity_lines,
    verdict_rows,
)
from harness.nightly.workers import Workers

__all__ = ["Report", "summary_json", "summary_markdown", "write_report", "write_summary"]


def summary_json(result: RunResult, drift: DriftCheck, recordings: list[dict],
                 plots: list[str], *, status: str = "complete",
                 history: History | None = None) -> dict:
    """Every metric, tolerance and verdict, with provenance and timings.

    ``passed`` is False when any check fails or errs, any stage fails, or any key error
    drifted; ``verdict`` is the headline line, ``failure_count`` what it counts; ``status``
    says how far the run got (``computed``: the checks are in, the report is not yet).
    """
    rows = verdict_rows(result, drift.drifted)
    return json_safe({
        "run_id": result.run_id,
        "status": status,
        "passed": not any(r.failed for r in rows),
        "verdict": headline(rows),
        "failure_count": failure_count(rows),
        "verdict_counts": _verdict_counts(rows),
        "outliers": outliers(rows),
        "provenance": result.provenance,
        "timings_s": dict(result.timings),
        "failures": [f.to_json() for f in result.failures],
        "matrices": [c.to_json() for c in result.matrix_checks],
        "modes": {"tables": {k: t.to_json() for k, t in result.modal.items()},
                  "checks": [c.to_json() for c in result.modal_checks]},
        "audit": [f.to_json() for f in result.audit],
        "votes": [v.to_json() for v in result.votes],
        "scenarios": [{"name": s.name, "definition": s.definition, "seconds": s.seconds,
                       "comparisons": [c.to_json() for c in s.comparisons],
                       "engine_vs_engine": [c.to_json() for c in s.cross]}
                      for s in result.scenarios],
        "convergence": {"studies": [c.to_json() for c in result.convergence],
                        "checks": [c.to_json() for c in result.convergence_checks]},
        "work_precision": [c.to_json() for c in result.work_precision],
        "notes": list(result.notes),
        "sensitivity": result.sensitivity.to_json() if result.sensitivity else None,
        "steps": result.steps.to_json() if result.steps else None,
        "frequency": [c.to_json() for c in result.frequency],
        "drift": drift.to_json(),
        "history": history.to_json() if history else None,
        "key_metrics": key_metrics(result),
        "key_tolerances": key_tolerances(result),
        "recordings": recordings,
        "plots": plots,
    })


def _verdict_counts(rows) -> dict[str, int]:
    """How many checks passed, failed, erred, or only inform (no verdict)."""
    counts = {"pass": 0, "fail": 0, "error": 0, "informative": 0}
    for r in rows:
        counts[r.verdict.value if r.verdict else "informative"] += 1
    return counts


def summary_markdown(result: RunResult, drift: DriftCheck, plots: list[str],
                     recordings: list[dict], history: Path) -> str:
    """A page a person reads in a minute: what passed, what failed, by how much."""
    p = result.provenance
    rows = verdict_rows(result, drift.drifted)
    lines = [f"# crosscheck run {result.run_id}: {headline(rows)}", "",
             f"Vehicle `{result.model.name}`, commit `{p['git_commit'][:12]}`, "
             f"mujoco {p['versions']['mujoco']}, exudyn {p['versions']['exudyn']}, "
             f"drake {p['versions'].get('drake')}, "
             f"total {sum(result.timings.values()):.1f} s.", ""]
    if result.failures:
        lines += ["## Failures", ""] + [f"- **{f.source}** ({f.stage}): {f.message}"
                                        for f in result.failures] + [""]
    lines += _drift_lines(drift, history)
    lines += ["## Verdicts", "",
              "Every check: matrices and modes against the deformation method, time responses "
              "(worst peak-normalised coordinate error) against the exact linear response, "
              "observed orders of the convergence study.", "", *markdown(rows), ""]
    lines += _vote_lines(result)
    lines += sensitivity_lines(result.sensitivity)
    lines += _steps_lines(result)
    lines += _matrix_details(result) + _modal_details(result) + _convergence_details(result)
    lines += work_precision_lines(result.convergence)
    lines += work_precision_lines(result.work_precision, BUMP_TITLE)
    lines += [*(f"- note: {n}" for n in result.notes), *([""] if result.notes else [])]
    lines += [f"## Paper audit: {len(result.audit)} misprint(s) or ambiguities", ""]
    lines += [f"- {f.where}" + (f" {f.matrix}[{f.row},{f.col}]" if f.matrix else "")
              + f": printed `{f.printed}`, derived `{f.derived}`" for f in result.audit
              if f.matrix]
    lines += [f"- {f.where}" + (" (ambiguous OCR)" if f.note else "")
              + f": printed `{f.printed}`, derived `{f.derived}`"
              + (f"; {f.note}" if f.note else "") for f in result.audit if not f.matrix]
    lines += ["", "## Timings [s]", "", "| stage | seconds |", "|---|---|"]
    lines += [f"| {k} | {v:.2f} |" for k, v in result.timings.items()]
    if recordings:
        lines += ["", "## Recordings", "", "Open with `rerun FILE.rrd`.", ""]
        lines += [f"- `{r['file']}` ({r['bytes'] / 1e6:.1f} MB)" for r in recordings]
    if plots:
        lines += ["", "## Plots", ""] + [f"![{p}]({p})" for p in plots]
    return "\n".join(lines) + "\n"


def _drift_lines(drift: DriftCheck, history: Path) -> list[str]:
    if not drift.checked:
        return [f"Drift: **not checked** ({drift.note}; history `{history}`).", ""]
    across = ([f"Compared across versions: {', '.join(drift.version_changes)}.", ""]
              if drift.version_changes else [])
    if not drift.drifted:
        return [f"Drift: none since run `{drift.previous_run}` (factor {DRIFT_FACTOR:g}).", "",
                *across]
    named = any(d.versions for d in drift.drifted)
    lines = [f"## Drift since run `{drift.previous_run}`", "", *across,
             "| metric | previous | now | factor |" + (" versions changed |" if named else ""),
             "|---|---|---|---|" + ("---|" if named else "")]
    lines += [f"| {d.metric} | {number_text(d.previous)} | {number_text(d.now)} | "
              f"{d.factor:.2f} |" + (f" {d.versions or '-'} |" if named else "")
              for d in drift.drifted]
    return [*lines, ""]


def _steps_lines(result) -> list[str]:
    """Each engine's step as derived for this vehicle (``harness.check.substeps``)."""
    if result.steps is None:
        return []
    return ["## Each engine's step", "",
            "Judged responses run at the scenario's dt / k, k derived for this vehicle from "
            "the error model and each parameter's effect:", "", "```",
            result.steps.text(), "```", ""]


def _vote_lines(result: RunResult) -> list[str]:
    if not result.votes:
        return []
    lines = ["## Three-way verdicts", "",
             "Who disagrees with whom: an engine against the reference by its check, two "
             "engines by the sum of their bounds; the outlier disagrees with all the others, "
             "which agree.", ""]
    lines += [f"- {v.check}: " + (f"**outlier {v.outlier}**: " if v.outlier else "")
              + v.message for v in result.votes]
    return [*lines, ""]


def _matrix_details(result: RunResult) -> list[str]:
    lines = ["## Matrices: max|A - A_ref| / max|A_ref|", "", "| source | M | K | S | G | H |",
             "|---" * 6 + "|"]
    for c in result.matrix_checks:
        if not any(k in c.errors for k in "MKSGH"):
            continue  # an equilibrium row: its error is in the verdict table
        errs = " | ".join(number_text(c.errors.get(k, float("nan"))) for k in "MKSGH")
        lines.append(f"| {c.source} | {errs} |")
    return [*lines, ""]


def _modal_details(result: RunResult) -> list[str]:
    if "deformation" not in result.modal:
        return []
    table = result.modal["deformation"]
    lines = ["## Modes", "",
             "`|lambda|/2pi` is the damped mode's natural frequency, `undamped` the frequency of "
             "S v = w^2 M v; each engine's relative frequency error and MAC against the "
             "assembler, and its verdict (tolerances in summary.json).", "",
             "| mode | abs(lambda)/2pi [Hz] | undamped [Hz] | zeta | " + " | ".join(
                 f"{c.source} df/f | {c.source} MAC" for c in result.modal_checks) + " |",
             "|---" * (4 + 2 * len(result.modal_checks)) + "|"]
    undamped = table.undamped_frequencies_hz
    for k, mode in enumerate(table.modes):
        cells = " | ".join(f"{number_text(c.frequency_errors[k])} | {c.mac[k]:.9f}"
                           for c in result.modal_checks)
        f0 = f"{undamped[k]:.4f}" if k < len(undamped) else ""
        lines.append(f"| {k + 1} | {mode.frequency_hz:.4f} | {f0} | {mode.damping_ratio:.4f} | "
                     f"{cells} |")
    verdicts = " | ".join(f"{c.verdict.value.upper()} | " for c in result.modal_checks)
    lines.append(f"| verdict | | | | {verdicts} |")
    return [*lines, ""]


def _convergence_details(result: RunResult) -> list[str]:
    if not result.convergence:
        return []
    steps = sorted({dt for c in result.convergence for dt in c.dts}, reverse=True)
    lines = ["## Convergence (smooth scenario): worst error per step", "",
             "| source | integrator | " + " | ".join(f"dt {dt:g}" for dt in steps)
             + " | order |", "|---" * (3 + len(steps)) + "|"]
    for c in result.convergence:
        error = dict(zip(c.dts, c.errors, strict=True))
        lines.append(f"| {c.source} | {c.integrator} | "
                     + " | ".join(number_text(error[dt]) if dt in error else "" for dt in steps)
                     + f" | {c.order:.2f} |")
    return [*lines, ""]


#: The errors the work-precision table reads the CPU time for [-].
WORK_PRECISION_ERRORS = (1e-3, 1e-4, 1e-5)


#: The smooth convergence scenario's title of the work-precision table.
SMOOTH_TITLE = "smooth scenario, against the exact linear response"
#: The bump's (``convergence.WORK_PRECISION_SCENARIO``, its own ladder).
BUMP_TITLE = "bump-10, the coarsest three steps, against the exact nonlinear motion"


def work_precision_lines(studies, title: str = SMOOTH_TITLE) -> list[str]:
    """CPU time each engine and integrator needs for each of ``WORK_PRECISION_ERRORS``, read
    off the line through its study's (error, CPU time) points (markdown)."""
    timed = [c for c in studies if c.seconds]
    if not timed:
        return []
    heads = " | ".join(f"{e:g}" for e in WORK_PRECISION_ERRORS)
    lines = [f"## Work-precision ({title}): CPU seconds for a peak-normalised error", "",
             "Each simulation's CPU time (`time.process_time`, one BLAS thread; the best of up "
             "to 3 runs where one is under 0.05 s) against its error; the time for an error is "
             "read off the least-squares line in log-log, * where that extrapolates beyond the "
             "errors measured.", "", f"| source | integrator | {heads} |",
             "|---" * (2 + len(WORK_PRECISION_ERRORS)) + "|"]
    for c in timed:
        cells = []
        for error in WORK_PRECISION_ERRORS:
            cpu, outside = c.cpu_for(error)
            cells.append("n/a" if not math.isfinite(cpu) else
                         f"{cpu:.3g}" + ("*" if outside else ""))
        lines.append(f"| {c.source} | {c.integrator} | " + " | ".join(cells) + " |")
    return [*lines, ""]


@dataclasses.dataclass(frozen=True)
class Report:
    """What the report concluded, for the job's exit status and stdout line.

    Parameters
    ----------
    passed : bool
        No check failed or erred, no stage failed, nothing drifted.
    verdict : str
        The headline (``"PASSED"`` or ``"FAILED: 3 failures (...)"``).
    drift : DriftCheck
    warnings : tuple of str
        Skipped history lines.
    summary : dict
        As written to summary.json.
    """

    passed: bool
    verdict: str
    drift: DriftCheck
    warnings: tuple[str, ...]
    summary: dict


def write_summary(result: RunResult, out: Path, *, status: str) -> None:
    """summary.json as far as the run got (before the plots, recordings and history)."""
    summary = summary_json(result, DriftCheck(False, None, (), "not yet checked"), [], [],
                           status=status)
    write_atomic(out / "summary.json", json.dumps(summary, indent=1))


def _stage_failure(stage: str, exc: Exception) -> Failure:
    return Failure("report", stage, f"{type(exc).__name__}: {exc}".splitlines()[0])


def write_report(result: RunResult, out: Path, history: Path, recordings: list[dict], *,
                 workers: Workers | None = None) -> Report:
    """Write plots, summary.json and summary.md into ``out`` and append to ``history``.

    Each stage that fails (reading or appending the history, the plots, summary.md) becomes a
    failure of that stage in the summary; the others still run. The plots are units for
    ``workers`` (default: this process).
    """
    failures: list[Failure] = []
    past = read_history(history)
    if past.error:
        failures.append(Failure("report", "history", past.error))
        drift = DriftCheck(False, None, (), f"history unreadable: {past.error}")
    else:
        drift = check_drift(result, past.runs)
    made: list[str] = []
    start = time.perf_counter()
    try:
        written = plots.write_plots(result, out, list(past.runs), metrics=key_metrics(result),
                                    drifted=[d.to_json() for d in drift.drifted],
                                    workers=workers)
        made = list(written.files)
        failures += [Failure("report", lost.label, lost.message) for lost in written.lost]
    except Exception as exc:  # noqa: BLE001 - a plot that fails must not lose the report
        failures.append(_stage_failure("plots", exc))
    result = dataclasses.replace(result, timings={**result.timings,
                                                  "plots": time.perf_counter() - start})
    passed = not any(r.failed for r in verdict_rows(
        dataclasses.replace(result, failures=result.failures + tuple(failures)), drift.drifted))
    try:
        append_history(history, result, passed=passed)
    except OSError as exc:
        failures.append(Failure("report", "history", f"history {history}: cannot be written "
                                f"({exc.strerror or exc})"))
    result = dataclasses.replace(result, failures=result.failures + tuple(failures))
    summary = summary_json(result, drift, recordings, made, history=past)
    write_atomic(out / "summary.json", json.dumps(summary, indent=1))
    try:
        write_atomic(out / "summary.md", summary_markdown(result, drift, made, recordings,
                                                          history))
    except OSError as exc:
        summary = {**summary, "passed": False}
        summary["failures"] = [*summary["failures"], _stage_failure("summary.md", exc).to_json()]
        write_atomic(out / "summary.json", json.dumps(summary, indent=1))
    return Report(summary["passed"], summary["verdict"], drift, past.warnings, summary)
