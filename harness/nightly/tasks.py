"""The nightly cross-check's units of work and what they return.

Each unit is a frozen, picklable task (``harness.nightly.workers.Task``) that one worker
process (or the job's own, with one job) runs: one engine over one scenario
(``ResponseTask``), the judgement of one scenario's responses against the exact reference
(``JudgeTask``), one convergence study of one engine and integrator (``StudyTask``), one unit
of the detection study (``SensitivityTask``: one engine carrying one fault, or one engine's
control, with the references prepared once in the job's process). Tasks carry the model and
the names they need, never a closure; the road of a scenario is rebuilt
from its name and seed where the task runs (a cheap closure over the road's parameters).
An engine that raises, is missing or returns non-finite numbers is a ``Failure`` the task
returns; nothing a unit does stops the others.
"""

from __future__ import annotations

import dataclasses
import math
import time
from collections.abc import Callable, Mapping

from harness import sources
from harness.analysis.response import Response
from harness.check.compare import ResponseComparison
from harness.check.convergence import DEFAULT_LADDER, ConvergenceStudy, study
from harness.check.judgement import judge_responses
from harness.check.substeps import Steps, simulate
from harness.check.tolerances import CONVERGENCE_LADDERS
from harness.check.trials import ControlTrial, FaultTrial
from harness.check.vote import Vote, response_vote
from harness.equations.matrices import Matrices
from harness.inputs.scenarios import CONVERGENCE_SCENARIO, Scenario, get_scenario
from harness.model.description import Model
from harness.nonlinear.kinks import kink_times
from harness.sources import Source

__all__ = ["EngineRun", "Failure", "JudgeTask", "ResponseTask", "ScenarioResult",
           "SensitivityTask", "StudyTask", "guard", "ladder", "scenario_of"]


@dataclasses.dataclass(frozen=True)
class Failure:
    """An engine (or a stage) that could not deliver one unit."""

    source: str
    stage: str
    message: str

    def to_json(self) -> dict:
        return dataclasses.asdict(self)


@dataclasses.dataclass(frozen=True)
class ScenarioResult:
    """Everything computed for one scenario.

    ``seconds`` is the compute time of its units (every engine's run and the judgement) [s],
    whichever processes ran them.
    """

    name: str
    definition: dict
    responses: Mapping[str, Response]
    comparisons: tuple[ResponseComparison, ...]
    cross: tuple[ResponseComparison, ...]
    failures: tuple[Failure, ...]
    seconds: float
    vote: Vote | None = None


def guard(source: str, stage: str, failures: list, action: Callable):
    """Run ``action``; an exception becomes a ``Failure`` of ``source`` (and None)."""
    try:
        return action()
    except KeyboardInterrupt:
        raise
    except Exception as exc:  # noqa: BLE001 - any engine error is that engine's failure
        failures.append(Failure(source, stage, f"{type(exc).__name__}: {exc}".splitlines()[0]))
        return None


def ladder(engine: Source) -> tuple[float, ...]:
    """The steps of ``engine``'s convergence study [s]."""
    return CONVERGENCE_LADDERS.get(engine.value, DEFAULT_LADDER)


def scenario_of(name: str, seed: int | None) -> Scenario:
    """The registered scenario ``name``, its random road reseeded when ``seed`` is given."""
    scenario = get_scenario(name)
    if seed is not None and scenario.seed is not None:
        scenario = scenario.with_seed(seed)
    return scenario


@dataclasses.dataclass(frozen=True)
class EngineRun:
    """One engine's response to one scenario, or the failure that stopped it.

    Parameters
    ----------
    engine : str
    response : Response or None
    failures : tuple of Failure
    seconds : float
        Compute time [s].
    """

    engine: str
    response: Response | None
    failures: tuple[Failure, ...]
    seconds: float


@dataclasses.dataclass(frozen=True)
class ResponseTask:
    """One engine over one scenario's road (``seed``: ``--seed``, or None), at the engine's
    step of ``steps`` (None: derived here, ``harness.check.substeps.steps_of``)."""

    model: Model
    scenario: str
    seed: int | None
    engine: Source
    steps: Steps | None

    @property
    def label(self) -> str:
        return f"scenario {self.scenario} {self.engine.value}"

    def run(self) -> EngineRun:
        start = time.perf_counter()
        scenario = scenario_of(self.scenario, self.seed)
        excitation = scenario.excitation(self.model)
        failures: list[Failure] = []
        response = guard(self.engine.value, f"response {self.scenario}", failures,
                         lambda: simulate(sources.engine_of(self.engine), self.model,
                                          excitation, t_end=scenario.duration,
                                          dt=scenario.dt, steps=self.steps))
        return EngineRun(self.engine.value, response, tuple(failures),
                         time.perf_counter() - start)


