"""The report of a run: summary.json, summary.md, PNG plots, and the history across runs.

A sink: it reads a ``RunResult`` and writes files, atomically (a temporary file renamed into
place), so that a crash or Ctrl-C never leaves a half-written summary.
"""

from __future__ import annotations

import json
import math
import os
import tempfile
from collections.abc import Mapping
from pathlib import Path

import numpy as np

from harness.check.compare import Verdict
from harness.nightly.pipeline import RunResult

__all__ = ["DRIFT_FACTOR", "append_history", "drift", "key_metrics", "write_atomic",
           "write_report"]

#: A key error that grows by more than this factor since the previous run is flagged as drift
#: even while within tolerance: errors of a deterministic computation on the same machine
#: repeat to a few percent, so a factor of 2 is a real change.
DRIFT_FACTOR = 2.0
#: Errors below this are round-off noise, whose ratios mean nothing; drift ignores them.
DRIFT_FLOOR = 1e-12


def write_atomic(path: Path, text: str) -> None:
    """Write ``text`` to ``path`` through a temporary file in the same folder."""
    path = Path(path)
    fd, tmp = tempfile.mkstemp(dir=path.parent, prefix=f".{path.name}.", suffix=".tmp")
    try:
        with os.fdopen(fd, "w", encoding="utf-8") as handle:
            handle.write(text)
            handle.flush()
            os.fsync(handle.fileno())
        os.replace(tmp, path)
    except BaseException:
        Path(tmp).unlink(missing_ok=True)
        raise


def _clean(value):
    """JSON-safe: non-finite floats become strings."""
    if isinstance(value, float) and not math.isfinite(value):
        return str(value)
    if isinstance(value, dict):
        return {k: _clean(v) for k, v in value.items()}
    if isinstance(value, list | tuple):
        return [_clean(v) for v in value]
    if isinstance(value, np.floating):
        return _clean(float(value))
    return value


def key_metrics(result: RunResult) -> dict[str, float]:
    """The numbers the history follows: worst errors per check."""
    out: dict[str, float] = {}
    for c in result.matrix_checks:
        out[f"matrices/{c.source}"] = c.worst
    for c in result.modal_checks:
        out[f"modes/{c.source}/frequency"] = max(c.frequency_errors)
    for s in result.scenarios:
        for c in s.comparisons:
            out[f"response/{s.name}/{c.source}"] = c.worst
    for c in result.convergence:
        out[f"order/{c.source}/{c.integrator}"] = c.order
    return out


def summary_json(result: RunResult, drifted: list[dict], recordings: list[dict],
                 plots: list[str]) -> dict:
    """Every metric, tolerance and verdict, with provenance and timings."""
    return _clean({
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
                        "checks": list(result.convergence_checks)},
        "drift": drifted,
        "key_metrics": key_metrics(result),
        "recordings": recordings,
        "plots": plots,
    })


def _fmt(x: float) -> str:
    return f"{x:.2e}" if isinstance(x, float) and math.isfinite(x) else str(x)


def _mark(verdict: Verdict | str) -> str:
    value = verdict.value if isinstance(verdict, Verdict) else verdict
    return {"pass": "PASS", "fail": "**FAIL**", "error": "**ERROR**"}[value]


