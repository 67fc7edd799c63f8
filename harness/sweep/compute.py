"""What a Dask worker runs: one case (a vehicle and its tasks) to one row per task.

Every stage that can fail (the vehicle's values, the reference, an engine's matrices or its
response) is guarded: an exception becomes the message of the rows it spoils, never a lost
result. Runs in worker processes, so everything here is importable and picklable.
"""

from __future__ import annotations

import dataclasses
import enum
import json
import math
import time
from collections.abc import Callable

import numpy as np

from harness.analysis.linear import ModalTable, modes
from harness.analysis.response import Response
from harness.check.compare import (
    Verdict,
    compare_matrices,
    compare_modes,
    compare_responses,
)
from harness.check.judgement import scenario_reference
from harness.equations.deformation import assemble
from harness.equations.matrices import Matrices
from harness.inputs.excitation import Excitation
from harness.inputs.scenarios import Scenario, get_scenario
from harness.model.description import Model
from harness.sources import Source, matrices_of, respond
from harness.sweep.plan import Case, Task

__all__ = ["DIVERGENCE_ERROR", "Outcome", "Row", "failed_rows", "run_case"]

#: A peak-normalised error above this means the response grew, not that it lagged: a stable
#: but inaccurate response of the right energy differs from the reference by at most about
#: twice its peak (opposite phase), so ten times is growth the reference does not have.
DIVERGENCE_ERROR = 10.0


class Outcome(enum.Enum):
    """What became of a task."""

    COMPUTED = "computed"
    DIVERGED = "diverged"  # non-finite, or an error above DIVERGENCE_ERROR
    FAILED = "failed"  # an exception, or the worker was lost too often


@dataclasses.dataclass(frozen=True)
class Row:
    """One task's result; NaN where a stage did not run. Errors are relative [-].

    Parameters
    ----------
    matrix_error : float
        Worst relative error of the engine's M, K, S, G, H against the assembler's.
    modal_frequency_error, modal_damping_error, modal_mac_defect : float
        Worst relative frequency error, absolute damping-ratio error and 1 - MAC.
    response_error, tolerance : float
        Worst peak-normalised response error against the exact linear response, its bound.
    omega_max, omega_max_dt : float
        Highest undamped natural frequency [rad/s] and its product with the step [-].
    min_damping_ratio : float
        Smallest modal damping ratio [-].
    road_amplitude : float
        Largest |u| of the road under any wheel [m].
    wall_seconds : float
        Time of this row's response and comparison, plus an equal share of the case's shared
        work (vehicle, modes, engine matrices, reference responses) [s].
    """

    task_id: str
    case_id: str
    vehicle: int
    overrides: str
    scenario: str
    engine: str
    integrator: str
    dt: float
    outcome: str
    verdict: str
    matrix_error: float = math.nan
    matrix_verdict: str = ""
    modal_frequency_error: float = math.nan
    modal_damping_error: float = math.nan
    modal_mac_defect: float = math.nan
    modal_verdict: str = ""
    response_error: float = math.nan
    tolerance: float = math.nan
    tolerance_name: str = ""
    omega_max: float = math.nan
    omega_max_dt: float = math.nan
    min_damping_ratio: float = math.nan
    road_amplitude: float = math.nan
    wall_seconds: float = 0.0
    message: str = ""

    def to_record(self) -> dict:
        return dataclasses.asdict(self)


def _message(exc: BaseException) -> str:
    text = f"{type(exc).__name__}: {exc}".strip().splitlines()
    return text[0] if text else type(exc).__name__


def _key(case: Case, task: Task) -> dict:
    return {"task_id": task.task_id, "case_id": case.case_id, "vehicle": case.vehicle,
            "overrides": json.dumps(dict(case.overrides), sort_keys=True),
            "scenario": task.scenario, "engine": task.engine, "integrator": task.integrator,
            "dt": task.dt}


def failed_rows(case: Case, message: str, tasks: tuple[Task, ...] | None = None,
                **known) -> list[Row]:
    """Rows recording that ``tasks`` (all of the case's by default) could not be computed."""
    return [Row(**_key(case, t), outcome=Outcome.FAILED.value, verdict=Verdict.ERROR.value,
                message=message, **known) for t in (case.tasks if tasks is None else tasks)]


def _guarded(action: Callable):
    """``(value, "")`` or ``(None, message)``; interrupts pass through."""
    try:
        return action(), ""
    except Exception as exc:  # noqa: BLE001 - any failure becomes the rows' message
        return None, _message(exc)


@dataclasses.dataclass(frozen=True)
class _Vehicle:
    """What every task of a case shares."""

    model: Model
    reference: Matrices
    table: ModalTable
    omega_max: float
    min_damping_ratio: float


def _vehicle(base: Model, case: Case) -> _Vehicle:
    model = base.with_values(case.overrides) if case.overrides else base
    reference = assemble(model)
    table = modes(reference)
    omega_max = 2 * math.pi * max(m.frequency_hz for m in table.modes)
    return _Vehicle(model, reference, table, omega_max,
                    float(min(m.damping_ratio for m in table.modes)))


