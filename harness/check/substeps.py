"""The step each engine integrates a judged response at: the scenario's step over k.

A response check can only see a fault whose effect on the response exceeds the bound, and the
bound can be no tighter than the engine's own step error (``harness.check.error_model``). At
the scenarios' dt = 1e-3 s, Exudyn's generalized-alpha errs by about as much as a 1e-3
parameter error moves the response, so no bound at that step can tell them apart. Each engine
therefore runs every judged response at its own step ``dt / k``: ``k`` is the smallest power of
two (up to ``MAX_SUBSTEPS``) at which the error model predicts, for every parameter, a scenario
where the engine's error (step error plus geometry) is below ``DETECTION_FRACTION`` of that
parameter's effect at ``RESPONSE_TARGET``. The response is then sampled on the scenario's grid,
its ``dt`` is the step the engine really took, and its tolerance is the error model's at that
step. ``derive`` recomputes the table from the error model and the exact linear responses; a
test holds ``RESPONSE_SUBSTEPS`` to it.
"""

from __future__ import annotations

import dataclasses
import enum
import math

from harness.analysis.linear import exact_response, modes
from harness.analysis.response import Response
from harness.check.compare import compare_responses
from harness.check.error_model import ORDERS, SAFETY_FACTOR, input_scale, response_tolerance
from harness.equations.deformation import assemble
from harness.inputs.scenarios import get_scenario, scenario_names
from harness.model.description import Model

__all__ = ["DETECTION_FRACTION", "MAX_SUBSTEPS", "RESPONSE_SUBSTEPS", "RESPONSE_TARGET",
           "Derivation", "derive", "simulate", "substeps"]

#: The parameter error every parameter must be caught at by a response check [-] (issue 11).
RESPONSE_TARGET = 1e-3
#: The engine's predicted error must stay below this fraction of the fault's effect: the bound
#: is ``SAFETY_FACTOR`` (3) times the prediction, and the engine's own error can cancel up to one
#: prediction of the effect, so 3 + 1 predictions must fit inside the effect.
DETECTION_FRACTION = 1.0 / (SAFETY_FACTOR + 1.0)
#: The finest step tried: dt / 16 = 62.5 us at the scenarios' 1e-3 s (16x the cost). An
#: integrator that misses the target even there keeps k = 1: a finer step that still misses
#: would only cost.
MAX_SUBSTEPS = 16
#: k per (engine, integrator), as ``derive`` finds it on the default vehicle (half_car) with
#: the error model's constants (``PYTHONPATH=. python -m harness.check.substeps``).
#: The hardest parameters are the tyre dampings k1, k2 (effect 2.6e-5 .. 5.4e-5 of peak at
#: 1e-3) and the scenarios that see them best are convergence-10 and cleat-10 (C2, small
#: pitch). MuJoCo RK4 is order 4 there: 2.7e-7 predicted at dt already. Drake RK3 (order 3):
#: 1.6e-5 at dt, 2.0e-6 at dt / 2. Exudyn's generalized-alpha and trapezoidal rule (order 2):
#: 3.7e-4 at dt, 5.6e-6 at dt / 8 (below 2.6e-5 / 4 = 6.5e-6 on convergence-10). Drake's RK2:
#: 2.8e-6 at dt / 16. The first-order schemes (MuJoCo's Euler, implicit and implicitfast,
#: Drake's explicit Euler) still predict 1.0e-3 .. 2.7e-3 at dt / 16: they keep 1.
RESPONSE_SUBSTEPS = {
    ("mujoco", "euler"): 1,
    ("mujoco", "implicit"): 1,
    ("mujoco", "implicitfast"): 1,
    ("mujoco", "rk4"): 1,
    ("exudyn", "generalized-alpha"): 8,
    ("exudyn", "trapezoidal"): 8,
    ("drake", "rk3-fixed"): 2,
    ("drake", "rk2"): 16,
    ("drake", "explicit-euler"): 1,
}


def _name(integrator) -> str:
    return integrator.value if isinstance(integrator, enum.Enum) else str(integrator)


def substeps(source: str, integrator) -> int:
    """k for one engine and integrator (by enum member or name; 1 if it has no error model)."""
    return RESPONSE_SUBSTEPS.get((source, _name(integrator).strip().lower()), 1)


