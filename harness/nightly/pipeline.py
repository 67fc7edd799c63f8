"""The nightly cross-check: every source, every scenario, the convergence study, one result.

``run(config)`` computes; it never writes. The report and the recorder are sinks that take the
frozen ``RunResult`` (``harness.nightly.report``, ``harness.nightly.record``); the job
(``harness.nightly.job``) owns folders and exit codes. An engine that raises, is missing or
returns non-finite numbers becomes a ``Failure`` of that engine; the rest goes on. The units
(``harness.nightly.tasks``) run in the job's worker processes (``harness.nightly.workers``),
their results gathered in a fixed order: ``--jobs N`` gives the results of ``--jobs 1``.
"""

from __future__ import annotations

import dataclasses
import math
import time
from collections.abc import Callable, Mapping

from harness.analysis.linear import ModalTable, modes
from harness.check.compare import (
    MatrixComparison,
    ModalComparison,
    Verdict,
    compare_matrices,
    compare_modes,
)
from harness.check.convergence import (
    WORK_PRECISION_RUNGS,
    WORK_PRECISION_SCENARIO,
    ConvergenceCheck,
    ConvergenceStudy,
    check_order,
    every,
    ladder_reference,
    work_precision_reference,
)
from harness.check.equilibrium import compare_equilibrium
from harness.check.frequency import ROAD_SPEED
from harness.check.sensitivity import SensitivityReport, nightly_plan
from harness.check.substeps import Steps, steps_of
from harness.check.tolerances import EXACT_TOLERANCE, EXPECTED_ORDERS
from harness.check.vote import Vote, matrix_vote
from harness.equations.deformation import assemble
from harness.equations.matrices import Matrices
from harness.equations.paper import Finding, audit
from harness.errors import BadInput
from harness.inputs.scenarios import CONVERGENCE_SCENARIO, get_scenario, scenario_names
from harness.model.description import Model
from harness.nightly.config import RunConfig
from harness.nightly.provenance import new_run_id, provenance
from harness.nightly.tasks import (
    EngineRun,
    Failure,
    FrequencyTask,
    JudgeTask,
    ResponseTask,
    ScenarioResult,
    SensitivityTask,
    StudyTask,
    guard,
    ladder,
)
from harness.nightly.workers import Lost, Workers
from harness.nonlinear.kinks import kink_times
from harness.sources import Source, engine_of, matrices_of, paper_exact

__all__ = ["Failure", "RunConfig", "RunResult", "ScenarioResult", "new_run_id", "run"]


@dataclasses.dataclass(frozen=True)
class RunResult:
    """The result of one nightly run. ``passed`` is the exit status's basis; ``notes`` say
    what was left out without a verdict depending on it (the bump's work-precision ladder
    when the exact equations refuse the vehicle)."""

    run_id: str
    config: RunConfig
    model: Model
    provenance: dict
    reference: Matrices
    matrices: Mapping[str, Matrices]
    matrix_checks: tuple[MatrixComparison, ...]
    modal: Mapping[str, ModalTable]
    modal_checks: tuple[ModalComparison, ...]
    audit: tuple[Finding, ...]
    scenarios: tuple[ScenarioResult, ...]
    convergence: tuple[ConvergenceStudy, ...]
    convergence_checks: tuple[ConvergenceCheck, ...]
    failures: tuple[Failure, ...]
    timings: Mapping[str, float]
    votes: tuple[Vote, ...] = ()
    sensitivity: SensitivityReport | None = None
    steps: Steps | None = None
    frequency: tuple = ()
    work_precision: tuple[ConvergenceStudy, ...] = ()
    notes: tuple[str, ...] = ()

    @property
    def passed(self) -> bool:
        checks = [*self.matrix_checks, *self.modal_checks, *self.convergence_checks]
        for s in self.scenarios:
            checks += list(s.comparisons)
        detection = self.sensitivity is None or self.sensitivity.targets.met
        checks += list(self.frequency)
        return not self.failures and detection and all(c.verdict is Verdict.PASS
                                                       for c in checks)


