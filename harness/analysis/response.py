"""A time response in the paper's coordinates on a time grid, as every source returns it."""

from __future__ import annotations

import dataclasses

import numpy as np

from harness.arrays import frozen
from harness.errors import BadInput, positive_number

__all__ = ["MAX_STEPS", "Response", "step_count"]

#: The most steps one response may have: a response holds about 2 (n + m) floats per step
#: (states, inputs, accelerations), so 2e6 steps of a 9-DOF vehicle are about 0.5 GB; a
#: request for more (``--dt 1e-12`` asked for 3e12 steps, 21.8 TiB) is bad input, said before
#: any memory is taken.
MAX_STEPS = 2_000_000


def step_count(where: str, t_end: float, dt: float) -> int:
    """The number of steps of ``dt`` [s] up to ``t_end`` [s], ``round(t_end / dt)``.

    Raises
    ------
    BadInput
        Naming ``where``, unless both are finite and > 0, ``dt <= t_end`` and the count is at
        most ``MAX_STEPS``.
    """
    t_end = positive_number(f"{where}: t_end", t_end, "s")
    dt = positive_number(f"{where}: dt", dt, "s")
    if dt > t_end:
        raise BadInput(f"{where}: dt = {dt:g} s is longer than the duration t_end = {t_end:g} s")
    steps = round(t_end / dt)
    if steps > MAX_STEPS:
        raise BadInput(f"{where}: t_end / dt = {t_end:g} s / {dt:g} s is {steps:.3g} steps, "
                       f"more than MAX_STEPS = {MAX_STEPS:,}")
    return steps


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
