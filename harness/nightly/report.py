"""The report of a run: summary.json, summary.md and the PNG plots; it appends to the history.

A sink: it reads a ``RunResult`` (and the verdict rows built from it) and writes files,
atomically (a temporary file renamed into place), so that a crash or Ctrl-C never leaves a
half-written summary. It computes no metric: every number is read from the comparisons.
"""

from __future__ import annotations

import json
from pathlib import Path

from harness.nightly import plots
from harness.nightly.files import json_safe, write_atomic
from harness.nightly.history import append_history, drift, read_history
from harness.nightly.metrics import key_metrics
from harness.nightly.pipeline import RunResult
from harness.nightly.verdicts import headline, markdown, number_text, verdict_rows

__all__ = ["summary_json", "summary_markdown", "write_report"]


def summary_json(result: RunResult, drifted: list[dict], recordings: list[dict],
                 plots: list[str]) -> dict:
    """Every metric, tolerance and verdict, with provenance and timings."""
    return json_safe({
        "run_id": result.run_id,
        "passed": result.passed,
        "provenance": result.provenance,
        "timings_s": dict(result.timings),
        "failures": [f.to_json() for f in result.failures],
        "matrices": [c.to_json() for c in result.matrix_checks],
        "modes": {"tables": {k: t.to_json() for k, t in result.modal.items()},
                  "checks": [c.to_json() for c in result.modal_checks]},
        "audit": [f.to_json() for f in result.audit],
        "scenarios": [{"name": s.name, "definition": s.definition, "seconds": s.seconds,
                       "comparisons": [c.to_json() for c in s.comparisons],
                       "engine_vs_engine": [c.to_json() for c in s.cross]}
                      for s in result.scenarios],
        "convergence": {"studies": [c.to_json() for c in result.convergence],
                        "checks": [c.to_json() for c in result.convergence_checks]},
        "drift": drifted,
        "key_metrics": key_metrics(result),
        "recordings": recordings,
        "plots": plots,
    })


def summary_markdown(result: RunResult, drifted: list[dict], plots: list[str],
                     recordings: list[dict]) -> str:
    """A page a person reads in a minute: what passed, what failed, by how much."""
    p = result.provenance
    rows = verdict_rows(result)
    lines = [f"# crosscheck run {result.run_id}: {headline(rows)}", "",
             f"Vehicle `{result.model.name}`, commit `{p['git_commit'][:12]}`, "
             f"mujoco {p['versions']['mujoco']}, exudyn {p['versions']['exudyn']}, "
             f"total {sum(result.timings.values()):.1f} s.", ""]
    if result.failures:
        lines += ["## Failures", ""] + [f"- **{f.source}** ({f.stage}): {f.message}"
                                        for f in result.failures] + [""]
    if drifted:
        lines += ["## Drift since the previous run", "",
                  "| metric | previous | now | factor |", "|---|---|---|---|"]
        lines += [f"| {d['metric']} | {number_text(d['previous'])} | {number_text(d['now'])} | "
                  f"{d['factor']:.2f} |" for d in drifted] + [""]
    lines += ["## Verdicts", "",
              "Every check: matrices and modes against the deformation method, time responses "
              "(worst peak-normalised coordinate error) against the exact linear response, "
              "observed orders of the convergence study.", "", *markdown(rows), ""]
    lines += _matrix_details(result) + _modal_details(result) + _convergence_details(result)
    lines += [f"## Paper audit: {len(result.audit)} misprint(s) or ambiguities", ""]
    lines += [f"- {f.where}" + (f" {f.matrix}[{f.row},{f.col}]" if f.matrix else "")
              + f": printed `{f.printed}`, derived `{f.derived}`" for f in result.audit
              if f.matrix]
    lines += [f"- {f.where}" + (" (ambiguous OCR)" if f.note else "") for f in result.audit
              if not f.matrix]
    lines += ["", "## Timings [s]", "", "| stage | seconds |", "|---|---|"]
    lines += [f"| {k} | {v:.2f} |" for k, v in result.timings.items()]
    if recordings:
        lines += ["", "## Recordings", "", "Open with `rerun FILE.rrd`.", ""]
        lines += [f"- `{r['file']}` ({r['bytes'] / 1e6:.1f} MB)" for r in recordings]
    if plots:
        lines += ["", "## Plots", ""] + [f"![{p}]({p})" for p in plots]
    return "\n".join(lines) + "\n"


def _matrix_details(result: RunResult) -> list[str]:
    lines = ["## Matrices: max|A - A_ref| / max|A_ref|", "", "| source | M | K | S | G | H |",
             "|---" * 6 + "|"]
    for c in result.matrix_checks:
        errs = " | ".join(number_text(c.errors.get(k, float("nan"))) for k in "MKSGH")
        lines.append(f"| {c.source} | {errs} |")
    return [*lines, ""]


def _modal_details(result: RunResult) -> list[str]:
    if "deformation" not in result.modal:
        return []
    lines = ["## Modes", "", "| mode | f_n [Hz] | zeta | " + " | ".join(
        f"{c.source} df/f | {c.source} MAC" for c in result.modal_checks) + " |",
             "|---" * (3 + 2 * len(result.modal_checks)) + "|"]
    for k, mode in enumerate(result.modal["deformation"].modes):
        cells = " | ".join(f"{number_text(c.frequency_errors[k])} | {c.mac[k]:.9f}"
                           for c in result.modal_checks)
        lines.append(f"| {k + 1} | {mode.frequency_hz:.4f} | {mode.damping_ratio:.4f} | "
                     f"{cells} |")
    return [*lines, ""]


def _convergence_details(result: RunResult) -> list[str]:
    if not result.convergence:
        return []
    steps = result.convergence[0].dts
    lines = ["## Convergence (smooth scenario): worst error per step", "",
             "| source | integrator | " + " | ".join(f"dt {dt:g}" for dt in steps)
             + " | order |", "|---" * (3 + len(steps)) + "|"]
    for c in result.convergence:
        lines.append(f"| {c.source} | {c.integrator} | "
                     + " | ".join(number_text(e) for e in c.errors) + f" | {c.order:.2f} |")
    return [*lines, ""]


def write_report(result: RunResult, out: Path, history: Path,
                 recordings: list[dict]) -> dict:
    """Write plots, summary.json and summary.md into ``out`` and append to ``history``.

    Returns the summary (as written to summary.json).
    """
    previous = read_history(history)
    last = previous[-1]["metrics"] if previous else None
    drifted = drift(key_metrics(result), last)
    made = plots.write_plots(result, out, previous, metrics=key_metrics(result), drifted=drifted)
    summary = summary_json(result, drifted, recordings, made)
    write_atomic(out / "summary.json", json.dumps(summary, indent=1))
    write_atomic(out / "summary.md", summary_markdown(result, drifted, made, recordings))
    append_history(history, result)
    return summary
