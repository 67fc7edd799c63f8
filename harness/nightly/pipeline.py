"""The nightly cross-check: every source, every scenario, the convergence study, one result.

``run(config)`` computes; it never writes. The report and the recorder are sinks that take the
frozen ``RunResult`` (``harness.nightly.report``, ``harness.nightly.record``); the job
(``harness.nightly.job``) owns folders and exit codes. An engine that raises, is missing or
returns non-finite numbers becomes a ``Failure`` of that engine; the rest goes on.
"""

from __future__ import annotations

import concurrent.futures
import dataclasses
import math
import os
import signal
import time
from collections.abc import Callable, Mapping
from concurrent.futures.process import BrokenProcessPool

from harness.analysis.linear import ModalTable, modes
from harness.analysis.response import Response
from harness.check.compare import (
    MatrixComparison,
    ModalComparison,
    ResponseComparison,
    Verdict,
    compare_matrices,
    compare_modes,
)
from harness.check.convergence import (
    DEFAULT_LADDER,
    ConvergenceCheck,
    ConvergenceStudy,
    check_order,
    study,
)
from harness.check.judgement import judge_responses
from harness.check.sensitivity import SensitivityReport
from harness.check.sensitivity import nightly as nightly_sensitivity
from harness.check.substeps import simulate
from harness.check.tolerances import CONVERGENCE_LADDERS, EXACT_TOLERANCE, EXPECTED_ORDERS
from harness.check.vote import Vote, matrix_vote, response_vote
from harness.equations.deformation import assemble
from harness.equations.matrices import Matrices
from harness.equations.paper import Finding, audit
from harness.errors import BadInput
from harness.inputs.scenarios import CONVERGENCE_SCENARIO, get_scenario, scenario_names
from harness.model.description import Model
from harness.model.toml import load_model
from harness.model.zoo import DEFAULT_VEHICLE, load_vehicle
from harness.nightly.provenance import new_run_id, provenance
from harness.sources import ENGINES, Source, engine_of, matrices_of

__all__ = ["Failure", "RunConfig", "RunResult", "ScenarioResult", "new_run_id", "run"]


@dataclasses.dataclass(frozen=True)
class RunConfig:
    """What one run checks.

    Parameters
    ----------
    engines : tuple of Source
        The engines to cross-check (default: all).
    scenarios : tuple of str
        Scenario names (default: all registered).
    vehicle : str
        A shipped vehicle, unless ``model_file`` is given.
    model_file : str or None
        A TOML parameter file.
    overrides : mapping of str to float
        ``--set`` values [SI].
    seed : int or None
        Seed for random roads (None: each scenario's own).
    jobs : int
        Processes for the scenarios (1: in this process).
    convergence : bool
        Whether to run the convergence study.
    sensitivity : bool
        Whether to run the detection study (``harness.check.sensitivity.nightly``).
    """

    engines: tuple[Source, ...] = ENGINES
    scenarios: tuple[str, ...] = ()
    vehicle: str = DEFAULT_VEHICLE
    model_file: str | None = None
    overrides: Mapping[str, float] = dataclasses.field(default_factory=dict)
    seed: int | None = None
    jobs: int = 1
    convergence: bool = True
    sensitivity: bool = True

    def model(self) -> Model:
        if self.model_file:
            return load_model(self.model_file, self.overrides)
        return load_vehicle(self.vehicle, self.overrides)

    def to_json(self) -> dict:
        out = dataclasses.asdict(self)
        out["engines"] = [e.value for e in self.engines]
        out["overrides"] = dict(self.overrides)
        return out


@dataclasses.dataclass(frozen=True)
class Failure:
    """An engine that could not deliver one stage."""

    source: str
    stage: str
    message: str

    def to_json(self) -> dict:
        return dataclasses.asdict(self)


@dataclasses.dataclass(frozen=True)
class ScenarioResult:
    """Everything computed for one scenario."""

    name: str
    definition: dict
    responses: Mapping[str, Response]
    comparisons: tuple[ResponseComparison, ...]
    cross: tuple[ResponseComparison, ...]
    failures: tuple[Failure, ...]
    seconds: float
    vote: Vote | None = None


