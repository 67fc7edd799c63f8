"""What drives a vehicle, as functions of time: u, u' and u'' for every input coordinate (the road)
and the time history w of every load (``f(t) = F w(t)``)."""

from __future__ import annotations

import dataclasses
from collections.abc import Callable

import numpy as np

__all__ = ["Excitation", "InputSample"]


@dataclasses.dataclass(frozen=True)
class InputSample:
    """Road inputs at a set of times.

    Parameters
    ----------
    u, ud, udd : ndarray, shape (nt, m)
        Displacement [m], rate [m/s] and its rate [m/s^2] of each input coordinate.
    w : ndarray, shape (nt, n_loads), optional
        The time history of each load [-] (None: no load acts).
    """

    u: np.ndarray
    ud: np.ndarray
    udd: np.ndarray
    w: np.ndarray | None = None


@dataclasses.dataclass(frozen=True)
class Excitation:
    """A road input for every input coordinate, exact at any time.

    Parameters
    ----------
    inputs : tuple of str
        The input coordinates it drives, in order (``u1, u2``).
    function : callable
        ``function(t) -> InputSample`` for ``t`` an array of times [s], shape (nt,); every
        array of the sample has shape (nt, m).
    description : str
        What it is (profile, speed), for reports.
    loads : tuple of str
        The loads whose time histories ``w`` the samples carry, in order (none by default).
    """

    inputs: tuple[str, ...]
    function: Callable[[np.ndarray], InputSample]
    description: str = ""
    loads: tuple[str, ...] = ()

    def __call__(self, t) -> InputSample:
        """Evaluate at times ``t`` [s] (scalar or array); arrays of shape (nt, m)."""
        t = np.atleast_1d(np.asarray(t, dtype=float))
        sample = self.function(t)
        m = len(self.inputs)
        for name in ("u", "ud", "udd"):
            if np.shape(getattr(sample, name)) != (len(t), m):
                raise ValueError(f"excitation {self.description!r}: {name} must be "
                                 f"{(len(t), m)}, got {np.shape(getattr(sample, name))}")
        if self.loads and np.shape(sample.w) != (len(t), len(self.loads)):
            raise ValueError(f"excitation {self.description!r}: w must be "
                             f"{(len(t), len(self.loads))}, got {np.shape(sample.w)}")
        return sample

    @classmethod
    def zero(cls, inputs: tuple[str, ...]) -> Excitation:
        """No road input at all (the vehicle stays at rest)."""
        def function(t: np.ndarray) -> InputSample:
            z = np.zeros((len(t), len(inputs)))
            return InputSample(z, z.copy(), z.copy())
        return cls(tuple(inputs), function, "zero")
