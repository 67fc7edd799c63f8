"""The verdict table: one frozen row per check of a run, and the one way it is written.

Every sink that shows verdicts (summary.md, the job's stdout line, the recordings' report) builds
its table here, from the comparison results, so that all of them count the same checks the same
way: every FAIL and every ERROR (an engine or stage that raised included) is a failure.
"""

from __future__ import annotations

import dataclasses
import enum
import math
from collections.abc import Iterable, Sequence

from harness.check.compare import (
    MatrixComparison,
    ModalComparison,
    ResponseComparison,
    Verdict,
)
from harness.check.convergence import ConvergenceCheck
from harness.check.error_model import SAFETY_FACTOR
from harness.check.reach import RESPONSE_TARGET
from harness.check.sensitivity import SensitivityReport
from harness.check.tolerances import MODAL_TOLERANCES
from harness.check.vote import Vote
from harness.nightly.history import DRIFT_FACTOR, Drift
from harness.nightly.pipeline import Failure, RunResult, ScenarioResult

__all__ = ["Check", "VerdictRow", "failure_count", "headline", "markdown", "number_text",
           "outliers", "scenario_report", "scenario_rows", "sensitivity_rows", "verdict_rows",
           "vote_row"]


class Check(enum.Enum):
    """The kinds of check a run makes."""

    MATRICES = "matrices"
    MODES = "modes"
    RESPONSE = "response"
    ENGINE_PAIR = "engine-vs-engine"
    CONVERGENCE = "convergence"
    DRIFT = "drift"  # a key error that grew since the previous run
    STAGE = "stage"  # a source or stage that raised: no check could be made
    THREE_WAY = "three-way"  # the sources disagree: which one is the outlier (informative)
    SENSITIVITY = "sensitivity"  # the fault catalogue on one engine: every fault caught
    FREQUENCY = "frequency"  # an engine's lines on the multisine road within their bounds


@dataclasses.dataclass(frozen=True)
class VerdictRow:
    """One check of a run as the tables show it.

    Parameters
    ----------
    check : Check
    source : str
        ``"mujoco"``, or ``"exudyn vs mujoco"`` for an engine pair; for a ``THREE_WAY`` row the
        outlier (``""`` if none can be named).
    scenario : str
        The scenario (``""`` where none applies).
    integrator : str
    dt : float or None
        The step [s].
    measured : float
        The worst relative error [-], or the observed order for a convergence check.
    bound : str
        The tolerance as shown (``"5.56e-03"``, ``"0.9..1.1"``, ``"informative"``).
    bound_name : str
        The tolerance's name (``"RESPONSE_MUJOCO_RK4"``).
    verdict : Verdict or None
        None for an informative row (it neither passes nor fails).
    failing : tuple of str
        The parts that fail: matrix names for a matrix check, else empty.
    message : str
    stage : str
        For a ``STAGE`` row, the stage that raised (``"response bump-10"``).
    """

    check: Check
    source: str
    scenario: str = ""
    integrator: str = ""
    dt: float | None = None
    measured: float = math.nan
    bound: str = ""
    bound_name: str = ""
    verdict: Verdict | None = None
    failing: tuple[str, ...] = ()
    message: str = ""
    stage: str = ""

    @property
    def failed(self) -> bool:
        """FAIL or ERROR."""
        return self.verdict in (Verdict.FAIL, Verdict.ERROR)

    @property
    def failures(self) -> int:
        """How many failures the row counts: one per failing matrix, else one."""
        return max(1, len(self.failing)) if self.failed else 0

    @property
    def label(self) -> str:
        """``"matrices mujoco K, S"``, ``"response bump-10 exudyn"``, ``"convergence ..."``."""
        if self.check is Check.STAGE:
            return f"{self.stage} {self.source} (error)"
        if self.check is Check.DRIFT:
            return f"drift {self.source} x{self.measured:.1f}"
        if self.check is Check.THREE_WAY:
            return f"outlier {self.source or '(none)'} ({self.scenario or 'matrices'})"
        parts = [self.check.value, self.scenario, self.source, self.integrator
                 if self.check is Check.CONVERGENCE else ""]
        text = " ".join(p for p in parts if p)
        return f"{text} {', '.join(self.failing)}" if self.failing else text


def number_text(x: float) -> str:
    """A measured number as the tables show it (``1.46e-03``; ``nan`` as is)."""
    return f"{x:.2e}" if isinstance(x, float) and math.isfinite(x) else str(x)


