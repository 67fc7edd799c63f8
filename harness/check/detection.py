"""The checks of the nightly job, run on one (possibly faulty) engine, and their thresholds.

``prepare`` computes the true vehicle's reference once per engine (matrices, modes, exact
responses); ``evaluate`` runs one check on an engine against it: the matrices, the modes, one
scenario's response, the convergence order of the engine's default integrator, with the
tolerances of ``harness.check.compare``, and (where the engine declares a scheme the harness
knows) the integrator's identity at a large step (``harness.check.dissipation``), and, where
the study asks for it, the frequency response on the multisine road at ``ROAD_SPEED``
(``harness.check.frequency``: every line's amplitude error within its bound). ``bisect``
finds, on a log scale, the size at which a check starts to detect a fault (assuming detection
is monotone in the size, which holds for every error that grows with the fault); ``control``
runs the unmutated engine on another seed.
"""

from __future__ import annotations

import dataclasses
import enum
import math
import time
from collections.abc import Callable

from harness.analysis.linear import modes
from harness.check import tolerances
from harness.check.compare import Verdict, compare_matrices, compare_modes, compare_responses
from harness.check.convergence import check_order, study
from harness.check.dissipation import check_scheme, declared_scheme
from harness.check.faults import SIZE_RANGE, SMALLEST_SIZE, Fault, FaultyEngine
from harness.check.judgement import scenario_reference
from harness.check.memo import memoised
from harness.check.substeps import Steps, simulate, steps_of
from harness.inputs.excitation import Excitation
from harness.inputs.scenarios import CONVERGENCE_SCENARIO, Scenario, get_scenario
from harness.model.description import Model
from harness.sources import reference_matrices

__all__ = ["BISECTION_STEPS", "CheckKind", "CheckResult", "Road", "Study", "Threshold", "bisect",
           "control", "evaluate", "memoised", "prepare", "threshold"]

#: Halvings of log(size) after the bracket: 8 decades / 2^4 leaves a bracket of a factor 3.2.
BISECTION_STEPS = 4
#: Duration of the convergence check [s]: the C2 cleat passes both wheels by 0.6 s; 1.5 s keeps
#: the ringing that the order is read from and halves the cost of the 3 s scenario.
CONVERGENCE_T_END = 1.5
#: The middle of the nightly ladder (``convergence.DEFAULT_LADDER``): its local orders are the
#: settled ones (RK4 4.0 and 3.9; the coarsest halving shows 5.1, the finest reaches the
#: reference's floor), and the reference at 5e-4 costs a quarter of the one at 2.5e-4.
CONVERGENCE_LADDER = (2e-3, 1e-3, 5e-4)


class CheckKind(enum.Enum):
    """The kinds of check the nightly job runs."""

    MATRICES = "matrices"
    MODES = "modes"
    RESPONSE = "response"
    ORDER = "order"
    SCHEME = "scheme"
    FREQUENCY = "frequency"


@dataclasses.dataclass(frozen=True)
class CheckResult:
    """One check of one (possibly faulty) engine.

    Parameters
    ----------
    check : str
        ``"matrices"``, ``"modes"``, ``"response bump-10"``, ``"order rk4"``.
    kind : CheckKind
    verdict : Verdict
    value : float
        What was measured: the worst relative matrix error, the worst relative frequency
        error, the worst peak-normalised response error, the observed order, or the worst
        peak-normalised difference from the declared scheme [-].
    bound : str
        What it was held against, in words (the tolerance's name and value).
    """

    check: str
    kind: CheckKind
    verdict: Verdict
    value: float
    bound: str

    @property
    def detected(self) -> bool:
        return self.verdict is not Verdict.PASS

    def to_json(self) -> dict:
        return {"check": self.check, "kind": self.kind.value, "verdict": self.verdict.value,
                "value": self.value, "bound": self.bound}


@dataclasses.dataclass(frozen=True)
class Study:
    """Everything the checks of one engine compare against: the true vehicle's reference.

    Built by ``prepare``; ``checks`` lists the check names in report order. ``serves`` are the
    engines whose bounds its exact references are accurate enough for (``engine`` and any
    others it was prepared for: one study can be shared by ``for_engine``).
    """

    engine: object
    model: Model
    reference: object
    reference_modes: object
    omega_max: float
    scenarios: tuple[Scenario, ...]
    excitations: tuple
    responses: tuple
    convergence: Scenario
    convergence_excitation: Excitation
    steps: Steps
    serves: tuple = ()
    frequency: bool = False

    def bounds(self, dt: float) -> list[tuple[str, str, float, float]]:
        """(source, integrator, step, omega_max) of every engine the references serve, on a
        scenario's grid ``dt`` [s]."""
        return _bounds(self.serves or (self.engine,), self.steps, self.omega_max, dt)

    def for_engine(self, engine) -> Study:
        """The same references for another engine they serve."""
        if engine not in self.serves:
            raise ValueError(f"the study's references do not serve {engine.name}")
        return dataclasses.replace(self, engine=engine)

    @property
    def checks(self) -> tuple[str, ...]:
        integrator = self.engine.default_integrator.value
        scheme = ((f"scheme {integrator}",) if declared_scheme(self.engine.name, integrator)
                  else ())
        return ("matrices", "modes", *(f"response {s.name}" for s in self.scenarios),
                f"order {integrator}", *scheme, *(("frequency",) if self.frequency else ()))


