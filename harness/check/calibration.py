"""Fitting the response error model once, and the table that shows how tight it is.

``crosscheck tolerances --fit`` runs this: per engine and integrator it measures the observed
order on each smoothness class (a ladder of steps on one scenario of the class), the linear
step error of every shipped scenario (the road scaled by ``LINEAR_SCALE``, so that the
geometric nonlinearity, which grows with the amplitude squared, drops out), and the
geometric part (the full road's error minus the linear one); it then fits the constants of
``harness.check.error_model`` and prints them. The fitted values are written down there by
hand, with this command beside them. ``crosscheck tolerances`` (without ``--fit``) prints
tolerance / observed error for every scenario x engine x integrator with the written-down
constants: the target is 1 <= ratio <= 10.
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Callable, Iterable

import numpy as np
from scipy.optimize import linprog

from harness.analysis.linear import modes
from harness.analysis.response import Response
from harness.check.compare import compare_responses
from harness.check.convergence import study
from harness.check.error_model import (
    ORDERS,
    StepCoefficients,
    input_scale,
    scaled_excitation,
)
from harness.check.judgement import judge_responses
from harness.check.reference import reference
from harness.check.substeps import simulate
from harness.equations.deformation import assemble
from harness.inputs.profiles import Smoothness
from harness.inputs.scenarios import get_scenario, scenario_names
from harness.model.description import Model
from harness.sources import Source, engine_of, matrices_of, respond

__all__ = ["CLASS_SCENARIOS", "LINEAR_SCALE", "Observation", "Ratio", "fit", "fit_text",
           "observe", "ratio_table", "ratio_text"]

#: The road is scaled by this to measure the linear step error alone: the geometric
#: nonlinearity falls with the amplitude squared, by 1e-6 here, far below every step error.
LINEAR_SCALE = 1e-3
#: The scenario whose ladder gives each smoothness class's order.
CLASS_SCENARIOS = {Smoothness.C0: "bump-10", Smoothness.C1: "smooth-bump-10",
                   Smoothness.C2: "convergence-10"}
#: The ladder of the order measurement [s]: 4e-3 .. 5e-4 (the finest rung of the convergence
#: study, 2.5e-4, reaches the reference's own error for RK4 on C2).
ORDER_LADDER = (4e-3, 2e-3, 1e-3, 5e-4)
#: Per source, a ladder other than ``ORDER_LADDER``: Drake's explicit Euler is pre-asymptotic
#: at 4e-3 s (see ``harness.check.tolerances.CONVERGENCE_LADDERS``), so its orders are read
#: from 2e-3 s on.
ORDER_LADDERS = {"drake": (2e-3, 1e-3, 5e-4)}
#: The calibration's references must be far better than any engine error they measure (the
#: smallest, RK4 on the 10 um C2 bump at 1e-3 s, is 2.9e-7).
CALIBRATION_REFERENCE_TARGET = 2e-8

Progress = Callable[[str], None]


@dataclasses.dataclass(frozen=True)
class Observation:
    """One scenario on one engine and integrator at the scenario's step.

    Parameters
    ----------
    scenario, source, integrator : str
    smoothness : Smoothness
    dt : float
        Step [s].
    omega_max, omega_input : float
        The engine's highest natural frequency and the input's [rad/s].
    pitch : float
        Peak rotation of the exact response [rad].
    linear_error, full_error : float
        Worst peak-normalised error with the road scaled by ``LINEAR_SCALE`` and as shipped.
    """

    scenario: str
    source: str
    integrator: str
    smoothness: Smoothness
    dt: float
    omega_max: float
    omega_input: float
    pitch: float
    linear_error: float
    full_error: float


def _omega_max(model: Model) -> dict[str, float]:
    """Each engine's highest natural frequency from its own matrices [rad/s]."""
    return {s: 2 * math.pi * max(m.frequency_hz
                                 for m in modes(matrices_of(Source(s), model)).modes)
            for s in {s for s, _ in ORDERS}}


def _keys(sources: Iterable[str] | None) -> list[tuple[str, str]]:
    """The (source, integrator) pairs of ``ORDERS``, of the given sources only (None: all)."""
    wanted = None if sources is None else set(sources)
    return [k for k in ORDERS if wanted is None or k[0] in wanted]


def measure_orders(model: Model, progress: Progress, sources: Iterable[str] | None = None
                   ) -> dict:
    """``{(source, integrator): {Smoothness: observed order}}`` on the scaled class scenarios."""
    out: dict = {}
    for (source, integrator) in _keys(sources):
        for smoothness, name in CLASS_SCENARIOS.items():
            progress(f"order {source} {integrator} {smoothness.name}")
            scenario = get_scenario(name)
            exc = scaled_excitation(scenario.excitation(model), LINEAR_SCALE)
            result = study(model, exc, scenario=name, source=Source(source),
                           integrator=integrator, t_end=scenario.duration,
                           ladder=ORDER_LADDERS.get(source, ORDER_LADDER))
            out.setdefault((source, integrator), {})[smoothness] = result.order
    return out


