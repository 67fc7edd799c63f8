"""The detection study's units: one engine carrying one fault, or one engine's control.

A trial runs the checks of ``harness.check.detection`` with a faulty (or the unmutated) engine
against the true references, prepared once for every engine (``detection.prepare``) and carried
in the trial: a trial is frozen and picklable (its roads are ``detection.Memo``), so that the
nightly job's worker processes run the trials side by side (``harness.nightly.tasks``) and give
the results of one process, where the trials share one set of references and road samples.
"""

from __future__ import annotations

import dataclasses
from collections.abc import Mapping

from harness.check import detection
from harness.check.detection import CheckResult, Road, Study, Threshold
from harness.check.faults import Fault, FaultKind, FaultyEngine

__all__ = ["BISECTION_SCENARIOS", "ControlTrial", "FaultOutcome", "FaultTrial"]

#: Scenarios whose response checks are bisected: short and deterministic.
BISECTION_SCENARIOS = ("bump-10", "smooth-bump-10", "convergence-10", "pothole-15", "cleat-10")


@dataclasses.dataclass(frozen=True)
class FaultOutcome:
    """Every check of one engine carrying one fault.

    Parameters
    ----------
    engine : str
    fault : Fault
        At its nominal size.
    results : tuple of CheckResult
        Each check at the nominal size.
    thresholds : mapping of str to Threshold
        Per bisected check (continuous faults only).
    seconds : float
        Wall time [s].
    """

    engine: str
    fault: Fault
    results: tuple[CheckResult, ...]
    thresholds: Mapping[str, Threshold]
    seconds: float

    @property
    def caught_by(self) -> tuple[str, ...]:
        return tuple(r.check for r in self.results if r.detected)

    def smallest(self, kind: detection.CheckKind) -> float | None:
        """The smallest size found detected by a check of ``kind``: over the bisected
        thresholds, and the nominal size if a check of ``kind`` detects it (None: none)."""
        sizes = [t.detected for check, t in self.thresholds.items()
                 if check.split()[0] == kind.value and t.detected is not None]
        if self.fault.continuous and any(r.detected and r.kind is kind for r in self.results):
            sizes.append(self.fault.size)
        return min(sizes, default=None)

    def to_json(self) -> dict:
        return {"engine": self.engine, "fault": self.fault.to_json(),
                "detected": bool(self.caught_by), "caught_by": list(self.caught_by),
                "results": [r.to_json() for r in self.results],
                "thresholds": {k: t.to_json() for k, t in self.thresholds.items()},
                "seconds": self.seconds}


@dataclasses.dataclass(frozen=True)
class FaultTrial:
    """``study.engine`` carrying ``fault``: its checks at the nominal size, and thresholds.

    Parameters
    ----------
    study : Study
        The true references, for the engine on trial.
    fault : Fault
    stop_at_detection : bool
        Run the checks only until one detects the fault (a parameter: until a response check
        does, for the response target), the cheapest and tightest first.
    bisection : bool
        Bisect the thresholds of a continuous fault (not with ``stop_at_detection``).
    """

    study: Study
    fault: Fault
    stop_at_detection: bool
    bisection: bool

    @property
    def label(self) -> str:
        return f"sensitivity {self.study.engine.name} {self.fault.name}"

    def run(self) -> FaultOutcome:
        study, fault = self.study, self.fault
        faulty = FaultyEngine(study.engine, fault)
        if self.stop_at_detection:
            results, seconds = detection.timed(lambda: _until_detected(study, faulty))
            return FaultOutcome(study.engine.name, fault, results, {}, seconds)
        (results, thresholds), seconds = detection.timed(lambda: (
            tuple(detection.evaluate(study, faulty, c) for c in study.checks),
            {c: detection.threshold(study, fault, c) for c in study.checks
             if self.bisection and fault.continuous and _bisected(c)}))
        return FaultOutcome(study.engine.name, fault, results, thresholds, seconds)


@dataclasses.dataclass(frozen=True)
class ControlTrial:
    """``study.engine`` unmutated: every check (if ``own``), then the response check on each
    of ``roads`` (random roads on other seeds, prepared once for every engine)."""

    study: Study
    roads: tuple[Road, ...]
    own: bool

    @property
    def label(self) -> str:
        return f"sensitivity {self.study.engine.name} control"

    def run(self) -> tuple[CheckResult, ...]:
        study = self.study
        own = tuple(detection.evaluate(study, study.engine, c) for c in study.checks
                    if self.own)
        return own + tuple(detection.control(study, road) for road in self.roads)


def _likeliest_first(study: Study) -> tuple[str, ...]:
    """The checks, cheapest and most sensitive first: matrices, modes, the responses by the
    engine's bound on them (tightest first), the order study, the frequency check (its drive
    runs about 20 s of simulated time)."""
    integrator = study.engine.default_integrator.value
    name = study.engine.name
    bound = {f"response {s.name}": r.bound(name, integrator,
                                           study.steps.step(name, integrator, s.dt),
                                           study.omega_max).value
             for s, r in zip(study.scenarios, study.responses, strict=True)}
    later = {detection.CheckKind.ORDER: 1, detection.CheckKind.FREQUENCY: 2}
    return tuple(sorted(study.checks, key=lambda c: (
        later.get(detection.CheckKind(c.split()[0]), 0), bound.get(c, 0.0))))


def _until_detected(study: Study, faulty: FaultyEngine) -> tuple[CheckResult, ...]:
    """The checks likeliest first, until one detects the fault (a parameter fault: until a
    response check detects it, which the response target asks)."""
    wanted = (detection.CheckKind.RESPONSE if faulty.fault.kind is FaultKind.PARAMETER
              else None)
    out = []
    for check in _likeliest_first(study):
        result = detection.evaluate(study, faulty, check)
        out.append(result)
        if result.detected and wanted in (None, result.kind):
            break
    return tuple(out)


def _bisected(check: str) -> bool:
    """Whether ``check`` is bisected: not the frequency check (each of its runs is about 20 s
    of simulated time; its nominal size is reported), nor responses off the short
    deterministic scenarios."""
    kind, _, scenario = check.partition(" ")
    if kind == detection.CheckKind.FREQUENCY.value:
        return False
    return kind != detection.CheckKind.RESPONSE.value or scenario in BISECTION_SCENARIOS
