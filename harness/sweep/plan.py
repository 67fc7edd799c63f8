"""What a sweep computes: its specification, and the deterministic list of its tasks.

A task is one vehicle x scenario x engine x integrator x step and gives one row. The tasks of
one vehicle form a ``Case``, the unit Dask schedules: they share the validated model, its
modes and the engines' matrices, and those of one scenario and step share the exact reference
response, which costs as much as an engine's response.
Every task id is a hash of what the task computes, so the same seed gives the same ids, and
a resumed sweep can tell what is done.
"""

from __future__ import annotations

import dataclasses
import hashlib
import json
from collections.abc import Mapping

from harness.errors import BadInput, positive_number
from harness.model.description import Model
from harness.model.toml import load_model
from harness.model.zoo import DEFAULT_VEHICLE, load_vehicle
from harness.sources import ENGINES, Source, engine_of
from harness.sweep.population import Population

__all__ = ["Case", "SweepSpec", "Task", "engine_integrators", "plan"]


def engine_integrators(source: Source) -> tuple[tuple[str, ...], str]:
    """The names of an engine's integrators and of its default one."""
    engine = engine_of(source)
    return tuple(member.value for member in engine.Integrator), engine.default_integrator.value


def _pairs(engines: tuple[str, ...], integrators: tuple[str, ...]) -> tuple[tuple[str, str], ...]:
    """(engine, integrator) pairs: ``NAME`` applies to every engine offering it, ``E:NAME`` to E."""
    offered = {e: engine_integrators(Source(e)) for e in engines}
    if not integrators:
        return tuple((e, offered[e][1]) for e in engines)
    pairs = []
    for item in integrators:
        engine, sep, name = item.rpartition(":")
        targets = [engine] if sep else [e for e in engines if item in offered[e][0]]
        if sep and (engine not in offered or name not in offered[engine][0]):
            known = " ".join(f"{e}:{n}" for e in engines for n in offered[e][0])
            raise BadInput(f"--integrators {item}: not an integrator of the chosen engines "
                           f"(known: {known})")
        if not targets:
            known = " ".join(sorted({n for e in engines for n in offered[e][0]}))
            raise BadInput(f"--integrators {item}: no chosen engine offers it (known: {known})")
        pairs += [(e, name if sep else item) for e in targets]
    for e in engines:
        if not any(p[0] == e for p in pairs):
            raise BadInput(f"--integrators: none is an integrator of {e} "
                           f"(it offers: {' '.join(offered[e][0])})")
    return tuple(dict.fromkeys(pairs))


@dataclasses.dataclass(frozen=True)
class SweepSpec:
    """One sweep.

    Parameters
    ----------
    population : Population
        The varied parameters, the number of vehicles and the hypercube's seed.
    scenarios : tuple of str
        Scenario names (``crosscheck scenarios``).
    engines : tuple of str
        Engine names (default: all engines).
    integrators : tuple of str
        ``NAME`` or ``ENGINE:NAME`` (empty: each engine's default).
    dts : tuple of float
        Steps [s] (empty: each scenario's own).
    vehicle : str
        The base vehicle, unless ``model_file`` is given.
    model_file : str or None
        A TOML parameter file of the base vehicle.
    """

    population: Population
    scenarios: tuple[str, ...]
    engines: tuple[str, ...] = tuple(e.value for e in ENGINES)
    integrators: tuple[str, ...] = ()
    dts: tuple[float, ...] = ()
    vehicle: str = DEFAULT_VEHICLE
    model_file: str | None = None

    def __post_init__(self) -> None:
        from harness.inputs.scenarios import scenario_names

        if not self.scenarios:
            raise BadInput("--scenarios: give at least one scenario")
        for name in self.scenarios:
            if name not in scenario_names():
                raise BadInput(f"--scenarios {name}: unknown (known: {' '.join(scenario_names())})")
        known = tuple(e.value for e in ENGINES)
        if not self.engines or any(e not in known for e in self.engines):
            raise BadInput(f"--engines {' '.join(self.engines)}: engines are {' '.join(known)}")
        for dt in self.dts:
            positive_number("--dt", dt, "s")

    def base_model(self) -> Model:
        """The vehicle the population varies (bad ranges raise BadInput here)."""
        model = load_model(self.model_file) if self.model_file else load_vehicle(self.vehicle)
        self.population.check(model.values)
        return model

    def pairs(self) -> tuple[tuple[str, str], ...]:
        """The (engine, integrator) pairs."""
        return _pairs(self.engines, self.integrators)

    def to_json(self) -> dict:
        return {"population": self.population.to_json(), "scenarios": list(self.scenarios),
                "engines": list(self.engines), "integrators": list(self.integrators),
                "dts": list(self.dts), "vehicle": self.vehicle, "model_file": self.model_file}

    @classmethod
    def from_json(cls, data: Mapping) -> SweepSpec:
        """The inverse of ``to_json`` (a sweep folder's ``sweep.json``)."""
        return cls(Population.from_json(data["population"]), tuple(data["scenarios"]),
                   tuple(data["engines"]), tuple(data["integrators"]), tuple(data["dts"]),
                   data["vehicle"], data["model_file"])


@dataclasses.dataclass(frozen=True)
class Task:
    """One row to compute: a scenario, an engine, its integrator and a step [s]."""

    task_id: str
    scenario: str
    engine: str
    integrator: str
    dt: float


@dataclasses.dataclass(frozen=True)
class Case:
    """One vehicle with its tasks."""

    case_id: str
    vehicle: int
    overrides: Mapping[str, float]
    tasks: tuple[Task, ...]

    def without(self, done: set[str]) -> Case:
        """The same case with the tasks in ``done`` removed."""
        return dataclasses.replace(self, tasks=tuple(t for t in self.tasks
                                                     if t.task_id not in done))


def _digest(payload: dict) -> str:
    text = json.dumps(payload, sort_keys=True, separators=(",", ":"))
    return hashlib.sha256(text.encode()).hexdigest()[:16]


def plan(spec: SweepSpec, model: Model) -> tuple[Case, ...]:
    """Every case of the sweep, in a fixed order, with deterministic ids."""
    from harness.inputs.scenarios import get_scenario

    pairs = spec.pairs()
    base = {"model": model.name, "origin": spec.model_file or spec.vehicle}
    cases = []
    for index, overrides in enumerate(spec.population.vehicles()):
        vehicle = {**base, "overrides": {k: repr(v) for k, v in overrides.items()}}
        tasks = []
        for name in spec.scenarios:
            for dt in spec.dts or (get_scenario(name).dt,):
                tasks += [Task(_digest({**vehicle, "scenario": name, "engine": e,
                                        "integrator": i, "dt": repr(dt)}), name, e, i, float(dt))
                          for e, i in pairs]
        cases.append(Case(_digest(vehicle), index, overrides, tuple(tasks)))
    return tuple(cases)