def matrix_row(c: MatrixComparison) -> VerdictRow:
    failing = c.failing if c.verdict is not Verdict.PASS and c.errors else ()
    return VerdictRow(Check.MATRICES, c.source, measured=c.worst,
                      bound=f"{c.tolerance.value:.0e}", bound_name=c.tolerance.name,
                      verdict=c.verdict, failing=failing, message=c.message)


def modal_row(c: ModalComparison) -> VerdictRow:
    worst = max(c.frequency_errors, default=math.nan)
    tol = MODAL_TOLERANCES["frequency"]
    return VerdictRow(Check.MODES, c.source, measured=worst, bound=f"{tol.value:.0e}",
                      bound_name=tol.name, verdict=c.verdict)


def response_row(c: ResponseComparison) -> VerdictRow:
    if c.tolerance is None:
        return VerdictRow(Check.ENGINE_PAIR, f"{c.source} vs {c.reference}", c.scenario,
                          measured=c.worst, bound="informative", message=c.message)
    return VerdictRow(Check.RESPONSE, c.source, c.scenario, c.integrator, c.dt, c.worst,
                      number_text(c.tolerance.value), c.tolerance.name, c.verdict,
                      message=c.message)


def convergence_row(c: ConvergenceCheck) -> VerdictRow:
    return VerdictRow(Check.CONVERGENCE, c.source, integrator=c.integrator, measured=c.order,
                      bound=f"{c.expected.low:.1f}..{c.expected.high:.1f}",
                      bound_name="EXPECTED_ORDERS", verdict=c.verdict)


def frequency_row(c) -> VerdictRow:
    """One engine's frequency check (``harness.check.frequency.FrequencyCheck``): the worst
    line's amplitude, gain or phase error over its bound."""
    return VerdictRow(Check.FREQUENCY, c.source, scenario=c.drive, integrator=c.integrator,
                      measured=float(c.line_ratio.max()),
                      bound=f"1 (sqrt(2) tol peak; {SAFETY_FACTOR:g} x line error model)",
                      bound_name="FREQUENCY_LINE_BOUND", verdict=c.verdict,
                      message=f"{len(c.frequency_hz)} lines, tol {c.tolerance:.2g}")


def drift_row(d: Drift) -> VerdictRow:
    return VerdictRow(Check.DRIFT, d.metric, measured=d.factor, bound=f"x{DRIFT_FACTOR:g}",
                      bound_name="DRIFT_FACTOR", verdict=Verdict.FAIL,
                      message=f"{number_text(d.previous)} -> {number_text(d.now)}"
                      + (f" (versions changed: {d.versions})" if d.versions else ""))


def failure_row(f: Failure) -> VerdictRow:
    return VerdictRow(Check.STAGE, f.source, verdict=Verdict.ERROR, message=f.message,
                      stage=f.stage)


def vote_row(v: Vote) -> VerdictRow:
    """The three-way verdict of one vote: the outlier, or that none can be named."""
    return VerdictRow(Check.THREE_WAY, v.outlier or "",
                      "" if v.check == "matrices" else v.check, message=v.message,
                      bound="informative")


def sensitivity_rows(report: SensitivityReport | None) -> list[VerdictRow]:
    """One row per engine of the detection study: FAIL naming every target it misses."""
    if report is None:
        return []
    rows = []
    for engine in report.checks:
        outcomes = [o for o in report.outcomes if o.engine == engine]
        caught = sum(bool(o.caught_by) for o in outcomes)
        misses = report.misses(engine)
        blind = [b.split(" ", 1)[1] for b in report.targets.blind_spots
                 if b.startswith(f"{engine} ")]
        note = f", blind spot {', '.join(blind)} (faults.BLIND_SPOTS)" if blind else ""
        far = [r.split(" ")[1] for r in report.targets.out_of_reach
               if r.startswith(f"{engine} ")]
        note += (f", {len(far)} out of the responses' reach on these scenarios "
                 f"({', '.join(far)}; predicted, see the detection section)" if far else "")
        rows.append(VerdictRow(Check.SENSITIVITY, engine, measured=float(caught),
                               bound="every fault caught, every parameter in reach by a "
                               f"response at {RESPONSE_TARGET:g}",
                               bound_name="detection targets",
                               verdict=Verdict.FAIL if misses else Verdict.PASS,
                               failing=misses,
                               message=f"{caught}/{len(outcomes)} faults caught{note}"))
    return rows


def _vote_rows(votes: Iterable[Vote | None]) -> list[VerdictRow]:
    """A row for every vote where the sources disagree."""
    return [vote_row(v) for v in votes if v is not None and not v.agreed]