@dataclasses.dataclass(frozen=True)
class RunResult:
    """The result of one nightly run. ``passed`` is the exit status's basis."""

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

    @property
    def passed(self) -> bool:
        checks = [*self.matrix_checks, *self.modal_checks, *self.convergence_checks]
        for s in self.scenarios:
            checks += list(s.comparisons)
        detection = self.sensitivity is None or self.sensitivity.targets.met
        return not self.failures and detection and all(c.verdict is Verdict.PASS
                                                       for c in checks)


Progress = Callable[[str], None]


def _guard(source: str, stage: str, failures: list, action: Callable):
    """Run ``action``; an exception becomes a ``Failure`` of ``source`` (and None)."""
    try:
        return action()
    except KeyboardInterrupt:
        raise
    except Exception as exc:  # noqa: BLE001 - any engine error is that engine's failure
        failures.append(Failure(source, stage, f"{type(exc).__name__}: {exc}".splitlines()[0]))
        return None


def _scenario_task(config: RunConfig, name: str, omega_max: Mapping[str, float]
                   ) -> ScenarioResult:
    """One scenario on every engine (module-level: runs in worker processes too).

    ``omega_max`` holds each engine's highest natural frequency from its own matrices [rad/s].
    """
    start = time.perf_counter()
    model = config.model()
    scenario = get_scenario(name)
    if config.seed is not None and scenario.seed is not None:
        scenario = scenario.with_seed(config.seed)
    excitation = scenario.excitation(model)
    engines: dict[str, Response] = {}
    failures: list[Failure] = []
    for engine in config.engines:
        response = _guard(engine.value, f"response {name}", failures, lambda e=engine: simulate(
            engine_of(e), model, excitation, t_end=scenario.duration, dt=scenario.dt))
        if response is not None:
            engines[engine.value] = response
    judged = judge_responses(name, model, assemble(model), excitation,
                             smoothness=scenario.smoothness, t_end=scenario.duration,
                             dt=scenario.dt, responses=engines, omega_max=omega_max)
    definition = {**scenario.to_json(), "reference": judged.reference.to_json(),
                  "input_scale": judged.scale.to_json()}
    return ScenarioResult(name, definition, {"linear": judged.reference.response, **engines},
                          judged.comparisons, judged.cross, tuple(failures),
                          time.perf_counter() - start,
                          response_vote(name, judged.comparisons, judged.cross))


def _omega_max(modal: Mapping[str, ModalTable]) -> dict[str, float]:
    """Each source's highest undamped natural frequency [rad/s], from its own modal table."""
    return {name: 2 * math.pi * max(m.frequency_hz for m in table.modes)
            for name, table in modal.items() if table.modes}


def _matrices_stage(model: Model, config: RunConfig, failures: list):
    reference = assemble(model)
    mats = {"deformation": reference}
    checks = []
    for method in (Source.NEWTON, Source.LAGRANGE):
        mats[method.value] = matrices_of(method, model)
        checks.append(compare_matrices(mats[method.value], reference, EXACT_TOLERANCE))
    for engine in config.engines:
        mat = _guard(engine.value, "matrices", failures, lambda e=engine: matrices_of(e, model))
        if mat is not None:
            mats[engine.value] = mat
            checks.append(compare_matrices(mat, reference))
    return reference, mats, checks


def _modes_stage(mats: Mapping[str, Matrices], failures: list) -> dict[str, ModalTable]:
    """The modal table of every source whose matrices allow one."""
    tables = {}
    for name, mat in mats.items():
        table = _guard(name, "modes", failures, lambda m=mat: modes(m))
        if table is not None:
            tables[name] = table
    return tables