Progress = Callable[[str], None]


def _omega_max(modal: Mapping[str, ModalTable]) -> dict[str, float]:
    """Each source's highest undamped natural frequency [rad/s], from its own modal table."""
    return {name: 2 * math.pi * max(m.frequency_hz for m in table.modes)
            for name, table in modal.items() if table.modes}


def _matrices_stage(model: Model, config: RunConfig, failures: list):
    """Every source's matrices and their checks: the paper's derivations against the
    deformation method exactly, the engines against the reference (``reference_matrices``:
    the deformation method, or the exact equations' linearisation for points off the pitch
    axes or given free lengths); with given free lengths also each engine's equilibrium
    against the reference's (``harness.check.equilibrium``, a row ``<engine> equilibrium``)."""
    paper = assemble(model)  # = reference_matrices(model) on the pitch axes, assembled once
    reference = paper if paper_exact(model) else matrices_of(Source.NONLINEAR, model)
    mats = {"deformation": paper}
    checks = []
    for method in (Source.NEWTON, Source.LAGRANGE):
        mats[method.value] = matrices_of(method, model)
        checks.append(compare_matrices(mats[method.value], paper, EXACT_TOLERANCE))
    if reference is not paper:
        mats[reference.source] = reference
    for engine in config.engines:
        mat = guard(engine.value, "matrices", failures, lambda e=engine: matrices_of(e, model))
        if mat is not None:
            mats[engine.value] = mat
            checks.append(compare_matrices(mat, reference))
            if model.free_lengths_given:  # each engine found its own equilibrium: where?
                checks.append(compare_equilibrium(mat, reference))
    return reference, mats, checks


def _modes_stage(mats: Mapping[str, Matrices], failures: list) -> dict[str, ModalTable]:
    """The modal table of every source whose matrices allow one."""
    tables = {}
    for name, mat in mats.items():
        table = guard(name, "modes", failures, lambda m=mat: modes(m))
        if table is not None:
            tables[name] = table
    return tables


def _study_tasks(model: Model, config: RunConfig, failures: list) -> list[StudyTask]:
    """One study per engine that loads and integrator it is checked with, all against one
    exact reference per finest step (computed here, once)."""
    loaded = [e for e in config.engines
              if guard(e.value, "convergence", failures, lambda e=e: engine_of(e)) is not None]
    scenario = get_scenario(CONVERGENCE_SCENARIO)
    excitation = scenario.excitation(model)
    tasks = []
    for engine in loaded:
        reference = guard("linear", "convergence reference", failures, lambda e=engine: (
            ladder_reference(model, excitation, t_end=scenario.duration, dt=min(ladder(e)))))
        if reference is not None:
            tasks += [StudyTask(model, engine, name, reference) for (source, name)
                      in EXPECTED_ORDERS if source == engine.value]
    return tasks


def _work_precision_tasks(model: Model, engines, notes: list[str]) -> list[StudyTask]:
    """The bump's work-precision ladder: each engine's integrators over the coarsest
    ``WORK_PRECISION_RUNGS`` of its convergence ladder, against the exact motion (computed
    here once, on the finest rung of all, and subsampled to each engine's). A reference that
    cannot be computed (the exact equations refuse the vehicle) leaves the ladder out with a
    note: the diagram judges nothing, so it never fails the run."""
    bump = get_scenario(WORK_PRECISION_SCENARIO)
    rungs = {e: ladder(e)[:WORK_PRECISION_RUNGS] for e in engines}
    if not rungs:
        return []
    finest = min(min(r) for r in rungs.values())
    refused: list[Failure] = []
    reference = guard("nonlinear", "work-precision reference", refused,
                      lambda: work_precision_reference(
                          model, bump.excitation(model), t_end=bump.duration, dt=finest,
                          kinks=kink_times(bump, model)))
    if reference is None:
        notes.append(f"the bump's work-precision ladder was left out: {refused[0].message}")
        return []
    return [StudyTask(model, engine, name, every(reference, _stride(min(steps), finest)),
                      bump.name, steps)
            for engine, steps in rungs.items()
            for (source, name) in EXPECTED_ORDERS if source == engine.value]


