"""The Exudyn model of a vehicle description, and the settings every call uses.

The half car is built by ``exudyn_models.half_car.build_half_car`` from the parameter values
only; Exudyn's console output is silenced for every call (``quiet``).
"""

from __future__ import annotations

import contextlib
from collections.abc import Iterator

import exudyn as exu

from exudyn_models import half_car
from harness.engines.exudyn.coordinates import COORDINATES, INPUTS
from harness.errors import BadInput, finite_number
from harness.model.description import Model

__all__ = ["STANDARD_GRAVITY", "build", "check_gravity", "check_model", "quiet",
           "silent_settings"]

STANDARD_GRAVITY = half_car.STANDARD_GRAVITY


def check_model(model: object) -> dict[str, float]:
    """The half car's parameter values, or BadInput for another model."""
    if not isinstance(model, Model):
        raise BadInput(f"exudyn: expected a harness Model, got {type(model).__name__}")
    if model.name != "half_car":
        raise BadInput(f"exudyn: the Exudyn model is the half_car only, got {model.name!r}")
    if model.coordinate_names != COORDINATES or model.input_names != INPUTS:
        raise BadInput(f"exudyn: {model.name}: expected coordinates {COORDINATES} and inputs "
                       f"{INPUTS}, got {model.coordinate_names} and {model.input_names}")
    values = model.values
    missing = [name for name in half_car.PARAMETER_NAMES if name not in values]
    if missing:
        raise BadInput(f"exudyn: {model.name}: missing parameter {missing[0]!r}")
    return {name: values[name] for name in half_car.PARAMETER_NAMES}


def check_gravity(gravity: object) -> float:
    """``gravity`` [m/s^2] as a finite float >= 0, or BadInput."""
    value = finite_number("exudyn: gravity", gravity, "m/s^2")
    if value < 0.0:
        raise BadInput(f"exudyn: gravity must be >= 0 [m/s^2], got {gravity!r}")
    return value


@contextlib.contextmanager
def quiet() -> Iterator[None]:
    """Silence Exudyn's console output for the duration."""
    before = exu.config.printToConsole
    exu.config.printToConsole = False
    try:
        yield
    finally:
        exu.config.printToConsole = before


def silent_settings() -> exu.SimulationSettings:
    """Simulation settings that write no files and print nothing."""
    settings = exu.SimulationSettings()
    settings.solution.file.write = False
    settings.solution.sensors.active = False
    settings.staticSolver.verboseMode = 0
    settings.timeIntegration.verboseMode = 0
    settings.show.computationTime = False
    settings.show.statistics = False
    settings.show.globalTimers = False
    return settings


def build(model: Model, *, gravity: float = STANDARD_GRAVITY, road=None):
    """The Exudyn half-car (``exudyn_models.half_car.HalfCarSystem``) of a harness model.

    Parameters
    ----------
    model : Model
        The ``half_car`` vehicle; only its parameter values are passed on.
    gravity : float, optional
        Gravitational acceleration [m/s^2].
    road : exudyn_models.half_car.RoadTable, optional
        Road samples; without, the road stays at 0.
    """
    values = check_model(model)
    gravity = check_gravity(gravity)
    with quiet():
        return half_car.build_half_car(values, gravity=gravity, road=road)