def _engine_checks(vehicle: _Vehicle, engine: str) -> dict:
    found = matrices_of(Source(engine), vehicle.model)
    mats = compare_matrices(found, vehicle.reference)
    out = {"matrix_error": mats.worst, "matrix_verdict": mats.verdict.value}
    modal, _ = _guarded(lambda: compare_modes(modes(found), vehicle.table))
    if modal is not None:
        out.update(modal_frequency_error=max(modal.frequency_errors),
                   modal_damping_error=max(modal.damping_errors),
                   modal_mac_defect=1 - min(modal.mac), modal_verdict=modal.verdict.value)
    else:
        out.update(modal_verdict=Verdict.ERROR.value)
    return out


def _row(case: Case, task: Task, vehicle: _Vehicle, road: _Road, checks: dict,
         shared: dict) -> Row:
    start = time.perf_counter()
    scenario = road.scenario
    response, message = _guarded(lambda: respond(
        Source(task.engine), vehicle.model, road.excitation, t_end=scenario.duration,
        dt=task.dt, integrator=task.integrator))
    base = {**_key(case, task), **shared, **checks}
    if response is None:
        return Row(**base, outcome=Outcome.FAILED.value, verdict=Verdict.ERROR.value,
                   message=message, wall_seconds=time.perf_counter() - start)
    tol = road.reference.tolerance(response, vehicle.omega_max)
    cmp = compare_responses(scenario.name, response, road.reference.response, tol)
    error = cmp.worst if cmp.metrics else math.inf
    diverged = not (np.isfinite(error) and error <= DIVERGENCE_ERROR)
    return Row(**base, outcome=(Outcome.DIVERGED if diverged else Outcome.COMPUTED).value,
               verdict=cmp.verdict.value, response_error=error, tolerance=tol.value,
               tolerance_name=tol.name, message=cmp.message,
               wall_seconds=time.perf_counter() - start)


@dataclasses.dataclass(frozen=True)
class _Road:
    """A scenario's input on one vehicle, and the exact reference at one step (None and the
    message if either could not be computed)."""

    scenario: Scenario
    excitation: Excitation | None
    reference: Response | None
    message: str


def _road(vehicle: _Vehicle, name: str, dt: float, tasks) -> _Road:
    """The road of scenario ``name`` at step ``dt``, its reference as accurate as the
    tightest bound of ``tasks`` (engine, integrator) needs."""
    scenario = get_scenario(name)
    excitation, message = _guarded(lambda: scenario.excitation(vehicle.model))
    if excitation is None:
        return _Road(scenario, None, None, f"road: {message}")
    bounds = [(t.engine, t.integrator, dt, vehicle.omega_max) for t in tasks]  # a sweep's
    # engines step at its own dt, not at the nightly's dt / k
    reference, message = _guarded(lambda: scenario_reference(
        vehicle.model, vehicle.reference, excitation, smoothness=scenario.smoothness,
        t_end=scenario.duration, dt=dt, bounds=bounds))
    return _Road(scenario, excitation, reference, f"reference: {message}")


def run_case(case: Case, base: Model) -> list[Row]:
    """Every task of ``case`` on the vehicle ``base`` with the case's overrides."""
    start = time.perf_counter()
    vehicle, message = _guarded(lambda: _vehicle(base, case))
    if vehicle is None:
        return failed_rows(case, f"vehicle: {message}")
    shared = {"omega_max": vehicle.omega_max, "min_damping_ratio": vehicle.min_damping_ratio}
    setup = time.perf_counter() - start
    checks, roads, rows = {}, {}, []
    for task in case.tasks:
        t0 = time.perf_counter()
        if task.engine not in checks:
            found, message = _guarded(lambda t=task: _engine_checks(vehicle, t.engine))
            checks[task.engine] = found or {"matrix_verdict": Verdict.ERROR.value,
                                            "message": f"matrices: {message}"}
        if (task.scenario, task.dt) not in roads:
            roads[task.scenario, task.dt] = _road(
                vehicle, task.scenario, task.dt,
                [t for t in case.tasks if (t.scenario, t.dt) == (task.scenario, task.dt)])
        setup += time.perf_counter() - t0
        road = roads[task.scenario, task.dt]
        here = {**shared, "omega_max_dt": vehicle.omega_max * task.dt}
        if road.reference is None:
            rows.extend(failed_rows(case, road.message, (task,), **here))
            continue
        here["road_amplitude"] = float(np.abs(road.reference.response.u).max())
        engine_checks = {k: v for k, v in checks[task.engine].items() if k != "message"}
        row = _row(case, task, vehicle, road, engine_checks, here)
        if "message" in checks[task.engine] and not row.message:
            row = dataclasses.replace(row, message=checks[task.engine]["message"])
        rows.append(row)
    share = setup / max(len(rows), 1)
    return [dataclasses.replace(r, wall_seconds=r.wall_seconds + share) for r in rows]