def summary_markdown(result: RunResult, drifted: list[dict], plots: list[str],
                     recordings: list[dict]) -> str:
    """A page a person reads in a minute: what passed, what failed, by how much."""
    p = result.provenance
    lines = [f"# crosscheck run {result.run_id}: {'PASSED' if result.passed else 'FAILED'}",
             "",
             f"Vehicle `{result.model.name}`, commit `{p['git_commit'][:12]}`, "
             f"mujoco {p['versions']['mujoco']}, exudyn {p['versions']['exudyn']}, "
             f"total {sum(result.timings.values()):.1f} s.", ""]
    if result.failures:
        lines += ["## Failures", ""] + [f"- **{f.source}** ({f.stage}): {f.message}"
                                        for f in result.failures] + [""]
    if drifted:
        lines += ["## Drift since the previous run", "",
                  "| metric | previous | now | factor |", "|---|---|---|---|"]
        lines += [f"| {d['metric']} | {_fmt(d['previous'])} | {_fmt(d['now'])} | "
                  f"{d['factor']:.2f} |" for d in drifted] + [""]
    lines += ["## Matrices against the deformation method", "",
              "| source | M | K | S | G | H | tolerance | verdict |", "|---" * 8 + "|"]
    for c in result.matrix_checks:
        errs = " | ".join(_fmt(c.errors.get(k, float("nan"))) for k in "MKSGH")
        lines.append(f"| {c.source} | {errs} | {c.tolerance.value:.0e} | {_mark(c.verdict)} |")
    lines += ["", "## Modes", "", "| mode | f_n [Hz] | zeta | " + " | ".join(
        f"{c.source} df/f | {c.source} MAC" for c in result.modal_checks) + " |",
              "|---" * (3 + 2 * len(result.modal_checks)) + "|"]
    for k, mode in enumerate(result.modal["deformation"].modes):
        cells = " | ".join(f"{_fmt(c.frequency_errors[k])} | {c.mac[k]:.9f}"
                           for c in result.modal_checks)
        lines.append(f"| {k + 1} | {mode.frequency_hz:.4f} | {mode.damping_ratio:.4f} | "
                     f"{cells} |")
    lines += ["", "## Time responses against the exact linear response", "",
              "Worst peak-normalised coordinate error per scenario and engine.", "",
              "| scenario | source | integrator | dt [s] | error | tolerance | verdict |",
              "|---|---|---|---|---|---|---|"]
    for s in result.scenarios:
        for c in s.comparisons:
            tol = _fmt(c.tolerance.value) if c.tolerance else "-"
            lines.append(f"| {s.name} | {c.source} | {c.integrator} | {c.dt:g} | "
                         f"{_fmt(c.worst)} | {tol} | {_mark(c.verdict)} |")
        for c in s.cross:
            lines.append(f"| {s.name} | {c.source} vs {c.reference} | | | {_fmt(c.worst)} | "
                         f"(informative) | |")
    if result.convergence:
        lines += ["", "## Convergence (smooth scenario)", "",
                  "| source | integrator | observed order | expected | verdict |",
                  "|---|---|---|---|---|"]
        for c, chk in zip(result.convergence, result.convergence_checks, strict=True):
            exp = chk["expected"]
            lines.append(f"| {c.source} | {c.integrator} | {c.order:.2f} | "
                         f"{exp['low']:.1f}..{exp['high']:.1f} | {_mark(chk['verdict'])} |")
    lines += ["", f"## Paper audit: {len(result.audit)} misprint(s) or ambiguities", ""]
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


def read_history(path: Path) -> list[dict]:
    """The runs recorded so far (a damaged line is skipped, not fatal)."""
    if not path.exists():
        return []
    out = []
    for line in path.read_text(encoding="utf-8").splitlines():
        try:
            out.append(json.loads(line))
        except json.JSONDecodeError:
            continue
    return out


def drift(now: Mapping[str, float], previous: Mapping[str, float] | None) -> list[dict]:
    """Key errors that grew by more than ``DRIFT_FACTOR`` since the previous run."""
    if not previous:
        return []
    out = []
    for name, value in now.items():
        before = previous.get(name)
        if name.startswith("order/") or before is None:
            continue
        if not (isinstance(value, float) and isinstance(before, float)):
            continue
        if value <= DRIFT_FLOOR:
            continue
        factor = value / max(before, DRIFT_FLOOR)
        if factor > DRIFT_FACTOR:
            out.append({"metric": name, "previous": before, "now": value, "factor": factor})
    return out


def append_history(path: Path, result: RunResult) -> None:
    """Append one line for this run (O_APPEND: concurrent runs do not interleave lines)."""
    record = _clean({"run_id": result.run_id, "started": result.provenance["started"],
                     "git_commit": result.provenance["git_commit"], "passed": result.passed,
                     "metrics": key_metrics(result)})
    with open(path, "a", encoding="utf-8") as handle:
        handle.write(json.dumps(record) + "\n")


def write_report(result: RunResult, out: Path, history: Path,
                 recordings: list[dict]) -> dict:
    """Write plots, summary.json and summary.md into ``out`` and append to ``history``.

    Returns the summary (as written to summary.json).
    """
    from harness.nightly import plots

    previous = read_history(history)
    last = previous[-1]["metrics"] if previous else None
    drifted = drift(key_metrics(result), last)
    made = plots.write_plots(result, out, previous)
    summary = summary_json(result, drifted, recordings, made)
    write_atomic(out / "summary.json", json.dumps(summary, indent=1))
    write_atomic(out / "summary.md", summary_markdown(result, drifted, made, recordings))
    append_history(history, result)
    return summary
