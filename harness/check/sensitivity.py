"""Detection power: which check catches which fault, and from what size on.

For every engine and every fault of the catalogue (``harness.check.faults``) the study runs every
check of the nightly job with the faulty engine against the true reference (the matrices, the
modes, each scenario's response, the convergence order; ``harness.check.detection``), at the
fault's nominal size. For a fault with a continuous size it then bisects, on a log scale, the
threshold of each check between ``SMALLEST_SIZE`` and the kind's largest size. Bisection runs on
``BISECTION_SCENARIOS`` only (the 3 s deterministic roads); the 5 s random roads are checked at
the nominal size. A control runs the unmutated engine on every check and on the random roads
with other seeds: any FAIL there is a false alarm.

``plan`` computes the true references once for every engine and returns the study's
independent units (``harness.check.trials``: each engine's control, each engine carrying each
fault), picklable, so that the nightly job runs them in its worker processes;
``Plan.report`` gathers their results in the units' order. ``run`` and ``nightly`` run the
units here, one after the other.

The targets are measured, not assumed: ``Targets`` says which hold. A parameter counts as a
miss of the response target only where the error model predicts that the engine's response
checks, on the scenarios this study runs, can see it at ``RESPONSE_TARGET``
(``harness.check.reach``); a parameter out of reach (the tractor's tyre dampings; a subset of
scenarios that leaves out the one that sees it) is reported with the smallest size predicted
detectable and where, not counted.
"""

from __future__ import annotations

import dataclasses
from collections.abc import Callable, Mapping, Sequence

from harness.check import detection
from harness.check.detection import CheckResult
from harness.check.faults import BLIND_SPOTS, UNSUPPORTED, Fault, FaultKind, catalogue, find_fault
from harness.check.reach import RESPONSE_TARGET, Reach
from harness.check.trials import BISECTION_SCENARIOS, ControlTrial, FaultOutcome, FaultTrial
from harness.engines import engine as engine_named
from harness.errors import BadInput
from harness.inputs.scenarios import Scenario, get_scenario, scenario_names
from harness.model.zoo import DEFAULT_VEHICLE, load_vehicle

__all__ = ["BISECTION_SCENARIOS", "NIGHTLY_SEEDS", "FaultOutcome", "Plan", "SensitivityConfig",
           "SensitivityReport", "Targets", "nightly", "nightly_config", "nightly_plan", "plan",
           "run"]

#: The issue's targets: every parameter caught at this size by the matrices [-] ...
MATRIX_TARGET = 1e-6
#: Seeds of the false-alarm control (the default ISO roads use 8608).
CONTROL_SEEDS = tuple(range(1, 21))
#: The nightly job's control: one seed (its own run is the control on the default seed).
NIGHTLY_SEEDS = (1,)


@dataclasses.dataclass(frozen=True)
class SensitivityConfig:
    """What one study covers.

    Parameters
    ----------
    engines : tuple of str
    faults : tuple of str
        Fault names (empty: the whole catalogue).
    scenarios : tuple of str
        Scenarios of the response checks (empty: all registered).
    seeds : tuple of int
        Random-road seeds of the false-alarm control, one road per seed, the random
        scenarios in turn (empty: no control on other seeds).
    bisection : bool
        Whether to bisect the thresholds of continuous faults.
    vehicle : str
    stop_at_detection : bool
        Run each fault's checks only until one detects it (a parameter: until a response
        check does, for the response target), the cheapest and tightest first; the other
        cells stay unrun.
    own_controls : bool
        Whether the control runs every check of the unmutated engine too (the nightly job's
        own verdicts are that control).
    frequency : bool
        Whether the frequency check (the multisine road, ``harness.check.frequency``) is one of
        the checks: ``crosscheck sensitivity`` runs it, the nightly's detection stage not.
    """

    engines: tuple[str, ...] = ("mujoco", "exudyn", "drake")
    faults: tuple[str, ...] = ()
    scenarios: tuple[str, ...] = ()
    seeds: tuple[int, ...] = CONTROL_SEEDS
    bisection: bool = True
    vehicle: str = DEFAULT_VEHICLE
    stop_at_detection: bool = False
    own_controls: bool = True
    frequency: bool = False

    def to_json(self) -> dict:
        return {k: list(v) if isinstance(v, tuple) else v
                for k, v in dataclasses.asdict(self).items()}


