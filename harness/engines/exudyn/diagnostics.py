"""Raw Exudyn quantities the tests check the adapter against: eigenvalues and statics.

Nothing here is judged: the comparisons with the assembler live in the tests.
"""

from __future__ import annotations

import dataclasses

import numpy as np

from harness.arrays import frozen
from harness.engines.exudyn.linearise import Residual
from harness.engines.exudyn.system import (
    STANDARD_GRAVITY,
    build,
    quiet,
    silent_settings,
)
from harness.model.description import Model

__all__ = ["Eigenvalues", "Equilibrium", "eigenvalues", "equilibrium"]


@dataclasses.dataclass(frozen=True)
class Eigenvalues:
    """Eigenvalues of the vehicle with the road held still, from ``ComputeODE2Eigenvalues``.

    The undamped ones come from Exudyn's matrices with the coordinates other than the paper's
    deleted, the damped ones from its projection into the nullspace of the constraints: two
    routes to the same degrees of freedom.

    Parameters
    ----------
    omega_squared : ndarray, shape (n,)
        Undamped ``omega^2`` [rad^2/s^2], ascending.
    damped : ndarray of complex, shape (2n,)
        Eigenvalues of the damped first-order system [1/s], sorted by imaginary part then
        real part.
    """

    omega_squared: np.ndarray
    damped: np.ndarray

    def __post_init__(self) -> None:
        object.__setattr__(self, "omega_squared", frozen(self.omega_squared))
        object.__setattr__(self, "damped", frozen(self.damped, dtype=complex))

    @property
    def frequencies_hz(self) -> np.ndarray:
        """Undamped natural frequencies [Hz]."""
        return np.sqrt(self.omega_squared) / (2.0 * np.pi)


def eigenvalues(model: Model, *, gravity: float = STANDARD_GRAVITY) -> Eigenvalues:
    """Exudyn's eigenvalues of the vehicle, every coordinate but the paper's held fixed.

    Parameters
    ----------
    model : Model
        The vehicle.
    gravity : float, optional
        Gravitational acceleration [m/s^2].
    """
    system = build(model, gravity=gravity)
    cmap = system.cmap
    fixed = [i for i in range(cmap.size) if i not in cmap.vehicle_indices]
    with quiet():
        omega2, _ = system.mbs.ComputeODE2Eigenvalues(
            silent_settings(), constrainedCoordinates=fixed, ignoreAlgebraicEquations=True,
            useAbsoluteValues=False)
        # Exudyn 1.13.6 fails on computeComplexEigenvalues with constrainedCoordinates (its
        # first-order block uses the unreduced size); project into the nullspace of the
        # constraints instead (they hold every horizontal coordinate and the road).
        damped, _ = system.mbs.ComputeODE2Eigenvalues(
            silent_settings(), computeComplexEigenvalues=True, useAbsoluteValues=False)
    damped = np.asarray(damped, dtype=complex)
    order = np.lexsort((damped.real, damped.imag))
    return Eigenvalues(np.sort(np.asarray(omega2, dtype=float)), damped[order])


@dataclasses.dataclass(frozen=True)
class Equilibrium:
    """The state of the Exudyn vehicle at its reference pose, at rest, with gravity.

    Parameters
    ----------
    gravity : float
        Gravitational acceleration [m/s^2].
    force : ndarray, shape (n,)
        Residual generalised forces on the paper's coordinates [N, N m]; 0 in equilibrium.
    qdd : ndarray, shape (n,)
        Accelerations ``M^-1 force`` [m/s^2, rad/s^2]; 0 in equilibrium.
    weight : float
        Total weight of the vehicle [N], the scale of ``force``.
    """

    gravity: float
    force: np.ndarray
    qdd: np.ndarray
    weight: float

    def __post_init__(self) -> None:
        object.__setattr__(self, "force", frozen(self.force))
        object.__setattr__(self, "qdd", frozen(self.qdd))


def equilibrium(model: Model, *, gravity: float = STANDARD_GRAVITY) -> Equilibrium:
    """Residual forces and accelerations of the vehicle at rest in its reference pose."""
    system = build(model, gravity=gravity)
    cmap = system.cmap
    with quiet():
        residual = Residual(system)
        try:
            force = cmap.T.T @ residual(np.zeros(cmap.size), np.zeros(cmap.size))
            mass = residual.mass()
        finally:
            residual.close()
    weight = _weight(model) * system.gravity
    reduced = cmap.T.T @ mass @ cmap.T
    return Equilibrium(system.gravity, force, np.linalg.solve(reduced, force), weight)


def _weight(model: Model) -> float:
    """The vehicle's total mass [kg], from its bodies."""
    return float(sum(model.evaluate(body.mass, model.values) for body in model.bodies))
