"""The version report: each key metric by release, the changes beyond tolerance, the releases
that could not be measured, as summary.json, summary.md, plots and a recording.

A change between consecutive measured releases is *flagged* when it is larger than the
tolerance the metric's own check uses (``key_tolerances``: a check's tolerance for an error,
the half-width of the accepted range for an observed order); a smaller change is reported as
a number. A release that fails to install, import or build the model has its own verdict,
kept apart from the numerical changes.
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Sequence
from pathlib import Path

from harness.nightly.files import json_safe, write_atomic
from harness.releases.study import Outcome, ReleaseRun

__all__ = ["Change", "VersionReport", "changes", "version_report", "write_version_report"]


@dataclasses.dataclass(frozen=True)
class Change:
    """A key metric's change from one measured release to the next."""

    metric: str
    before_release: str
    after_release: str
    before: float
    after: float
    tolerance: float | None
    flagged: bool

    @property
    def size(self) -> float:
        return abs(self.after - self.before)

    def to_json(self) -> dict:
        return {**dataclasses.asdict(self), "change": self.size}


def _moved(before: float, after: float, tolerance: float | None) -> bool:
    if not (math.isfinite(before) and math.isfinite(after)):
        return math.isfinite(before) != math.isfinite(after)
    return tolerance is not None and abs(after - before) > tolerance


def changes(runs: Sequence[ReleaseRun]) -> list[Change]:
    """Every metric's change between consecutive measured releases (in the order given)."""
    measured = [r for r in runs if r.outcome.measured]
    out = []
    for a, b in zip(measured, measured[1:], strict=False):
        for metric, before in a.metrics.items():
            if metric not in b.metrics or before is None or b.metrics[metric] is None:
                continue
            after = float(b.metrics[metric])
            tolerance = b.tolerances.get(metric, a.tolerances.get(metric))
            out.append(Change(metric, a.release, b.release, float(before), after, tolerance,
                              _moved(float(before), after, tolerance)))
    return out


@dataclasses.dataclass(frozen=True)
class VersionReport:
    """What ``crosscheck versions`` found: the runs in release order and their changes."""

    engine: str
    vehicle: str
    runs: tuple[ReleaseRun, ...]
    changes: tuple[Change, ...]

    @property
    def flags(self) -> tuple[Change, ...]:
        return tuple(c for c in self.changes if c.flagged)

    @property
    def failed(self) -> tuple[ReleaseRun, ...]:
        """The releases whose own run did not pass (unmeasured, or failing its checks)."""
        return tuple(r for r in self.runs if r.outcome is not Outcome.OK)

    @property
    def passed(self) -> bool:
        return not self.flags and not self.failed

    @property
    def metrics(self) -> list[str]:
        return sorted({m for r in self.runs for m in r.metrics})

    def to_json(self) -> dict:
        return {"engine": self.engine, "vehicle": self.vehicle, "passed": self.passed,
                "releases": [r.to_json() for r in self.runs],
                "table": {m: {r.release: r.metrics.get(m) for r in self.runs
                              if r.outcome.measured} for m in self.metrics},
                "flags": [c.to_json() for c in self.flags],
                "changes": [c.to_json() for c in self.changes]}


def version_report(engine: str, vehicle: str, runs: Sequence[ReleaseRun]) -> VersionReport:
    """The report of ``runs`` (already in release order)."""
    return VersionReport(engine, vehicle, tuple(runs), tuple(changes(runs)))


def _number(value) -> str:
    return "-" if value is None else f"{value:.3g}"


def markdown(report: VersionReport) -> str:
    """summary.md: the verdict, the releases, the flags, the table by release."""
    measured = [r for r in report.runs if r.outcome.measured]
    flagged = {(c.metric, c.after_release) for c in report.flags}
    verdict = "PASSED" if report.passed else (
        f"FAILED: {len(report.flags)} flagged change(s), {len(report.failed)} release(s) "
        "whose own run did not pass")
    lines = [f"# crosscheck versions: {report.engine} on {report.vehicle}", "",
             f"**{verdict}**", "", "## Releases", "",
             "| release | outcome | message | differs from the lock | seconds |",
             "|---|---|---|---|---|"]
    lines += [f"| {r.release} | {r.outcome.value} | {r.message} | "
              f"{', '.join(r.versions) or '-'} | {r.seconds:.1f} |" for r in report.runs]
    lines += ["", "## Flagged changes (larger than the metric's tolerance)", ""]
    lines += ([f"- `{c.metric}`: {c.before_release} -> {c.after_release}: "
               f"{_number(c.before)} -> {_number(c.after)} (change {_number(c.size)}, "
               f"tolerance {_number(c.tolerance)})" for c in report.flags] or ["None."])
    lines += ["", "## Key metrics by release (**bold**: flagged against the release before)",
              "", "| metric | " + " | ".join(r.release for r in measured) + " |",
              "|---|" + "---|" * len(measured)]
    for metric in report.metrics:
        cells = []
        for r in measured:
            text = _number(r.metrics.get(metric))
            cells.append(f"**{text}**" if (metric, r.release) in flagged else text)
        lines.append(f"| {metric} | " + " | ".join(cells) + " |")
    return "\n".join(lines) + "\n"


def write_version_report(report: VersionReport, out: Path) -> list[str]:
    """summary.json, summary.md, one plot per metric group and ``versions.rrd`` in ``out``;
    the names of the files written."""
    from harness.releases import plots

    out.mkdir(parents=True, exist_ok=True)
    import json

    write_atomic(out / "summary.json", json.dumps(json_safe(report.to_json()), indent=1))
    write_atomic(out / "summary.md", markdown(report))
    written = ["summary.json", "summary.md"]
    written += plots.write_plots(report, out)
    written.append(plots.write_recording(report, out / "versions.rrd", markdown(report)))
    return written