@dataclasses.dataclass(frozen=True)
class Targets:
    """The issue's targets, as measured: each a list of what misses it (empty: met).

    ``blind_spots`` lists the uncaught faults that ``faults.BLIND_SPOTS`` names with the
    reason no check can see them, ``out_of_reach`` the parameters no response check of the
    study's scenarios is predicted to see at ``RESPONSE_TARGET``, each with where it is seen
    best (``Reach.text``): both shown, not counted as misses.
    """

    uncaught: tuple[str, ...]
    matrices_above_target: tuple[str, ...]
    responses_above_target: tuple[str, ...]
    false_alarms: tuple[str, ...]
    blind_spots: tuple[str, ...] = ()
    out_of_reach: tuple[str, ...] = ()

    @property
    def met(self) -> bool:
        return not (self.uncaught or self.matrices_above_target
                    or self.responses_above_target or self.false_alarms)

    def to_json(self) -> dict:
        out = {k: list(v) for k, v in dataclasses.asdict(self).items()}
        out.update(met=self.met, matrix_target=MATRIX_TARGET, response_target=RESPONSE_TARGET)
        return out


def _measurable(o: FaultOutcome, target: float, bisected: bool) -> bool:
    """Whether the study tells if ``o``'s parameter is caught at ``target``: bisected, or
    checked at a nominal size at or below it."""
    return o.fault.kind is FaultKind.PARAMETER and (bisected or o.fault.size <= target)


def _targets(outcomes: tuple[FaultOutcome, ...], controls: Mapping[str, tuple],
             bisected: bool, reach: Mapping[str, Reach]) -> Targets:
    missed = [o for o in outcomes if not o.caught_by]
    uncaught = tuple(f"{o.engine} {o.fault.name}" for o in missed
                     if (o.engine, o.fault.name) not in BLIND_SPOTS)
    blind = tuple(f"{o.engine} {o.fault.name}" for o in missed
                  if (o.engine, o.fault.name) in BLIND_SPOTS)
    matrices = tuple(f"{o.engine} {o.fault.name}" for o in outcomes
                     if _measurable(o, MATRIX_TARGET, bisected)
                     and (o.smallest(detection.CheckKind.MATRICES) or 1.0) > MATRIX_TARGET)
    above = [f"{o.engine} {o.fault.name}" for o in outcomes
             if _measurable(o, RESPONSE_TARGET, bisected)
             and (o.smallest(detection.CheckKind.RESPONSE) or 1.0) > RESPONSE_TARGET]
    responses = tuple(k for k in above if k not in reach or reach[k].reached)
    far = tuple(f"{k.split(' ', 1)[0]} {reach[k].text()}" for k in above
                if k in reach and not reach[k].reached)
    alarms = tuple(f"{engine} {r.check}" for engine, results in controls.items()
                   for r in results if r.detected)
    return Targets(uncaught, matrices, responses, alarms, blind, far)