def simulate(engine, model: Model, excitation, *, t_end: float, dt: float,
             integrator=None) -> Response:
    """``engine``'s response at its own step ``dt / k``, sampled on the grid ``t = j dt``.

    Parameters
    ----------
    engine : Engine
        Any object satisfying ``harness.engines.Engine``.
    model : Model
    excitation : Excitation
    t_end : float
        Duration [s].
    dt : float
        The grid the response is judged on [s]; the returned ``Response.dt`` is the step the
        engine took (``dt / k``) [s].
    integrator : enum member or str, optional
        The engine's default if None.
    """
    used = engine.default_integrator if integrator is None else integrator
    k = substeps(engine.name, used)
    response = engine.simulate(model, excitation, t_end=t_end, dt=dt / k, integrator=integrator)
    if k == 1:
        return response
    return dataclasses.replace(response, t=response.t[::k],
                               **{f: getattr(response, f)[::k]
                                  for f in ("q", "qd", "qdd", "u", "ud")})


@dataclasses.dataclass(frozen=True)
class Derivation:
    """How k was found for one engine and integrator.

    Parameters
    ----------
    source, integrator : str
    substeps : int
        The smallest k reaching the target (1 if none up to ``MAX_SUBSTEPS`` does).
    reached : bool
        Whether any k up to ``MAX_SUBSTEPS`` reaches it.
    hardest : str
        The parameter that sets k (at the largest k tried if none reaches it).
    scenario : str
        Where that parameter is best seen at that k.
    predicted : float
        The predicted error there at ``dt / k`` [-] (the bound divided by the safety factor).
    effect : float
        That parameter's effect there at ``RESPONSE_TARGET`` [-].
    """

    source: str
    integrator: str
    substeps: int
    reached: bool
    hardest: str
    scenario: str
    predicted: float
    effect: float

    def text(self) -> str:
        return (f"{self.source:<7} {self.integrator:<18} k = {self.substeps:<3} "
                f"{'' if self.reached else '(target not reached) '}hardest {self.hardest} on "
                f"{self.scenario}: predicted {self.predicted:.2g} vs effect {self.effect:.2g}")


def _scenario_table(model: Model) -> list[tuple[str, object, dict[str, float]]]:
    """Per shipped scenario: its input scale and every parameter's effect at the target."""
    true = assemble(model)
    out = []
    for name in scenario_names():
        scenario = get_scenario(name)
        excitation = scenario.excitation(model)
        kw = {"t_end": scenario.duration, "dt": scenario.dt, "substeps": 8}
        ref = exact_response(true, excitation, **kw)
        effects = {p: compare_responses(name, exact_response(assemble(model.with_values(
            {p: model.values[p] * (1 + RESPONSE_TARGET)})), excitation, **kw), ref, None).worst
            for p in model.parameters}
        out.append((scenario, input_scale(model, excitation, ref, scenario.smoothness),
                    effects))
    return out


def _best(table, source: str, integrator: str, omega: float, k: int, parameter: str):
    """(predicted / effect, scenario, predicted, effect) where ``parameter`` is best seen."""
    rows = []
    for scenario, scale, effects in table:
        predicted = response_tolerance(
            source, integrator, scenario.dt / k, scenario.smoothness, omega,
            omega_input=scale.frequency, pitch=scale.pitch).value / SAFETY_FACTOR
        rows.append((predicted / effects[parameter], scenario.name, predicted,
                     effects[parameter]))
    return min(rows)


def _derive_one(table, model: Model, source: str, integrator: str, omega: float) -> Derivation:
    worst = None
    for k in (2 ** j for j in range(int(math.log2(MAX_SUBSTEPS)) + 1)):
        worst = max((_best(table, source, integrator, omega, k, p), p)
                    for p in model.parameters)
        if worst[0][0] < DETECTION_FRACTION:
            (_, scenario, predicted, effect), p = worst
            return Derivation(source, integrator, k, True, p, scenario, predicted, effect)
    (_, scenario, predicted, effect), p = worst
    return Derivation(source, integrator, 1, False, p, scenario, predicted, effect)


def derive(model: Model) -> list[Derivation]:
    """k for every (engine, integrator) of the error model, on ``model``."""
    omega = 2 * math.pi * max(m.frequency_hz for m in modes(assemble(model)).modes)
    table = _scenario_table(model)
    return [_derive_one(table, model, source, integrator, omega)
            for source, integrator in ORDERS]


if __name__ == "__main__":
    from harness.model.zoo import DEFAULT_VEHICLE, load_vehicle

    for row in derive(load_vehicle(DEFAULT_VEHICLE)):
        print(row.text())