def _bounds(engines, steps: Steps, omega_max: float, dt: float) -> list[tuple]:
    return [(e.name, e.default_integrator.value, steps.step(e.name, e.default_integrator, dt),
             omega_max) for e in engines]


def prepare(engine, model: Model, scenarios: tuple[Scenario, ...], *, serves=(),
            frequency: bool = False) -> Study:
    """The true reference for ``engine``'s checks: matrices, modes, each engine's step
    (``harness.check.substeps``), exact responses (accurate for the bounds of ``engine`` and of
    the other engines ``serves`` too); with ``frequency``, the frequency check too (its exact
    transfer is computed per check, in microseconds)."""
    steps = steps_of(model)
    # the engines' true matrices: the exact linearisation wherever the deformation method's
    # are not exact (points off the pitch axes, given free lengths: ``sources.paper_exact``)
    reference = reference_matrices(model)
    table = modes(reference)
    omega_max = 2 * math.pi * max(mode.frequency_hz for mode in table.modes)
    roads = tuple(s.excitation(model) for s in scenarios)
    engines = (engine, *(e for e in serves if e is not engine))

    # the references evaluate the road on their own fine grids, used once: not memoised
    responses = tuple(scenario_reference(
        model, reference, e, smoothness=s.smoothness, t_end=s.duration, dt=s.dt,
        bounds=_bounds(engines, steps, omega_max, s.dt)) for s, e in zip(scenarios, roads,
                                                                         strict=True))
    excitations = tuple(memoised(e, s, model) for s, e in zip(scenarios, roads,
                                                              strict=True))
    convergence = get_scenario(CONVERGENCE_SCENARIO)
    return Study(engine, model, reference, table, omega_max, tuple(scenarios), excitations,
                 responses, convergence,
                 memoised(convergence.excitation(model), convergence, model), steps, engines,
                 frequency)


def _matrices(study_: Study, engine) -> CheckResult:
    result = compare_matrices(engine.matrices(study_.model), study_.reference)
    tol = result.tolerance
    return CheckResult("matrices", CheckKind.MATRICES, result.verdict, result.worst,
                       f"{tol.name} = {tol.value:g}")


def _modes(study_: Study, engine) -> CheckResult:
    result = compare_modes(modes(engine.matrices(study_.model)), study_.reference_modes)
    return CheckResult("modes", CheckKind.MODES, result.verdict, max(result.frequency_errors),
                       ", ".join(f"{t.name} = {t.value:g}"
                                 for t in tolerances.MODAL_TOLERANCES.values()))


def _response(study_: Study, engine, k: int) -> CheckResult:
    scenario, reference = study_.scenarios[k], study_.responses[k]
    response = simulate(engine, study_.model, study_.excitations[k], t_end=scenario.duration,
                        dt=scenario.dt, steps=study_.steps)
    tol = reference.tolerance(response, study_.omega_max)
    result = compare_responses(scenario.name, response, reference.response, tol)
    return CheckResult(f"response {scenario.name}", CheckKind.RESPONSE, result.verdict,
                       result.worst, f"{tol.name} = {tol.value:.3g}")


def _order(study_: Study, engine) -> CheckResult:
    integrator = engine.default_integrator.value
    expected = tolerances.EXPECTED_ORDERS.get((engine.name, integrator))
    scenario = study_.convergence
    result = study(study_.model, study_.convergence_excitation, scenario=scenario.name,
                   source=engine, integrator=integrator, t_end=CONVERGENCE_T_END,
                   ladder=CONVERGENCE_LADDER)
    if expected is None:
        return CheckResult(f"order {integrator}", CheckKind.ORDER, Verdict.ERROR, result.order,
                           "no expected order for this integrator")
    verdict = check_order(result, expected).verdict
    return CheckResult(f"order {integrator}", CheckKind.ORDER, verdict, result.order,
                       f"order in [{expected.low:g}, {expected.high:g}]")


def _scheme(study_: Study, engine) -> CheckResult:
    result = check_scheme(engine, study_.model, study_.reference, omega_max=study_.omega_max)
    tol = result.tolerance
    return CheckResult(f"scheme {result.integrator}", CheckKind.SCHEME, result.verdict,
                       result.difference, f"{tol.name} = {tol.value:.3g}")


