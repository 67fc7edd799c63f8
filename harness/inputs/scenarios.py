"""Named road scenarios: a profile, a speed, a duration and a step, in a registry.

Every scenario starts on a flat road at rest: bumps lie a little ahead of the front wheel, and
random roads are faded in over their first metres (``road.FadeIn``), so u, u' and u'' are zero
at t = 0 for every wheel. ``convergence-10`` (a 10 um C2 plateau) is the convergence scenario.
"""

from __future__ import annotations

import dataclasses

import numpy as np

from harness.errors import BadInput, positive_number
from harness.inputs.excitation import Excitation
from harness.inputs.iso8608 import IsoClass, IsoRandomRoad
from harness.inputs.profiles import Cleat, HalfSine, OneMinusCosine, Pothole, Profile, Smoothness
from harness.inputs.road import FadeIn, excitation
from harness.model.description import Model

__all__ = [
    "CONVERGENCE_SCENARIO",
    "DEFAULT_SEED",
    "Scenario",
    "get_scenario",
    "iso_road",
    "scenario_names",
]

#: Default seed of every random-road scenario (the number of the standard).
DEFAULT_SEED = 8608
#: The scenario for convergence studies: a 1-cos bump, z' continuous (see ENGINE-NOTES).
CONVERGENCE_SCENARIO = "convergence-10"
#: Distance from the front wheel's start to the first obstacle [m]: 0.1 s of flat road at 10 m/s.
_LEAD_IN = 1.0
#: Random roads: the fade-in window opens from 0.5 m to 5.5 m ahead of the front wheel's start.
_FADE_START, _FADE_LENGTH = 0.5, 5.0


@dataclasses.dataclass(frozen=True)
class Scenario:
    """A named road input: a profile driven at a constant speed for a duration.

    Parameters
    ----------
    name : str
        Registry name, e.g. ``"bump-10"``.
    profile : Profile
        The road, as a function of distance [m]; the front wheel starts at s = 0.
    speed : float
        Forward speed [m/s], > 0.
    duration : float
        Simulated time [s], > 0.
    dt : float
        Output (and default integration) step [s], 0 < dt <= duration.
    description : str
        One line for listings.
    """

    name: str
    profile: Profile
    speed: float
    duration: float
    dt: float
    description: str = ""

    def __post_init__(self) -> None:
        where = f"scenario {self.name}"
        for field, unit in (("speed", "m/s"), ("duration", "s"), ("dt", "s")):
            positive_number(f"{where}: {field}", getattr(self, field), unit)
        if self.dt > self.duration:
            raise BadInput(f"{where}: dt={self.dt!r} s exceeds duration={self.duration!r} s")
        if not isinstance(self.profile, Profile):
            raise BadInput(f"{where}: profile must be a road Profile, got {self.profile!r}")

    @property
    def smoothness(self) -> Smoothness:
        """How smooth the road input is (bounds the observable order of accuracy)."""
        return self.profile.smoothness

    @property
    def seed(self) -> int | None:
        """The random road's seed, or None for a deterministic profile."""
        return self.profile.seed

    @property
    def n_steps(self) -> int:
        """Number of steps of ``dt`` in ``duration`` (rounded)."""
        return round(self.duration / self.dt)

    def times(self) -> np.ndarray:
        """The time grid ``0, dt, ..., n_steps dt`` [s], shape (n_steps + 1,)."""
        return np.arange(self.n_steps + 1) * self.dt

    def with_seed(self, seed: int) -> Scenario:
        """The same scenario on another realisation of its random road.

        Raises
        ------
        BadInput
            If the scenario has no random road, or for a bad seed.
        """
        try:
            profile = self.profile.with_seed(seed)
        except BadInput as exc:
            raise BadInput(f"scenario {self.name}: {exc}") from None
        return dataclasses.replace(self, profile=profile)

    def excitation(self, model: Model) -> Excitation:
        """The road input of every wheel of ``model`` (the front wheel starts at s = 0)."""
        exc = excitation(self.profile, model, self.speed)
        return dataclasses.replace(exc, description=f"{self.name}: {exc.description}")

    def to_json(self) -> dict:
        """All parameters, JSON-ready (the profile's own parameters, seed included)."""
        return {"name": self.name, "description": self.description,
                "speed_m_s": self.speed, "duration_s": self.duration, "dt_s": self.dt,
                "n_steps": self.n_steps, "smoothness": self.smoothness.name,
                "seed": self.seed, "profile": self.profile.to_json()}


def iso_road(iso_class: IsoClass) -> FadeIn:
    """The scenarios' random road of one class: seed ``DEFAULT_SEED``, faded in over its
    first metres (every ISO scenario, the large roads' and the validity ladder's)."""
    return FadeIn(IsoRandomRoad(iso_class, seed=DEFAULT_SEED), _FADE_START, _FADE_LENGTH)


_SCENARIOS = (
    Scenario("bump-10", HalfSine(0.05, 1.0, _LEAD_IN), 10.0, 3.0, 1e-3,
             "half-sine bump 50 mm x 1 m at 10 m/s (u' jumps at its ends)"),
    Scenario("smooth-bump-10", OneMinusCosine(0.05, 1.0, _LEAD_IN), 10.0, 3.0, 1e-3,
             "1-cos bump 50 mm x 1 m at 10 m/s, u' continuous, u'' jumps"),
    Scenario("convergence-10", Cleat(1e-5, 1.0, 0.4, _LEAD_IN), 10.0, 3.0, 1e-3,
             "10 um plateau, 1 m long, 0.4 m quintic edges (C2), at 10 m/s: the convergence "
             "scenario, small so that the engines' geometric nonlinearity stays below the "
             "finest step's error"),
    Scenario("pothole-15", Pothole(0.04, 0.8, 0.15, 1.5 * _LEAD_IN), 15.0, 3.0, 1e-3,
             "pothole 40 mm deep, 0.8 m long, 0.15 m smoothstep edges, at 15 m/s"),
    Scenario("cleat-10", Cleat(0.02, 0.2, 0.05, _LEAD_IN), 10.0, 3.0, 1e-3,
             "cleat 20 mm high, 0.2 m long (a 5 cm cleat spread by the tyre's contact patch), "
             "0.05 m smoothstep edges, at 10 m/s"),
    Scenario("iso-b-20", iso_road(IsoClass.B), 20.0, 5.0, 1e-3,
             "ISO 8608 class B random road (Gd(n0) = 64e-6 m^3) at 20 m/s, faded in"),
    Scenario("iso-d-10", iso_road(IsoClass.D), 10.0, 5.0, 1e-3,
             "ISO 8608 class D random road (Gd(n0) = 1024e-6 m^3) at 10 m/s, faded in"),
)
_REGISTRY = {s.name: s for s in _SCENARIOS}


def scenario_names() -> tuple[str, ...]:
    """The names of the shipped scenarios, in registry order."""
    return tuple(_REGISTRY)


def get_scenario(name: str, *, seed: int | None = None) -> Scenario:
    """The scenario called ``name``, on the random road of ``seed`` if given.

    Parameters
    ----------
    name : str
        A name from ``scenario_names()``.
    seed : int, optional
        Seed of the random road (default: the scenario's own, ``DEFAULT_SEED``).

    Raises
    ------
    BadInput
        For an unknown name, or a seed given for a scenario without a random road.
    """
    if name not in _REGISTRY:
        raise BadInput(f"scenario {name!r}: unknown (known: {' '.join(_REGISTRY)})")
    scenario = _REGISTRY[name]
    return scenario if seed is None else scenario.with_seed(seed)