@dataclasses.dataclass(frozen=True)
class SensitivityReport:
    """The detection study: every fault on every engine, the controls, the targets.

    Parameters
    ----------
    config : SensitivityConfig
    checks : mapping of str to tuple of str
        Each engine's checks, in table order.
    outcomes : tuple of FaultOutcome
    controls : mapping of str to tuple of CheckResult
        Each engine unmutated: every check, then the random roads on the control seeds.
    targets : Targets
    unsupported : mapping of str to str
        Faults the issue names that cannot be applied, and why.
    seconds : float
        Wall time of the whole study [s].
    """

    config: SensitivityConfig
    checks: Mapping[str, tuple[str, ...]]
    outcomes: tuple[FaultOutcome, ...]
    controls: Mapping[str, tuple[CheckResult, ...]]
    targets: Targets
    unsupported: Mapping[str, str]
    seconds: float

    def to_json(self) -> dict:
        return {"config": self.config.to_json(), "checks": {k: list(v) for k, v in
                                                            self.checks.items()},
                "outcomes": [o.to_json() for o in self.outcomes],
                "controls": {k: [r.to_json() for r in v] for k, v in self.controls.items()},
                "targets": self.targets.to_json(), "unsupported": dict(self.unsupported),
                "seconds": self.seconds}

    def misses(self, engine: str) -> tuple[str, ...]:
        """What of ``engine`` misses a target, in words (empty: every target met)."""
        t, head = self.targets, f"{engine} "

        def mine(items: tuple[str, ...], text: str) -> list[str]:
            return [text.format(i[len(head):]) for i in items if i.startswith(head)]

        return (*mine(t.uncaught, "{} uncaught"),
                *mine(t.matrices_above_target, f"{{}} not caught at {MATRIX_TARGET:g} by the "
                      "matrices"),
                *mine(t.responses_above_target, f"{{}} not caught at {RESPONSE_TARGET:g} by a "
                      "response"),
                *mine(t.false_alarms, "false alarm {}"))

    def table(self) -> str:
        """The detection-threshold table (markdown), one per engine, and the targets."""
        lines = []
        for engine, checks in self.checks.items():
            heads = [c.replace("response ", "") for c in checks]
            lines += [f"### {engine}", "", "| fault | size | " + " | ".join(heads) + " |",
                      "|---" * (len(heads) + 2) + "|"]
            for o in (o for o in self.outcomes if o.engine == engine):
                cells = [_cell(o, c) for c in checks]
                size = f"{o.fault.size:g} {o.fault.unit}" if o.fault.continuous else "-"
                lines.append(f"| {o.fault.name} | {size} | " + " | ".join(cells) + " |")
            lines.append("")
        lines += [_legend(), "", *self._target_lines(), *self.frequency_lines(),
                  f"Wall time: {self.seconds:.0f} s."]
        return "\n".join(lines)

    def domains(self) -> dict[str, tuple[str, ...]]:
        """The faults (``"engine fault"``) the frequency check caught and no time response
        did, and the reverse, among the outcomes where both ran (empty without the
        frequency check)."""
        only = {"frequency only": [], "time responses only": []}
        for o in self.outcomes:
            ran = {r.kind for r in o.results}
            if not {detection.CheckKind.FREQUENCY, detection.CheckKind.RESPONSE} <= ran:
                continue
            caught = {r.kind for r in o.results if r.detected}
            frequency = detection.CheckKind.FREQUENCY in caught
            time_domain = detection.CheckKind.RESPONSE in caught
            if frequency != time_domain:
                only["frequency only" if frequency else "time responses only"].append(
                    f"{o.engine} {o.fault.name}")
        return {k: tuple(v) for k, v in only.items()}

    def frequency_lines(self) -> list[str]:
        """Which faults the frequency domain catches that the time responses miss, and the
        reverse (none without the frequency check)."""
        if not any("frequency" in checks for checks in self.checks.values()):
            return []
        return [f"- caught by the {k.replace(' only', '')} and missed by the "
                f"{'time responses' if k.startswith('frequency') else 'frequency check'}: "
                + (", ".join(v) if v else "none") for k, v in self.domains().items()]

    def _target_lines(self) -> list[str]:
        t = self.targets

        def line(what: str, misses: tuple[str, ...]) -> str:
            return f"- {what}: " + ("met" if not misses else "missed by " + ", ".join(misses))

        out = [line("every fault caught by at least one check", t.uncaught)]
        bisected = self.config.bisection
        if any(_measurable(o, MATRIX_TARGET, bisected) for o in self.outcomes):
            out.append(line(f"every parameter caught at {MATRIX_TARGET:g} by the matrices",
                            t.matrices_above_target))
        if any(_measurable(o, RESPONSE_TARGET, bisected) for o in self.outcomes):
            out.append(line(f"every parameter caught at {RESPONSE_TARGET:g} by a response "
                            "check of each engine", t.responses_above_target))
        seeds = len(self.config.seeds)
        out.append(line(f"no false alarm on the unmutated vehicle ({seeds} seeds)",
                        t.false_alarms))
        out += [f"- known blind spot, not caught: {b}: {BLIND_SPOTS[tuple(b.split(' ', 1))]}"
                for b in t.blind_spots]
        out += [f"- out of the response checks' reach on these scenarios (predicted): {r}"
                for r in t.out_of_reach]
        out += [f"- not applicable: {k}: {v}" for k, v in self.unsupported.items()]
        return out


def _cell(outcome: FaultOutcome, check: str) -> str:
    result = next((r for r in outcome.results if r.check == check), None)
    if result is None:
        return "·"
    mark = {"pass": "", "fail": "", "error": "E "}[result.verdict.value]
    if check in outcome.thresholds:
        return mark + outcome.thresholds[check].text()
    return mark + ("yes" if result.detected else "no")


def _legend() -> str:
    return ("A number is the smallest size bisection found detected (the fault's unit); "
            "'>x' not detected up to x, '<=x' detected down to x; yes/no: detected at the "
            "nominal size (no bisection); E: the faulty engine raised; ·: not run (the "
            "check stopped at the first detection).")


def _scenarios(config: SensitivityConfig) -> tuple[Scenario, ...]:
    names = config.scenarios or scenario_names()
    return tuple(get_scenario(n) for n in names)


def _faults(config: SensitivityConfig, model) -> tuple[Fault, ...]:
    every = catalogue(model)
    if not config.faults:
        return every
    return tuple(find_fault(every, name) for name in config.faults)


