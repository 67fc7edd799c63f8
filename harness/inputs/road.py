"""The road under a moving vehicle: each wheel on the same profile, delayed; the fade-in; and
the time histories of the vehicle's loads, which drive it with the road.

A vehicle driving at speed ``v`` [m/s] with its front wheel at ``s = v t`` puts the wheel at
longitudinal position ``x_k`` (positive rearwards) on ``s_k = v t - (x_k - x_lead)``, so every
wheel sees the same road delayed by ``(x_k - x_lead) / v``; ``excitation`` builds that input.
``FadeIn`` is a smooth window that lets any profile (a random road) start from a flat road.
"""

from __future__ import annotations

import dataclasses
from typing import ClassVar

import numpy as np

from harness.errors import BadInput, finite_number, positive_number
from harness.inputs.excitation import Excitation, InputSample
from harness.inputs.profiles import Profile, ProfileSample, Smoothness, ramp
from harness.model.description import Model

__all__ = ["FadeIn", "excitation", "load_histories", "wheel_lags"]


@dataclasses.dataclass(frozen=True)
class FadeIn(Profile):
    """Any profile faded in by a smoothstep window: 0 before ``start``, all of it after.

    ``z = w(s) z0(s)`` with ``w`` the quintic smoothstep over ``start .. start + length``; the
    derivatives follow by the product rule, exactly. A random road so faded starts flat, with
    zero slope and curvature, so the vehicle starts from rest without a jump.

    Parameters
    ----------
    profile : Profile
        The profile faded in.
    start : float
        Distance where the window begins to open [m].
    length : float
        Length over which it opens [m], > 0.
    """

    profile: Profile
    start: float = 0.0
    length: float = 5.0

    kind: ClassVar[str] = "fade-in"
    _units: ClassVar[dict[str, str]] = {"start": "m", "length": "m"}

    def __post_init__(self) -> None:
        if not isinstance(self.profile, Profile):
            raise BadInput(f"{self.kind}.profile: must be a Profile, got {self.profile!r}")
        finite_number(f"{self.kind}.start", self.start, "m")
        positive_number(f"{self.kind}.length", self.length, "m")

    @property
    def smoothness(self) -> Smoothness:
        return min(self.profile.smoothness, Smoothness.C2)

    @property
    def breakpoints(self) -> tuple[float, ...]:
        inner = (b for b in self.profile.breakpoints if b > self.start)
        return (self.start, self.start + self.length, *inner)

    @property
    def seed(self) -> int | None:
        return self.profile.seed

    def with_seed(self, seed: int) -> FadeIn:
        return dataclasses.replace(self, profile=self.profile.with_seed(seed))

    def describe(self) -> str:
        end = self.start + self.length
        return f"{self.profile.describe()} faded in over {self.start:g} .. {end:g} m"

    def evaluate(self, s) -> ProfileSample:
        s = np.asarray(s, dtype=float)
        w = ramp(s, self.start, self.length, 1.0)
        on = s > self.start
        z, dz, ddz = (np.zeros(s.shape) for _ in range(3))
        # one wheel (column) at a time: its distances stay an evenly spaced run, which a
        # random road evaluates fastest (``IsoRandomRoad.evaluate``)
        for where in ([np.s_[:, j] for j in range(s.shape[1])] if s.ndim == 2 else [...]):
            mask = on[where]
            inner = self.profile.evaluate(s[where][mask])
            won, dwon, ddwon = w.z[where][mask], w.dz[where][mask], w.ddz[where][mask]
            z[where][mask] = won * inner.z
            dz[where][mask] = dwon * inner.z + won * inner.dz
            ddz[where][mask] = ddwon * inner.z + 2.0 * dwon * inner.dz + won * inner.ddz
        return ProfileSample(z, dz, ddz)


# -- the road under a moving vehicle --------------------------------------------------------
def wheel_lags(model: Model) -> np.ndarray:
    """How far each input's wheel runs behind the leading one along the road [m]: its delay
    at speed v is ``lag / v`` (``excitation``; the spectra's summed transfer uses the same)."""
    x = np.array([float(model.evaluate(i.x, model.values)) for i in model.inputs])
    return x - x.min()


def excitation(profile: Profile, model: Model, speed: float, *,
               start_offset: float = 0.0) -> Excitation:
    """The road input of every wheel of ``model`` driving over ``profile`` at ``speed``.

    The leading wheel (smallest ``x``) is at ``s = start_offset + v t``; wheel ``k`` at ``x_k``
    is at ``s_k = start_offset + v t - (x_k - x_lead)``, so it sees the same road delayed by
    ``(x_k - x_lead) / v``: ``u_k = z(s_k)``, ``u_k' = v z'(s_k)``, ``u_k'' = v^2 z''(s_k)``.

    Parameters
    ----------
    profile : Profile
        The road.
    model : Model
        The vehicle; its inputs' ``x`` expressions [m] (positive rearwards) place the wheels.
    speed : float
        Forward speed v [m/s], finite and > 0.
    start_offset : float
        Distance along the road of the leading wheel at t = 0 [m].

    Returns
    -------
    Excitation
        Inputs in the model's order; arrays of shape (nt, m).

    Raises
    ------
    BadInput
        For a speed that is not finite and positive, a non-finite offset, or a model without
        road inputs.
    """
    v = positive_number("speed", speed, "m/s")
    offset = finite_number("start_offset", start_offset, "m")
    if not isinstance(profile, Profile):
        raise BadInput(f"profile: must be a road Profile, got {profile!r}")
    if not model.inputs:
        raise BadInput(f"model {model.name}: has no road input to excite")
    lag = wheel_lags(model)
    loads = load_histories(model)

    def function(t: np.ndarray) -> InputSample:
        p = profile.evaluate(offset + v * t[:, None] - lag[None, :])
        return InputSample(p.z, v * p.dz, v * v * p.ddz, loads(t) if model.loads else None)

    return Excitation(model.input_names, function, f"{profile.describe()} at {v:g} m/s",
                      tuple(ld.name for ld in model.loads))


def load_histories(model: Model):
    """``w(t)`` of every load of ``model``: a function of times [s], shape (nt,), to (nt, nl).

    A load without a time function contributes zeros. A time function that is not finite at
    some sample (``1/t`` at 0) raises ``BadInput`` naming the load and the time.
    """
    functions = [(ld.name, model.time_function(ld)) for ld in model.loads]

    def histories(t: np.ndarray) -> np.ndarray:
        w = np.zeros((len(t), len(functions)))
        for j, (name, function) in enumerate(functions):
            if function is None:
                continue
            w[:, j] = np.broadcast_to(function.samples({"t": t, "pi": np.pi}), t.shape)
            bad = ~np.isfinite(w[:, j])
            if bad.any():
                raise BadInput(f"{model.origin}: loads.{name}.time: {function.text!r} is not "
                               f"finite at t = {t[bad][0]:g} s")
        return w

    return histories
