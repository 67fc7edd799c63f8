"""Where the paper's linear equations stop being good enough: the linear response's error
against the exact nonlinear one on a ladder of road amplitudes.

Two ladders, each one road shape scaled:

- **bump**: a half-sine bump 1 m long at 10 m/s (``bump-10``'s shape), 1 mm to 150 mm high;
- **iso**: the ISO 8608 road of the scenarios (seed 8608, faded in) at 10 m/s. A class's road
  is class A's scaled by ``2^k`` (its Gd(n0) is ``4^k`` times A's, the phases are the seed's),
  so one ladder of factors on class A's road holds every class's own ladder: class ``k`` from
  1/100 to 1x of its real amplitude is the window ``2^k / 100 .. 2^k``. The factors run from
  A/100 to F at its real amplitude; G and H lift the wheels far off the road, where the
  bilateral tyre of both models means nothing.

Each rung's error is the largest, over the coordinates, of ``max |q_linear - q_exact|`` over
``max |q_exact|``, ``q_linear`` the response of the harness's linear reference
(``sources.reference_matrices``: the paper's matrices where they are the exact linearisation,
the exact linearisation at the equilibrium where they are not, off the pitch axes or with
given free lengths, so that the ladder measures the nonlinearity, not the paper's pose); the
thresholds are the amplitudes where it first exceeds 1 % and 5 %, read between rungs on a
log-log line (the geometric error grows as a power of the amplitude).
"""

from __future__ import annotations

import dataclasses
import enum
import math
from collections.abc import Callable, Sequence

import numpy as np

from harness.check.error_model import scaled_excitation
from harness.check.reference import reference
from harness.inputs.iso8608 import IsoClass, IsoRandomRoad
from harness.inputs.profiles import HalfSine, Profile
from harness.inputs.scenarios import DEFAULT_SEED, Scenario, iso_road
from harness.model.description import Model
from harness.nonlinear.integrate import respond
from harness.nonlinear.kinks import kink_times
from harness.nonlinear.tension import lift_off
from harness.sources import reference_matrices

__all__ = ["BUMP_HEIGHTS", "DURATION", "ISO_FACTORS", "LEVELS", "Ladder", "Road", "Rung",
           "Validity", "validity"]

#: The error levels whose amplitudes are reported [-, of the peak].
LEVELS = (0.01, 0.05)
#: The linear reference is refined towards this error [-, of the peak] (``check.reference``,
#: which stops at its ``MAX_SUBSTEPS``): far below the lowest level, so that a rung's error
#: is the model's and not the sampling's (the unrefined first-order hold errs by 4.7e-4 on
#: the half-sine bump at 1 ms, and a target of 1e-5 left 2.9e-5 at every small bump).
LINEAR_TARGET = 1e-9
#: Bump heights of the ladder [m].
BUMP_HEIGHTS = (0.001, 0.003, 0.01, 0.03, 0.1, 0.15)
#: Factors on class A's road [-]: A/100, then A, C, E and F at their real amplitudes (the error
#: grows as the amplitude squared, so a rung per two classes reads it; each rung costs about a
#: minute, its Radau check stepping the road's lines up to 50 Hz).
ISO_FACTORS = (0.01, 1.0, 4.0, 16.0, 32.0)
#: Speed of both ladders [m/s].
SPEED = 10.0
#: Simulated time of each rung [s]: the bump's peak response and the body's first swings after
#: it (its slowest mode has a period of about 0.8 s), and 20 m of random road.
DURATION = 2.0
#: Output step [s], the scenarios'.
DT = 1e-3


class Road(enum.Enum):
    """The road shapes of the ladders."""

    BUMP = "bump"
    ISO = "iso"


@dataclasses.dataclass(frozen=True)
class Rung:
    """One amplitude of a ladder.

    Parameters
    ----------
    label : str
        What it is (``"30 mm"``, ``"class C x 1"``).
    amplitude : float
        The road's size [m]: the bump's height, or the random road's RMS over its band.
    error : float
        The linear response's peak-normalised error against the exact one [-].
    error_bar : float
        The exact response's own error bar [-] (its two integrators' gap).
    linear_error : float
        The linear reference's estimated error [-] (``check.reference``): below it, ``error``
        is the sampling's, not the model's.
    lift_off : float
        The largest share of the time a tyre of the exact motion would be off the road [-]
        (the springs are bilateral: beyond 0 the road is rougher than either model holds).
    """

    label: str
    amplitude: float
    error: float
    error_bar: float
    linear_error: float
    lift_off: float = 0.0

    def to_json(self) -> dict:
        return {"label": self.label, "amplitude_m": self.amplitude, "error": self.error,
                "error_bar": self.error_bar, "linear_error": self.linear_error,
                "lift_off": self.lift_off}