def _frequency(study_: Study, engine) -> CheckResult:
    from harness.check.frequency import ROAD_SPEED, check_frequency, multisine

    drive = multisine(study_.model, speed=ROAD_SPEED)
    result = check_frequency(engine, study_.model, drive, label=f"road at {ROAD_SPEED:g} m/s")
    return CheckResult("frequency", CheckKind.FREQUENCY, result.verdict,
                       float(result.ratio.max()), "every line's amplitude error within its "
                       "bound (ratio <= 1)")


def evaluate(study_: Study, engine, check: str) -> CheckResult:
    """Run one check (by name, from ``study_.checks``) on ``engine``.

    An exception of the engine is the check's ERROR (a detection: the fault did not pass).
    """
    kind = CheckKind(check.split()[0])
    try:
        match kind:
            case CheckKind.MATRICES:
                return _matrices(study_, engine)
            case CheckKind.MODES:
                return _modes(study_, engine)
            case CheckKind.RESPONSE:
                names = [s.name for s in study_.scenarios]
                return _response(study_, engine, names.index(check.split()[1]))
            case CheckKind.ORDER:
                return _order(study_, engine)
            case CheckKind.SCHEME:
                return _scheme(study_, engine)
            case CheckKind.FREQUENCY:
                return _frequency(study_, engine)
    except Exception as exc:  # noqa: BLE001 - a faulty engine's error is that check's ERROR
        return CheckResult(check, kind, Verdict.ERROR, float("nan"),
                           f"{type(exc).__name__}: {exc}".splitlines()[0])


@dataclasses.dataclass(frozen=True)
class Threshold:
    """Where a check starts to detect a fault, found by bisection.

    Parameters
    ----------
    detected : float or None
        The smallest size found detected [the fault's unit]; None: not detected up to ``high``.
    undetected : float or None
        The largest size found not detected; None: detected down to ``low``.
    low, high : float
        The sizes bisection was allowed to try.
    evaluations : int
        How many times the check was run.
    """

    detected: float | None
    undetected: float | None
    low: float
    high: float
    evaluations: int

    def to_json(self) -> dict:
        return dataclasses.asdict(self)

    def text(self) -> str:
        if self.detected is None:
            return f">{self.high:.0e}"
        if self.undetected is None:
            return f"<={self.low:.0e}"
        return f"{self.detected:.1e}"


def bisect(detected: Callable[[float], bool], *, low: float, high: float,
           steps: int = BISECTION_STEPS) -> Threshold:
    """Log-scale bisection of the size at which ``detected(size)`` turns true.

    Parameters
    ----------
    detected : callable
        ``detected(size) -> bool``, assumed monotone (false below a threshold, true above).
    low, high : float
        The bracket [the fault's unit], ``0 < low < high``.
    steps : int
        Halvings of ``log(high / low)`` after both ends were tried.
    """
    if not 0.0 < low < high:
        raise ValueError(f"bisect: need 0 < low < high, got {low!r}, {high!r}")
    if not detected(high):
        return Threshold(None, high, low, high, 1)
    if detected(low):
        return Threshold(low, None, low, high, 2)
    lo, hi, count = low, high, 2
    for _ in range(steps):
        mid = math.sqrt(lo * hi)
        count += 1
        if detected(mid):
            hi = mid
        else:
            lo = mid
    return Threshold(hi, lo, low, high, count)


def threshold(study_: Study, fault: Fault, check: str) -> Threshold:
    """The detection threshold of one check for one continuous fault on ``study_.engine``."""
    def detected(size: float) -> bool:
        faulty = FaultyEngine(study_.engine, fault.with_size(size))
        return evaluate(study_, faulty, check).detected

    return bisect(detected, low=SMALLEST_SIZE, high=SIZE_RANGE[fault.kind][0])


@dataclasses.dataclass(frozen=True)
class Road:
    """One random scenario on another seed, with the true vehicle's exact response to it."""

    scenario: Scenario
    excitation: Excitation
    reference: object

    @classmethod
    def of(cls, study_: Study, scenario: Scenario, seed: int) -> Road:
        scenario = scenario.with_seed(seed)
        excitation = scenario.excitation(study_.model)
        bounds = study_.bounds(scenario.dt)
        return cls(scenario, memoised(excitation, scenario, study_.model), scenario_reference(
            study_.model, study_.reference, excitation, smoothness=scenario.smoothness,
            t_end=scenario.duration, dt=scenario.dt, bounds=bounds))


def control(study_: Study, road: Road) -> CheckResult:
    """The unmutated engine's response check on ``road``."""
    one = dataclasses.replace(study_, scenarios=(road.scenario,), excitations=(road.excitation,),
                              responses=(road.reference,))
    result = evaluate(one, study_.engine, f"response {road.scenario.name}")
    return dataclasses.replace(result, check=f"{result.check} seed {road.scenario.seed}")


def timed(action: Callable[[], object]) -> tuple[object, float]:
    """``action()`` and its wall time [s]."""
    start = time.perf_counter()
    value = action()
    return value, time.perf_counter() - start