def scenario_rows(scenario: ScenarioResult) -> tuple[VerdictRow, ...]:
    """The rows of one scenario: its responses, engine pairs, three-way verdict and failures."""
    return (*(response_row(c) for c in scenario.comparisons + scenario.cross),
            *_vote_rows([scenario.vote]), *(failure_row(f) for f in scenario.failures))


def scenario_report(run_id: str, scenario: ScenarioResult, votes: Iterable[Vote] = (),
                    sensitivity: SensitivityReport | None = None) -> str:
    """The markdown a scenario's recording opens with: its verdict table, with the rows of
    the run's ``votes`` (the matrices') first, then the run's detection table if any."""
    lines = [f"# {scenario.name} (run {run_id})", "",
             *markdown([*_vote_rows(votes), *scenario_rows(scenario)])]
    return "\n".join(lines + sensitivity_lines(sensitivity))


def sensitivity_lines(report: SensitivityReport | None) -> list[str]:
    """The detection table of the run's sensitivity stage, as summary.md and the recordings
    show it (``[]`` without one)."""
    if report is None:
        return []
    return ["", "## Detection power: the fault catalogue (crosscheck sensitivity)", "",
            "Every fault applied inside one engine at its nominal size, every check against "
            "the true vehicle; a cell says whether the check detects it.", "",
            report.table(), ""]


def verdict_rows(result: RunResult, drifted: Iterable[Drift] = ()) -> tuple[VerdictRow, ...]:
    """Every check of a run, every failure of a stage (sources that raised), every drift."""
    rows = [*(matrix_row(c) for c in result.matrix_checks),
            *(modal_row(c) for c in result.modal_checks)]
    for s in result.scenarios:
        rows += [response_row(c) for c in s.comparisons + s.cross]
    rows += [convergence_row(c) for c in result.convergence_checks]
    rows += [frequency_row(c) for c in result.frequency]
    rows += sensitivity_rows(result.sensitivity)
    rows += _vote_rows(result.votes)
    rows += [failure_row(f) for f in result.failures]
    rows += [drift_row(d) for d in drifted]
    return tuple(rows)


def failure_count(rows: Sequence[VerdictRow]) -> int:
    """The number of failures the rows count (see ``VerdictRow.failures``)."""
    return sum(r.failures for r in rows)


def outliers(rows: Sequence[VerdictRow]) -> dict[str, list[str]]:
    """``{outlier: [the checks it is the outlier of]}`` (``""``: disagreement without one)."""
    out: dict[str, list[str]] = {}
    for r in rows:
        if r.check is Check.THREE_WAY:
            out.setdefault(r.source, []).append(r.scenario or "matrices")
    return out


def headline(rows: Sequence[VerdictRow]) -> str:
    """``"PASSED"`` or ``"FAILED: 3 failures (matrices mujoco K, S; response bump-10 mujoco);
    outlier mujoco (matrices, bump-10)"``: the failures, then who the three-way verdicts name."""
    failed = [r for r in rows if r.failed]
    if not failed:
        return "PASSED"
    count = failure_count(failed)
    named = "".join(f"; {'outlier ' + who if who else 'no single outlier'} "
                    f"({', '.join(checks)})" for who, checks in outliers(rows).items())
    return (f"FAILED: {count} failure{'s' if count != 1 else ''} "
            f"({'; '.join(r.label for r in failed)}){named}")


_HEAD = ("| check | scenario | source | integrator | dt [s] | measured | tolerance | verdict |",
         "|---|---|---|---|---|---|---|---|")
_MARK = {None: "", Verdict.PASS: "PASS", Verdict.FAIL: "**FAIL**", Verdict.ERROR: "**ERROR**"}


def _measured(row: VerdictRow) -> str:
    if row.check is Check.STAGE:
        return f"{row.stage}: {row.message}"
    if row.check is Check.CONVERGENCE:
        return f"order {row.measured:.2f}"
    if row.check is Check.DRIFT:
        return f"x{row.measured:.2f} ({row.message})"
    if row.check in (Check.THREE_WAY, Check.SENSITIVITY):
        return row.message
    return number_text(row.measured)


def markdown(rows: Sequence[VerdictRow]) -> list[str]:
    """The rows as a markdown table (its lines), or ``["(none)"]``."""
    if not rows:
        return ["(none)"]
    lines = list(_HEAD)
    for r in rows:
        dt = f"{r.dt:g}" if r.dt is not None else ""
        bound = f"{r.bound} ({r.bound_name})" if r.bound_name else r.bound
        lines.append(f"| {r.check.value} | {r.scenario} | {r.source} | {r.integrator} | {dt} | "
                     f"{_measured(r)} | {bound} | {_MARK[r.verdict]} |")
    return lines
