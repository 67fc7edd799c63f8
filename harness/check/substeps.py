"""The step each engine integrates a judged response at: the scenario's step over k, per vehicle.

A response check can only see a fault whose effect on the response exceeds the bound, and the
bound can be no tighter than the engine's own step error (``harness.check.error_model``). At
the scenarios' dt = 1e-3 s, Exudyn's generalized-alpha errs by about as much as a 1e-3
parameter error moves the half car's response, so no bound at that step can tell them apart.
Each engine therefore runs every judged response at its own step ``dt / k``, where ``k`` is
derived for the vehicle under test from its own effects (``harness.check.reach``): the
smallest power of two up to ``MAX_SUBSTEPS`` at which the error model predicts, for every
parameter, a scenario where the engine's error is below ``DETECTION_FRACTION`` of that
parameter's effect at ``RESPONSE_TARGET``. Where no k up to ``MAX_SUBSTEPS`` reaches every
parameter (the tractor's tyre dampings), k is the smallest that reaches the most: a finer step
is taken only for a parameter it brings within reach. The response is sampled on the
scenario's grid, its ``dt`` is the step the engine really took, and its tolerance is the error
model's at that step.

``steps_of(model)`` derives the table once per vehicle and process (the nightly's ``steps``
stage, before its workers are forked; the units carry it). What it costs, per vehicle, is in
the README; it is not cached on disk: one exact response per parameter and scenario is
seconds against the run's minutes.
``python -m harness.check.substeps [vehicle]`` prints it.
"""

from __future__ import annotations

import dataclasses
import enum
import math
from collections.abc import Iterable

from harness.analysis.response import Response
from harness.check.error_model import ORDERS
from harness.check.reach import DETECTION_FRACTION, RESPONSE_TARGET, Effects, Reach
from harness.model.description import Model

__all__ = ["DETECTION_FRACTION", "MAX_SUBSTEPS", "RESPONSE_TARGET", "Derivation", "Steps",
           "derive", "simulate", "steps_of"]

#: The finest step tried: dt / 16 = 62.5 us at the scenarios' 1e-3 s (16x the cost). On the
#: half car the first-order schemes (MuJoCo's Euler, implicit and implicitfast, Drake's
#: explicit Euler) still predict 1.0e-3 .. 2.7e-3 there, so they keep k = 1; the second-order
#: ones reach every parameter at dt / 8 (Exudyn) or dt / 16 (Drake's RK2).
MAX_SUBSTEPS = 16


def _name(integrator) -> str:
    return integrator.value if isinstance(integrator, enum.Enum) else str(integrator)


def _powers() -> tuple[int, ...]:
    return tuple(2 ** j for j in range(int(math.log2(MAX_SUBSTEPS)) + 1))


@dataclasses.dataclass(frozen=True)
class Derivation:
    """How k was found for one engine and integrator on one vehicle.

    Parameters
    ----------
    source, integrator : str
    substeps : int
        The smallest k reaching every parameter, else the smallest reaching the most.
    reached : int
        How many parameters a response check is predicted to see at ``RESPONSE_TARGET`` at
        ``dt / substeps`` on some shipped scenario.
    hardest : Reach
        The parameter worst seen at that k, where it is seen best.
    """

    source: str
    integrator: str
    substeps: int
    reached: int
    hardest: Reach

    def text(self, parameters: int) -> str:
        h = self.hardest
        return (f"{self.source:<7} {self.integrator:<18} k = {self.substeps:<3} reaches "
                f"{self.reached}/{parameters}; hardest {h.text()}")

    def to_json(self) -> dict:
        return {"source": self.source, "integrator": self.integrator,
                "substeps": self.substeps, "reached": self.reached,
                "hardest": self.hardest.to_json()}