def _stride(step: float, finest: float) -> int:
    """How many of the finest grid's samples one ``step`` [s] spans (a whole number: every
    engine's ladder halves from 4 ms or 2 ms)."""
    ratio = step / finest
    if abs(ratio - round(ratio)) > 1e-9 * ratio:
        raise ValueError(f"step {step:g} s is no whole multiple of {finest:g} s")
    return round(ratio)


def _studied(tasks: list[StudyTask], results: list, failures: list):
    """The studies that finished, their order checks (the convergence scenario's; the bump's
    ladder is for its work-precision diagram only) and the bump's; the others become
    failures."""
    studies, checks, bump = [], [], []
    for task, result in zip(tasks, results, strict=True):
        if isinstance(result, Lost):
            result = Failure(task.engine.value, task.label.replace(f" {task.engine.value}", ""),
                             result.message)
        if isinstance(result, Failure):
            failures.append(result)
        elif task.scenario != CONVERGENCE_SCENARIO:
            bump.append(result)
        else:
            studies.append(result)
            checks.append(check_order(result, EXPECTED_ORDERS[task.engine.value,
                                                              task.integrator]))
    return tuple(studies), tuple(checks), tuple(bump)


def _simulations_stage(model: Model, config: RunConfig, names, steps: Steps | None,
                       failures: list, notes: list[str],
                       workers: Workers, progress: Progress):
    """Every engine over every scenario and every convergence study: independent units, in
    one batch for the pool, the studies (the longest units) first."""
    studies = _study_tasks(model, config, failures) if config.convergence else []
    if config.convergence and WORK_PRECISION_SCENARIO in names:
        loaded = {t.engine: None for t in studies}
        studies += _work_precision_tasks(model, tuple(loaded), notes)
    responses = [ResponseTask(model, name, config.seed, engine, steps) for name in names
                 for engine in config.engines]
    done = workers.map([*studies, *responses], progress)
    runs = [_run_of(task, result) for task, result in zip(responses, done[len(studies):],
                                                          strict=True)]
    return runs, studies, done[:len(studies)]


def _judgement_stage(model: Model, reference: Matrices, config: RunConfig, names,
                     runs: list[EngineRun], omegas: Mapping[str, float], workers: Workers,
                     progress: Progress) -> list[ScenarioResult]:
    """Each scenario's engine runs against its exact reference, a unit per scenario."""
    per = len(config.engines)
    judges = [JudgeTask(model, reference, name, config.seed, tuple(runs[k * per:(k + 1) * per]),
                        omegas) for k, name in enumerate(names)]
    return [_lost(task, result) if isinstance(result, Lost) else result
            for task, result in zip(judges, workers.map(judges, progress), strict=True)]


def _sensitivity_stage(model: Model, engines: tuple[str, ...], scenarios: tuple[str, ...],
                       failures: list, workers: Workers, progress: Progress
                       ) -> SensitivityReport | None:
    """The detection study: its references here, once; its units (each engine's control,
    each engine carrying each fault) in the pool. A unit that failed or whose worker died is
    a failure of its own; the report keeps the others."""
    def study():
        plan = nightly_plan(model, engines=engines, scenarios=scenarios)
        units = [SensitivityTask(unit) for unit in plan.units]
        results = []
        for task, result in zip(units, workers.map(units, progress), strict=True):
            if isinstance(result, Lost):
                result = Failure(task.trial.study.engine.name, task.label, result.message)
            if isinstance(result, Failure):
                failures.append(result)
                result = None
            results.append(result)
        return plan, results

    start = time.perf_counter()
    done = guard("sensitivity", "sensitivity", failures, study)
    return None if done is None else done[0].report(done[1], time.perf_counter() - start)


