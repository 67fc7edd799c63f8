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
import time
from collections.abc import Callable, Mapping

from harness.analysis.linear import ModalTable, exact_response, modes
from harness.analysis.response import Response
from harness.check.compare import (
    MatrixComparison,
    ModalComparison,
    ResponseComparison,
    Verdict,
    compare_matrices,
    compare_modes,
    compare_responses,
)
from harness.check.convergence import ConvergenceCheck, ConvergenceStudy, check_order, study
from harness.check.tolerances import (
    EXACT_TOLERANCE,
    EXPECTED_ORDERS,
    SCENARIO_REFERENCE_SUBSTEPS,
    response_tolerance,
)
from harness.equations.deformation import assemble
from harness.equations.matrices import Matrices
from harness.equations.paper import Finding, audit
from harness.errors import BadInput
from harness.inputs.scenarios import CONVERGENCE_SCENARIO, get_scenario, scenario_names
from harness.model.description import DEFAULT_VEHICLE, Model, load_model, load_vehicle
from harness.nightly.provenance import new_run_id, provenance
from harness.sources import ENGINES, Source, engine_of, matrices_of, respond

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
    """

    engines: tuple[Source, ...] = ENGINES
    scenarios: tuple[str, ...] = ()
    vehicle: str = DEFAULT_VEHICLE
    model_file: str | None = None
    overrides: Mapping[str, float] = dataclasses.field(default_factory=dict)
    seed: int | None = None
    jobs: int = 1
    convergence: bool = True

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

    @property
    def passed(self) -> bool:
        checks = [*self.matrix_checks, *self.modal_checks, *self.convergence_checks]
        for s in self.scenarios:
            checks += list(s.comparisons)
        return not self.failures and all(c.verdict is Verdict.PASS for c in checks)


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


def _scenario_task(config: RunConfig, name: str) -> ScenarioResult:
    """One scenario on every engine (module-level: runs in worker processes too)."""
    start = time.perf_counter()
    model = config.model()
    scenario = get_scenario(name)
    if config.seed is not None and scenario.seed is not None:
        scenario = scenario.with_seed(config.seed)
    excitation = scenario.excitation(model)
    matrices = assemble(model)
    omega_max = 2 * math.pi * max(mode.frequency_hz for mode in modes(matrices).modes)
    reference = exact_response(matrices, excitation, t_end=scenario.duration,
                               dt=scenario.dt, substeps=SCENARIO_REFERENCE_SUBSTEPS)
    responses: dict[str, Response] = {"linear": reference}
    comparisons, failures = [], []
    for engine in config.engines:
        response = _guard(engine.value, f"response {name}", failures, lambda e=engine: respond(
            e, model, excitation, t_end=scenario.duration, dt=scenario.dt))
        if response is None:
            continue
        responses[engine.value] = response
        tol = response_tolerance(engine.value, response.integrator, scenario.dt,
                                 scenario.smoothness, omega_max)
        comparisons.append(compare_responses(name, response, reference, tol))
    engines = [e for e in responses if e != "linear"]
    cross = tuple(compare_responses(name, responses[b], responses[a], None)
                  for i, a in enumerate(engines) for b in engines[i + 1:])
    return ScenarioResult(name, scenario.to_json(), responses, tuple(comparisons), cross,
                          tuple(failures), time.perf_counter() - start)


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
                                integrator=n, t_end=scenario.duration))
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
    results = stage("scenarios", lambda: _run_scenarios(config, scenarios, progress))
    for r in results:
        failures.extend(r.failures)
    studies, conv_checks = ((), ())
    if config.convergence:
        studies, conv_checks = stage("convergence", lambda: _convergence_stage(
            model, config, failures, progress))
    return RunResult(run_id, config, model, provenance(run_id, model, config), reference, mats,
                     tuple(checks), modal, tuple(modal_checks), tuple(findings), tuple(results),
                     tuple(studies), tuple(conv_checks), tuple(failures), timings)


def _run_scenarios(config: RunConfig, names, progress: Progress) -> list[ScenarioResult]:
    if config.jobs <= 1:
        out = []
        for name in names:
            progress(f"scenario {name}")
            out.append(_scenario_task(config, name))
        return out
    workers = min(config.jobs, len(names), os.cpu_count() or 1)
    with concurrent.futures.ProcessPoolExecutor(max_workers=workers) as pool:
        futures = [pool.submit(_scenario_task, config, name) for name in names]
        out = []
        for name, future in zip(names, futures, strict=True):
            out.append(future.result())
            progress(f"scenario {name} done")
        return out
