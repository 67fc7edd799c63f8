"""What one nightly run checks (``RunConfig``): the vehicle, the engines, the scenarios, the
stages; the job, the zoo and the benchmarks build one and hand it to the pipeline."""

from __future__ import annotations

import dataclasses
from collections.abc import Mapping
from typing import TYPE_CHECKING

from harness.model.toml import load_model
from harness.model.zoo import DEFAULT_VEHICLE, load_vehicle
from harness.sources import ENGINES, Source

if TYPE_CHECKING:
    from harness.model.description import Model

__all__ = ["RunConfig"]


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
        Processes for the job's units: every engine over every scenario, the judgements, the
        convergence studies, the detection study's faults and controls, the recordings and
        the plots (1: all in this process).
    convergence : bool
        Whether to run the convergence study.
    sensitivity : bool
        Whether to run the detection study (``harness.check.sensitivity.nightly``).
    frequency : bool
        Whether to check each engine's frequency response (``harness.check.frequency``: the
        multisine road at ``harness.check.frequency.ROAD_SPEED``, every wheel at its delay).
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
    frequency: bool = True

    def model(self) -> Model:
        if self.model_file:
            return load_model(self.model_file, self.overrides)
        return load_vehicle(self.vehicle, self.overrides)

    def to_json(self) -> dict:
        out = dataclasses.asdict(self)
        out["engines"] = [e.value for e in self.engines]
        out["overrides"] = dict(self.overrides)
        return out