def _convergence_stage(model: Model, config: RunConfig, failures: list, progress: Progress):
    scenario = get_scenario(CONVERGENCE_SCENARIO)
    excitation = scenario.excitation(model)
    studies, checks = [], []
    for engine in config.engines:
        module = _guard(engine.value, "convergence", failures, lambda e=engine: engine_of(e))
        if module is None:
            continue
        for (source, name), expected in EXPECTED_ORDERS.items():
            if source != engine.value:
                continue
            progress(f"convergence {engine.value} {name}")
            result = _guard(engine.value, f"convergence {name}", failures,
                            lambda e=engine, n=name: study(
                                model, excitation, scenario=scenario.name, source=e,
                                integrator=n, t_end=scenario.duration,
                                ladder=CONVERGENCE_LADDERS.get(e.value, DEFAULT_LADDER)))
            if result is None:
                continue
            studies.append(result)
            checks.append(check_order(result, expected))
    return studies, checks


def run(config: RunConfig, *, run_id: str | None = None,
        progress: Progress = lambda _msg: None) -> RunResult:
    """The whole cross-check. Bad input raises ``BadInput`` before anything is computed."""
    model = config.model()
    scenarios = config.scenarios or scenario_names()
    for name in scenarios:
        if name not in scenario_names():
            raise BadInput(f"--scenarios {name}: unknown scenario "
                           f"(known: {' '.join(scenario_names())})")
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
    modal_checks = [compare_modes(modal[e.value], modal["deformation"]) for e in config.engines
                    if e.value in modal]
    omegas = _omega_max(modal)
    results = stage("scenarios", lambda: _run_scenarios(config, scenarios, omegas, progress))
    for r in results:
        failures.extend(r.failures)
    studies, conv_checks = ((), ())
    if config.convergence:
        studies, conv_checks = stage("convergence", lambda: _convergence_stage(
            model, config, failures, progress))
    engines = [e.value for e in config.engines if e.value in mats]
    detection = stage("sensitivity", lambda: _guard("sensitivity", "sensitivity", failures,
                      lambda: nightly_sensitivity(model, engines=tuple(engines),
                                                  scenarios=tuple(scenarios), progress=progress))
                      ) if config.sensitivity and engines else None
    votes = (matrix_vote(reference, mats, checks, engines),
             *(r.vote for r in results if r.vote is not None))
    return RunResult(run_id, config, model, provenance(run_id, model, config), reference, mats,
                     tuple(checks), modal, tuple(modal_checks), tuple(findings), tuple(results),
                     tuple(studies), tuple(conv_checks), tuple(failures), timings, votes,
                     detection)


def _ignore_interrupts() -> None:
    """Worker initializer: Ctrl-C reaches the whole process group, but only the job handles it
    (and terminates the workers); SIGTERM, the job's handler inherited by the fork, kills."""
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    signal.signal(signal.SIGTERM, signal.SIG_DFL)


def _lost(name: str, exc: BaseException) -> ScenarioResult:
    """A scenario whose worker died: a failure of that scenario, the others are kept."""
    message = f"{type(exc).__name__}: {exc}".splitlines()[0]
    return ScenarioResult(name, {"name": name}, {}, (), (),
                          (Failure("pipeline", f"scenario {name}", message),), 0.0)


def _run_scenarios(config: RunConfig, names, omegas: Mapping[str, float],
                   progress: Progress) -> list[ScenarioResult]:
    if config.jobs <= 1:
        out = []
        for name in names:
            progress(f"scenario {name}")
            out.append(_scenario_task(config, name, omegas))
        return out
    workers = min(config.jobs, len(names), os.cpu_count() or 1)
    pool = concurrent.futures.ProcessPoolExecutor(max_workers=workers,
                                                  initializer=_ignore_interrupts)
    try:
        futures = [pool.submit(_scenario_task, config, name, omegas) for name in names]
        out = []
        for name, future in zip(names, futures, strict=True):
            try:
                out.append(future.result())
            except BrokenProcessPool as exc:
                out.append(_lost(name, exc))
            progress(f"scenario {name} done")
        pool.shutdown()
        return out
    except BaseException:
        # interrupted: stop now, not when the workers finish (Python 3.11 has no public
        # terminate for the executor's processes)
        for process in list(getattr(pool, "_processes", {}).values()):
            process.terminate()
        pool.shutdown(wait=False, cancel_futures=True)
        raise