@dataclasses.dataclass(frozen=True)
class JudgeTask:
    """One scenario's engine runs against the exact response of the assembler's matrices.

    ``omega_max`` holds each engine's highest natural frequency from its own matrices [rad/s].
    """

    model: Model
    reference: Matrices
    scenario: str
    seed: int | None
    runs: tuple[EngineRun, ...]
    omega_max: Mapping[str, float]

    @property
    def label(self) -> str:
        return f"judgement {self.scenario}"

    def run(self) -> ScenarioResult:
        start = time.perf_counter()
        scenario = scenario_of(self.scenario, self.seed)
        engines = {r.engine: r.response for r in self.runs if r.response is not None}
        judged = judge_responses(self.scenario, self.model, self.reference,
                                 scenario.excitation(self.model),
                                 smoothness=scenario.smoothness, t_end=scenario.duration,
                                 dt=scenario.dt, responses=engines, omega_max=self.omega_max,
                                 kinks=kink_times(scenario, self.model))
        definition = {**scenario.to_json(), "reference": judged.reference.to_json(),
                      "input_scale": judged.scale.to_json()}
        seconds = time.perf_counter() - start + math.fsum(r.seconds for r in self.runs)
        return ScenarioResult(self.scenario, definition,
                              {"linear": judged.reference.response, **engines},
                              judged.comparisons, judged.cross,
                              tuple(f for r in self.runs for f in r.failures), seconds,
                              response_vote(self.scenario, judged.comparisons, judged.cross))


@dataclasses.dataclass(frozen=True)
class StudyTask:
    """The convergence study of one engine and integrator on the convergence scenario, or on
    ``scenario`` over ``steps`` [s] (the bump's work-precision ladder; default the engine's
    convergence ladder).

    ``reference`` is the exact response on the ladder's finest step, computed once for every
    study of that step (``harness.check.convergence.ladder_reference``, or
    ``work_precision_reference`` on the bump).
    """

    model: Model
    engine: Source
    integrator: str
    reference: Response
    scenario: str = CONVERGENCE_SCENARIO
    steps: tuple[float, ...] = ()

    @property
    def label(self) -> str:
        where = "" if self.scenario == CONVERGENCE_SCENARIO else f" {self.scenario}"
        return f"convergence{where} {self.engine.value} {self.integrator}"

    def run(self) -> ConvergenceStudy | Failure:
        failures: list[Failure] = []
        scenario = get_scenario(self.scenario)
        result = guard(self.engine.value, self.label.replace(f" {self.engine.value}", ""),
                       failures, lambda: study(
                           self.model, scenario.excitation(self.model), scenario=scenario.name,
                           source=self.engine, integrator=self.integrator,
                           t_end=scenario.duration, ladder=self.steps or ladder(self.engine),
                           reference=self.reference))
        return result if result is not None else failures[0]


@dataclasses.dataclass(frozen=True)
class FrequencyTask:
    """One engine's frequency response on the multisine road at ``speed`` [m/s]
    (``harness.check.frequency``)."""

    model: Model
    engine: Source
    speed: float

    @property
    def label(self) -> str:
        return f"frequency {self.engine.value}"

    def run(self):
        from harness.check.frequency import check_frequency, multisine

        failures: list[Failure] = []
        result = guard(self.engine.value, "frequency", failures, lambda: check_frequency(
            sources.engine_of(self.engine), self.model, multisine(self.model, speed=self.speed),
            label=f"road at {self.speed:g} m/s"))
        return result if result is not None else failures[0]


@dataclasses.dataclass(frozen=True)
class SensitivityTask:
    """One unit of the detection study (``harness.check.sensitivity.Plan.units``): its
    result, or the ``Failure`` of its engine if it raised outside the checks (a check's own
    error is that check's ERROR, a detection)."""

    trial: ControlTrial | FaultTrial

    @property
    def label(self) -> str:
        return self.trial.label

    def run(self):
        failures: list[Failure] = []
        result = guard(self.trial.study.engine.name, self.label, failures, self.trial.run)
        return result if result is not None else failures[0]
