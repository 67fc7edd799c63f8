"""A time response in the paper's coordinates on a time grid, as every source returns it."""

from __future__ import annotations

import dataclasses

import numpy as np

from harness.arrays import frozen

__all__ = ["Response"]


@dataclasses.dataclass(frozen=True)
class Response:
    """The response of one source to one road input.

    All arrays share the time grid ``t``; rows are time steps. Coordinates are measured from
    the static equilibrium (the paper's rest state), in SI units.

    Parameters
    ----------
    source : str
        ``"linear"``, ``"mujoco"``, ``"exudyn"``, ...
    coordinates, inputs : tuple of str
        Column names of ``q`` and of ``u``.
    t : ndarray, shape (nt,)
        Time [s], starting at 0 with a fixed step.
    q, qd, qdd : ndarray, shape (nt, n)
        Free coordinates [m, rad], their velocities [m/s, rad/s] and accelerations
        [m/s^2, rad/s^2].
    u, ud : ndarray, shape (nt, m)
        The prescribed road inputs [m] and their rates [m/s], as the source applied them.
    integrator : str
        What integrated it (``"foh-exact"``, ``"rk4"``, ``"generalized-alpha"``, ...).
    dt : float
        The step the source used [s] (may be finer than the grid of ``t``).
    """

    source: str
    coordinates: tuple[str, ...]
    inputs: tuple[str, ...]
    t: np.ndarray
    q: np.ndarray
    qd: np.ndarray
    qdd: np.ndarray
    u: np.ndarray
    ud: np.ndarray
    integrator: str
    dt: float

    def __post_init__(self) -> None:
        nt, n, m = len(self.t), len(self.coordinates), len(self.inputs)
        for name, cols in (("q", n), ("qd", n), ("qdd", n), ("u", m), ("ud", m)):
            value = frozen(getattr(self, name))
            object.__setattr__(self, name, value)
            if value.shape != (nt, cols):
                raise ValueError(f"{self.source} response: {name} must be {(nt, cols)}, "
                                 f"got {value.shape}")
        object.__setattr__(self, "t", frozen(self.t))

    @property
    def finite(self) -> bool:
        """Whether every value is finite (a diverged engine is not)."""
        return all(np.isfinite(getattr(self, k)).all() for k in ("q", "qd", "qdd"))