@dataclasses.dataclass(frozen=True)
class Ladder:
    """One road shape over its amplitudes, and where the error crosses each of ``LEVELS``."""

    road: Road
    description: str
    rungs: tuple[Rung, ...]

    def threshold(self, level: float) -> float | None:
        """The amplitude [m] at which the error first exceeds ``level``, log-log between the
        rungs around it; None if it never does within the ladder."""
        previous = None
        for rung in self.rungs:
            if rung.error > level:
                if previous is None or previous.error <= 0.0:
                    return rung.amplitude
                slope = (math.log(rung.error) - math.log(previous.error)) / (
                    math.log(rung.amplitude) - math.log(previous.amplitude))
                return previous.amplitude * math.exp((math.log(level)
                                                      - math.log(previous.error)) / slope)
            previous = rung
        return None

    def extrapolated(self, level: float) -> float | None:
        """Where ``level`` would be crossed beyond the ladder [m], on the log-log line of its
        last two rungs (the geometric error's power law); None without two rungs above 0."""
        a, b = self.rungs[-2:] if len(self.rungs) >= 2 else (None, None)
        if a is None or a.error <= 0.0 or b.error <= a.error:
            return None
        slope = math.log(b.error / a.error) / math.log(b.amplitude / a.amplitude)
        return b.amplitude * (level / b.error) ** (1.0 / slope)

    def to_json(self) -> dict:
        return {"road": self.road.value, "description": self.description,
                "rungs": [r.to_json() for r in self.rungs],
                "thresholds_m": {f"{level:g}": self.threshold(level) for level in LEVELS},
                "extrapolated_m": {f"{level:g}": self.extrapolated(level) for level in LEVELS
                                   if self.threshold(level) is None}}


@dataclasses.dataclass(frozen=True)
class Validity:
    """The linear model's validity of one vehicle."""

    vehicle: str
    ladders: tuple[Ladder, ...]

    def to_json(self) -> dict:
        return {"vehicle": self.vehicle, "levels": list(LEVELS),
                "ladders": [ladder.to_json() for ladder in self.ladders]}

    def summary_line(self) -> str:
        """One line: each ladder's threshold amplitudes, or its largest error."""
        parts = []
        for ladder in self.ladders:
            found = [(level, ladder.threshold(level)) for level in LEVELS]
            if found[0][1] is None:
                worst = max(ladder.rungs, key=lambda r: r.error)
                beyond = ladder.extrapolated(LEVELS[0])
                guess = (f", {LEVELS[0]:.0%} extrapolated at {beyond * 1e3:.3g} mm"
                         if beyond is not None else "")
                parts.append(f"{ladder.road.value}: below {LEVELS[0]:.0%} up to "
                             f"{ladder.rungs[-1].label} (largest {worst.error:.2%}{guess})")
            else:
                parts.append(f"{ladder.road.value}: " + ", ".join(
                    f"{level:.0%} from {a * 1e3:.3g} mm" if a is not None
                    else f"{level:.0%} not reached" for level, a in found))
        return f"{self.vehicle}: linear model within " + "; ".join(parts)


def _bump(height: float) -> Profile:
    return HalfSine(height, 1.0, 1.0)


def _iso_label(factor: float) -> str:
    k = round(math.log2(factor)) if factor >= 1.0 else 0
    name = list(IsoClass)[min(k, len(IsoClass) - 1)].name
    scale = factor / 2.0 ** k
    return f"class {name} x {scale:g}"


def _rung(model: Model, profile: Profile, label: str, amplitude: float,
          factor: float = 1.0) -> Rung:
    scenario = Scenario(f"validity {label}", profile, SPEED, DURATION, DT)
    excitation = scaled_excitation(scenario.excitation(model), factor)
    exact = respond(model, excitation, t_end=DURATION, dt=DT,
                    kinks=kink_times(scenario, model))
    refined = reference(reference_matrices(model), excitation, t_end=DURATION, dt=DT,
                        target=LINEAR_TARGET)
    linear = refined.response
    peak = np.max(np.abs(exact.response.q), axis=0)
    gap = np.max(np.abs(linear.q - exact.response.q), axis=0)
    error = float(np.max(np.divide(gap, peak, out=np.zeros_like(gap), where=peak > 0)))
    off = lift_off(model, exact.response, exact.statics).share.values()
    return Rung(label, amplitude, error, exact.worst_error_bar, refined.error_estimate,
                max(off, default=0.0))


def _ladder(model: Model, road: Road, progress: Callable[[str], None]) -> Ladder:
    rungs = []
    if road is Road.BUMP:
        for h in BUMP_HEIGHTS:
            progress(f"bump {h * 1e3:g} mm")
            rungs.append(_rung(model, _bump(h), f"{h * 1e3:g} mm", h))
        return Ladder(road, f"half-sine bump 1 m long at {SPEED:g} m/s, height", tuple(rungs))
    rms = math.sqrt(IsoRandomRoad(IsoClass.A, seed=DEFAULT_SEED).variance)
    for factor in ISO_FACTORS:
        label = _iso_label(factor) if factor >= 1.0 else f"class A x {factor:g}"
        progress(f"iso {label}")
        rungs.append(_rung(model, iso_road(IsoClass.A), label, factor * rms, factor))
    return Ladder(road, f"ISO 8608 road (seed {DEFAULT_SEED}) at {SPEED:g} m/s, RMS",
                  tuple(rungs))


def validity(model: Model, roads: Sequence[Road] = tuple(Road), *,
             progress: Callable[[str], None] = lambda _: None) -> Validity:
    """Both ladders (or those named) of ``model``; ``progress`` hears of each rung."""
    return Validity(model.name, tuple(_ladder(model, road, progress) for road in roads))