def observe(model: Model, progress: Progress, names: Iterable[str] | None = None,
            sources: Iterable[str] | None = None) -> list[Observation]:
    """Every scenario x engine x integrator of ``ORDERS`` at the scenario's step."""
    matrices, omegas, out = assemble(model), _omega_max(model), []
    for name in names or scenario_names():
        scenario = get_scenario(name)
        exc = scenario.excitation(model)
        small = scaled_excitation(exc, LINEAR_SCALE)
        kw = {"t_end": scenario.duration, "dt": scenario.dt,
              "target": CALIBRATION_REFERENCE_TARGET}
        progress(f"references {name}")
        ref = reference(matrices, exc, **kw)
        ref_small = _scaled_response(ref.response, LINEAR_SCALE)  # the reference is linear
        scale = input_scale(model, exc, ref.response, scenario.smoothness)
        for source, integrator in _keys(sources):
            progress(f"{name} {source} {integrator}")
            errors = [compare_responses(name, respond(
                Source(source), model, e, t_end=scenario.duration, dt=scenario.dt,
                integrator=integrator), r, None).worst
                for e, r in ((small, ref_small), (exc, ref.response))]
            out.append(Observation(name, source, integrator, scenario.smoothness, scenario.dt,
                                   omegas[source], scale.frequency, scale.pitch, *errors))
    return out


def _scaled_response(response: Response, factor: float) -> Response:
    return dataclasses.replace(response, **{k: factor * getattr(response, k)
                                            for k in ("q", "qd", "qdd", "u", "ud")})


def _envelope(rows: list[Observation], order: float) -> tuple[float, float]:
    """(C_vehicle, C_input) >= 0 with the model above every linear error and the largest
    model / error ratio as small as possible (a linear programme in C_v, C_in and the ratio)."""
    xv = np.array([(r.omega_max * r.dt) ** order for r in rows])
    xi = np.array([(r.omega_input * r.dt) ** order for r in rows])
    e = np.array([r.linear_error for r in rows])
    # variables (C_v, C_in, t): minimise t; C_v xv + C_in xi >= e; C_v xv + C_in xi <= t e
    a_ub = np.vstack([np.column_stack([-xv, -xi, np.zeros_like(e)]),
                      np.column_stack([xv, xi, -e])])
    b_ub = np.concatenate([-e, np.zeros_like(e)])
    result = linprog([0, 0, 1], A_ub=a_ub, b_ub=b_ub, bounds=[(0, None)] * 3)
    return float(result.x[0]), float(result.x[1])


def fit(observations: list[Observation], orders: dict) -> tuple[dict, float]:
    """The step coefficients per (source, integrator, class) and the geometric coefficient."""
    coefficients: dict = {}
    for key, by_class in orders.items():
        for smoothness, order in by_class.items():
            rows = [r for r in observations if (r.source, r.integrator) == key
                    and r.smoothness is smoothness]
            if rows:
                cv, ci = _envelope(rows, order)
                coefficients.setdefault(key, {})[smoothness] = StepCoefficients(
                    order, cv, ci)
    geometric = [(r.full_error - r.linear_error) / r.pitch ** 2 for r in observations
                 if r.pitch > 0 and r.full_error > 1.5 * r.linear_error]
    return coefficients, max(geometric, default=0.0)


@dataclasses.dataclass(frozen=True)
class Ratio:
    """tolerance / observed error of one scenario on one engine and integrator."""

    scenario: str
    source: str
    integrator: str
    smoothness: str
    observed: float
    tolerance: float
    verdict: str

    @property
    def ratio(self) -> float:
        return self.tolerance / self.observed

    def to_json(self) -> dict:
        return {**dataclasses.asdict(self), "ratio": self.ratio}


def ratio_table(model: Model, progress: Progress, names: Iterable[str] | None = None,
                sources: Iterable[str] | None = None) -> list[Ratio]:
    """Every scenario x engine x integrator judged as the nightly job judges it, with the
    constants as written down in ``harness.check.error_model``."""
    matrices, omegas, out = assemble(model), _omega_max(model), []
    for name in names or scenario_names():
        scenario = get_scenario(name)
        exc = scenario.excitation(model)
        responses = {}
        for source, integrator in _keys(sources):
            progress(f"{name} {source} {integrator}")
            responses[f"{source}/{integrator}"] = simulate(
                engine_of(Source(source)), model, exc, t_end=scenario.duration,
                dt=scenario.dt, integrator=integrator)
        judged = judge_responses(name, model, matrices, exc, smoothness=scenario.smoothness,
                                 t_end=scenario.duration, dt=scenario.dt, responses=responses,
                                 omega_max=omegas, pairs=False)
        out += [Ratio(name, c.source, c.integrator, scenario.smoothness.name, c.worst,
                      c.tolerance.value, c.verdict.value) for c in judged.comparisons]
    return out


def ratio_text(rows: list[Ratio]) -> str:
    """The ratio table as ``crosscheck tolerances`` prints it."""
    lines = [f"{'scenario':<16} {'source':<7} {'integrator':<18} {'input':<5} {'observed':>10} "
             f"{'tolerance':>10} {'ratio':>7}  verdict"]
    lines += [f"{r.scenario:<16} {r.source:<7} {r.integrator:<18} {r.smoothness:<5} "
              f"{r.observed:10.3e} {r.tolerance:10.3e} {r.ratio:7.2f}  {r.verdict}" for r in rows]
    ratios = [r.ratio for r in rows]
    lines.append(f"ratio tolerance/observed: min {min(ratios):.2f}, max {max(ratios):.2f} "
                 "(target 1 .. 10)")
    return "\n".join(lines)


def fit_text(coefficients: dict, geometric: float) -> str:
    """The fitted constants as lines to write into ``harness.check.error_model``."""
    lines = []
    for (source, integrator), by in coefficients.items():
        cells = ", ".join(f"_{c.name}: _S({v.order:.2f}, {v.c_vehicle:.3g}, {v.c_input:.3g})"
                          for c, v in by.items())
        lines.append(f'("{source}", "{integrator}"): {{{cells}}},')
    lines.append(f"GEOMETRIC_COEFFICIENT = {geometric:.3g}")
    return "\n".join(lines)