@dataclasses.dataclass(frozen=True)
class Plan:
    """A study prepared: the true references computed once, every unit ready to run.

    ``config`` and ``checks`` are the report's (``SensitivityReport``); ``controls`` holds one
    ``ControlTrial`` per engine, ``trials`` one ``FaultTrial`` per engine and fault, engine by
    engine, each engine's faults in catalogue order; ``reach`` where each engine's response
    checks are predicted to see each parameter fault (by ``"engine fault"``).
    """

    config: SensitivityConfig
    checks: Mapping[str, tuple[str, ...]]
    controls: tuple[ControlTrial, ...]
    trials: tuple[FaultTrial, ...]
    reach: Mapping[str, Reach] = dataclasses.field(default_factory=dict)

    @property
    def units(self) -> tuple[ControlTrial | FaultTrial, ...]:
        """Every unit, independent of the others: the controls, then the trials."""
        return (*self.controls, *self.trials)

    def report(self, results: Sequence, seconds: float) -> SensitivityReport:
        """The report of each unit's result, in the order of ``units`` (None: a unit that
        delivered nothing, left out of the report: its failure is the caller's) and the
        study's wall time [s]."""
        if len(results) != len(self.units):
            raise ValueError(f"{len(results)} results for {len(self.units)} units")
        done = len(self.controls)
        controls = {c.study.engine.name: r or ()
                    for c, r in zip(self.controls, results[:done], strict=True)}
        outcomes = tuple(r for r in results[done:] if r is not None)
        return SensitivityReport(self.config, self.checks, outcomes, controls,
                                 _targets(outcomes, controls, self.config.bisection,
                                          self.reach),
                                 dict(UNSUPPORTED), seconds)


def plan(config: SensitivityConfig = SensitivityConfig(), *, model=None,
         progress: Callable[[str], None] = lambda _msg: None) -> Plan:
    """The study's units, its references computed (one set shared by every engine, and the
    control roads'). Bad input (an unknown engine, fault or scenario) raises BadInput first.

    ``model`` (a ``Model``) replaces ``config.vehicle`` when given (the nightly job's model).
    """
    model = model if model is not None else load_vehicle(config.vehicle)
    faults = _faults(config, model)
    scenarios = _scenarios(config)
    engines = tuple(engine_named(name) for name in config.engines)
    if not engines:
        raise BadInput("--engines: give at least one engine")
    progress("sensitivity references")
    shared = detection.prepare(engines[0], model, scenarios, serves=engines[1:],
                               frequency=config.frequency)
    random = [s for s in scenarios if s.seed is not None]
    roads = tuple(detection.Road.of(shared, random[k % len(random)], seed)
                  for k, seed in enumerate(config.seeds if random else ()))
    studies = [shared.for_engine(engine) for engine in engines]
    # a bisected threshold is measured on BISECTION_SCENARIOS only: predict reach there
    names = [s.name for s in scenarios
             if not config.bisection or s.name in BISECTION_SCENARIOS]
    reach = {f"{e.name} {f.name}": shared.steps.reach(e.name, e.default_integrator,
                                                     f.target[0], scenarios=names)
             for e in engines for f in faults if f.kind is FaultKind.PARAMETER}
    return Plan(config, {s.engine.name: s.checks for s in studies},
                tuple(ControlTrial(s, roads, config.own_controls) for s in studies),
                tuple(FaultTrial(s, fault, config.stop_at_detection, config.bisection)
                      for s in studies for fault in faults), reach)


def nightly_config(model, *, engines: tuple[str, ...], scenarios: tuple[str, ...]
                   ) -> SensitivityConfig:
    """The nightly job's study of ``model``, only what its verdict needs: every fault at its
    nominal size, its checks tightest first until one detects it (a parameter: until a
    response check does), no bisection, the false-alarm control on ``NIGHTLY_SEEDS`` only
    (the job's own verdicts are the control of the unmutated engines)."""
    return SensitivityConfig(engines=engines, scenarios=scenarios, seeds=NIGHTLY_SEEDS,
                             bisection=False, vehicle=model.name, stop_at_detection=True,
                             own_controls=False)


def nightly_plan(model, *, engines: tuple[str, ...], scenarios: tuple[str, ...]) -> Plan:
    """``nightly_config``'s plan (the references computed)."""
    return plan(nightly_config(model, engines=engines, scenarios=scenarios), model=model)


def _run_plan(prepare: Callable[[], Plan], progress: Callable[[str], None]
              ) -> SensitivityReport:
    """Prepare a plan and run its units here, one after the other."""
    def body():
        ready = prepare()
        results = []
        for unit in ready.units:
            progress(unit.label)
            results.append(unit.run())
        return ready, results

    (ready, results), seconds = detection.timed(body)
    return ready.report(results, seconds)


def nightly(model, *, engines: tuple[str, ...], scenarios: tuple[str, ...],
            progress: Callable[[str], None] = lambda _msg: None) -> SensitivityReport:
    """``nightly_plan`` run in this process."""
    return _run_plan(lambda: plan(nightly_config(model, engines=engines, scenarios=scenarios),
                                  model=model, progress=progress), progress)


def run(config: SensitivityConfig = SensitivityConfig(), *, model=None,
        progress: Callable[[str], None] = lambda _msg: None) -> SensitivityReport:
    """The whole study in this process (``plan``'s units one after the other)."""
    return _run_plan(lambda: plan(config, model=model, progress=progress), progress)