def _frequency_stage(model: Model, config: RunConfig, failures: list, workers: Workers,
                     progress: Progress) -> tuple:
    """Each engine over the multisine road (``harness.check.frequency``), a unit per engine;
    one that raised or whose worker died is that engine's failure."""
    tasks = [FrequencyTask(model, engine, ROAD_SPEED) for engine in config.engines]
    out = []
    for task, result in zip(tasks, workers.map(tasks, progress), strict=True):
        if isinstance(result, Lost):
            result = Failure(task.engine.value, "frequency", result.message)
        if isinstance(result, Failure):
            failures.append(result)
        else:
            out.append(result)
    return tuple(out)


def _run_of(task: ResponseTask, result) -> EngineRun:
    """An engine run whose worker died: a failure of that engine on that scenario only."""
    if isinstance(result, Lost):
        return EngineRun(task.engine.value, None, (Failure(
            task.engine.value, f"response {task.scenario}", result.message),), 0.0)
    return result


def _lost(task: JudgeTask, lost: Lost) -> ScenarioResult:
    """A scenario whose judgement's worker died: a failure of that scenario."""
    failures = tuple(f for r in task.runs for f in r.failures)
    return ScenarioResult(task.scenario, {"name": task.scenario}, {}, (), (), (
        *failures, Failure("pipeline", f"scenario {task.scenario}", lost.message)), 0.0)


def run(config: RunConfig, *, run_id: str | None = None,
        progress: Progress = lambda _msg: None, workers: Workers | None = None) -> RunResult:
    """The whole cross-check. Bad input raises ``BadInput`` before anything is computed.

    ``workers`` are the job's processes (default: ``config.jobs`` of them for this run).
    """
    model = config.model()
    scenarios = config.scenarios or scenario_names()
    for name in scenarios:
        if name not in scenario_names():
            raise BadInput(f"--scenarios {name}: unknown scenario "
                           f"(known: {' '.join(scenario_names())})")
    if workers is None:
        with Workers(config.jobs) as own:
            return run(config, run_id=run_id, progress=progress, workers=own)
    run_id = run_id or new_run_id()
    timings: dict[str, float] = {}
    failures: list[Failure] = []

    def stage(name: str, action: Callable):
        progress(name)
        start = time.perf_counter()
        value = action()
        timings[name] = time.perf_counter() - start
        return value

    reference, mats, checks = stage("matrices", lambda: _matrices_stage(model, config, failures))
    findings = stage("audit", audit)
    modal = stage("modes", lambda: _modes_stage(mats, failures))
    modal_checks = [compare_modes(modal[e.value], modal[reference.source])
                    for e in config.engines if e.value in modal]
    omegas = _omega_max(modal)
    # a vehicle whose steps cannot be derived keeps its matrices and modes: each engine run
    # then fails alone (simulate derives them again), never the whole job
    steps = stage("steps", lambda: guard("linear", "steps", failures, lambda: steps_of(model)))
    study_failures: list[Failure] = []
    notes: list[str] = []
    runs, study_tasks, study_results = stage("simulations", lambda: _simulations_stage(
        model, config, scenarios, steps, study_failures, notes, workers, progress))
    results = stage("judgement", lambda: _judgement_stage(
        model, reference, config, scenarios, runs, omegas, workers, progress))
    for r in results:
        failures.extend(r.failures)
    studies, conv_checks, work = _studied(study_tasks, study_results, study_failures)
    failures.extend(study_failures)
    engines = [e.value for e in config.engines if e.value in mats]
    frequency = stage("frequency", lambda: _frequency_stage(
        model, config, failures, workers, progress)) if config.frequency else ()
    detection = stage("sensitivity", lambda: _sensitivity_stage(
        model, tuple(engines), tuple(scenarios), failures, workers, progress)) \
        if config.sensitivity and engines else None
    votes = (matrix_vote(reference, mats, checks, engines),
             *(r.vote for r in results if r.vote is not None))
    return RunResult(run_id, config, model, provenance(run_id, model, config), reference, mats,
                     tuple(checks), modal, tuple(modal_checks), tuple(findings), tuple(results),
                     tuple(studies), tuple(conv_checks), tuple(failures), timings, votes,
                     detection, steps, frequency, work, tuple(notes))