@dataclasses.dataclass(frozen=True)
class Steps:
    """k for every engine and integrator of the error model on one vehicle.

    Parameters
    ----------
    effects : Effects
        The vehicle's effects the table was derived from.
    derivations : tuple of Derivation
        One per (source, integrator) of ``error_model.ORDERS``.
    seconds : float
        What deriving the table cost, the effects included [s].
    """

    effects: Effects
    derivations: tuple[Derivation, ...]
    seconds: float

    def substeps(self, source: str, integrator) -> int:
        """k for one engine and integrator (enum member or name; 1 without an error model)."""
        name = _name(integrator).strip().lower()
        return next((d.substeps for d in self.derivations
                     if (d.source, d.integrator) == (source, name)), 1)

    def step(self, source: str, integrator, dt: float) -> float:
        """The engine's step on a grid of ``dt`` [s]: ``dt / k`` [s]."""
        return dt / self.substeps(source, integrator)

    def reach(self, source: str, integrator, parameter: str, *,
              scenarios: Iterable[str] | None = None) -> Reach:
        """Where ``parameter`` is best seen by the engine at its k, on ``scenarios`` (default:
        every shipped one)."""
        name = _name(integrator).strip().lower()
        return self.effects.reach(source, name, parameter, scenarios=scenarios,
                                  substeps=self.substeps(source, name))

    def text(self) -> str:
        n = len(self.effects.parameters)
        return "\n".join([f"{self.effects.vehicle}: derived in {self.seconds:.1f} s",
                          *(d.text(n) for d in self.derivations)])

    def to_json(self) -> dict:
        return {"vehicle": self.effects.vehicle, "seconds": self.seconds,
                "response_target": RESPONSE_TARGET, "max_substeps": MAX_SUBSTEPS,
                "derivations": [d.to_json() for d in self.derivations]}


def simulate(engine, model: Model, excitation, *, t_end: float, dt: float,
             steps: Steps | None = None, integrator=None) -> Response:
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
    steps : Steps, optional
        The vehicle's k per engine and integrator (``steps_of(model)`` if None).
    integrator : enum member or str, optional
        The engine's default if None.
    """
    used = engine.default_integrator if integrator is None else integrator
    k = (steps if steps is not None else steps_of(model)).substeps(engine.name, used)
    response = engine.simulate(model, excitation, t_end=t_end, dt=dt / k, integrator=integrator)
    if k == 1:
        return response
    return dataclasses.replace(response, t=response.t[::k],
                               **{f: getattr(response, f)[::k]
                                  for f in ("q", "qd", "qdd", "u", "ud")})


def _derive_one(effects: Effects, source: str, integrator: str) -> Derivation:
    tried = []
    for k in _powers():
        reaches = [effects.reach(source, integrator, p, substeps=k) for p in effects.parameters]
        count = sum(r.reached for r in reaches)
        hardest = max(reaches, key=lambda r: r.smallest)
        tried.append(Derivation(source, integrator, k, count, hardest))
        if count == len(reaches):
            break
    return max(tried, key=lambda d: (d.reached, -d.substeps))


def derive(model: Model, *, effects: Effects | None = None) -> Steps:
    """k for every (engine, integrator) of the error model, on ``model``.

    ``effects`` are ``Effects.of(model)`` when given (computed here otherwise).
    """
    found = effects if effects is not None else Effects.of(model)
    table = tuple(_derive_one(found, source, integrator) for source, integrator in ORDERS)
    return Steps(found, table, found.seconds)


def _content(model: Model) -> tuple:
    """What the effects depend on: everything of ``model`` but its description and origin."""
    return (model.name, tuple(sorted(model.values.items())), model.bodies, model.coordinates,
            model.inputs, model.points, model.elements, model.loads)


_DERIVED: dict[tuple, Steps] = {}


def steps_of(model: Model) -> Steps:
    """``derive(model)``, once per process for each distinct vehicle.

    A run, its tests and a sweep judge the same vehicle many times; the table depends only on
    the vehicle's content (parameter values, bodies, points, elements, loads), which is the key.
    A faulted copy of a vehicle is judged at the true vehicle's steps: pass them to
    ``simulate`` rather than deriving the copy's.
    """
    key = _content(model)
    if key not in _DERIVED:
        _DERIVED[key] = derive(model)
    return _DERIVED[key]


if __name__ == "__main__":
    import sys

    from harness.model.zoo import DEFAULT_VEHICLE, load_vehicle

    print(derive(load_vehicle(sys.argv[1] if len(sys.argv) > 1 else DEFAULT_VEHICLE)).text())
