"""The static equilibrium Drake's own plant reaches from given free lengths.

With the springs' free lengths given (``Element.free_length``), each ``LinearSpringDamper``
has that free length and the described pose is no equilibrium. ``equilibrium`` finds the
plant's: Newton's method on the generalized force that holds a pose at rest, Drake's inverse
dynamics at ``v = v' = 0`` under its force elements' forces (``CalcForceElementsContribution``:
the springs' spatial forces on the bodies and gravity's), on the vehicle's velocities, the
roads held at 0, with its Jacobian by central differences of the same force. No value of the
exact reference is used; the coordinate map then measures from the pose found
(``CoordinateMap.origin``).
"""

from __future__ import annotations

import numpy as np
from pydrake.multibody.tree import MultibodyForces

from harness.errors import BadInput

from .coordinates import CoordinateMap

__all__ = ["EQUILIBRIUM_ITERATIONS", "EQUILIBRIUM_RTOL", "EQUILIBRIUM_STEP", "equilibrium"]

#: Newton stops when the generalized force left is below this share of gravity's [-]: its
#: round-off is ``eps`` times the largest spring force term ``c L`` (1e-11 N on the half
#: car's tyres, 2e-15 of its body weight); 1e-11 leaves a factor 5000 and moves the pose by
#: 1e-11 W / lambda_min(S), 3e-12 m on the half car.
EQUILIBRIUM_RTOL = 1e-11
#: Newton's steps at most (4-6 are needed from centimetres of sag).
EQUILIBRIUM_ITERATIONS = 50
#: Central-difference step of the Jacobian [m, rad], relative to ``max(1, |q|)``: truncation
#: (sin and cos of the pitch, ~h^2) and round-off (~eps / h) balanced near 1e-10.
EQUILIBRIUM_STEP = 1e-5


def _holding_force(plant, context, positions: np.ndarray, cmap: CoordinateMap) -> np.ndarray:
    """The generalized force [N, N m] on the vehicle's velocities that holds ``positions``
    at rest against gravity and the springs."""
    plant.SetPositions(context, positions)
    plant.SetVelocities(context, np.zeros(plant.num_velocities()))
    forces = MultibodyForces(plant)
    plant.CalcForceElementsContribution(context, forces)
    return plant.CalcInverseDynamics(context, np.zeros(plant.num_velocities()),
                                     forces)[cmap.v]


def equilibrium(plant, cmap: CoordinateMap, description: str) -> np.ndarray:
    """Drake positions [m, rad] of the plant's static equilibrium, reached by Newton from the
    described pose (all positions 0).

    Raises
    ------
    BadInput
        One line, if Newton does not reach ``EQUILIBRIUM_RTOL`` of the weight, or reaches a
        pose whose stiffness (the holding force's Jacobian) is not positive definite.
    """
    context = plant.CreateDefaultContext()
    positions = np.zeros(plant.num_positions())
    plant.SetPositions(context, positions)
    weight = plant.CalcGravityGeneralizedForces(context)[cmap.v]
    scale = max(float(np.max(np.abs(weight), initial=0.0)), 1.0)
    for _ in range(EQUILIBRIUM_ITERATIONS + 1):
        force = _holding_force(plant, context, positions, cmap)
        if not np.all(np.isfinite(force)):
            break
        columns = []
        for address in cmap.q:
            h = (positions[address] + EQUILIBRIUM_STEP * max(1.0, abs(positions[address]))) \
                - positions[address]
            plus, minus = positions.copy(), positions.copy()
            plus[address] += h
            minus[address] -= h
            columns.append((_holding_force(plant, context, plus, cmap)
                            - _holding_force(plant, context, minus, cmap)) / (2.0 * h))
        jacobian = np.column_stack(columns)
        if np.max(np.abs(force), initial=0.0) <= EQUILIBRIUM_RTOL * scale:
            lowest = float(np.min(np.linalg.eigvalsh(0.5 * (jacobian + jacobian.T))))
            if not lowest > 0.0:
                raise BadInput(f"drake: {description}: the equilibrium of the given free "
                               f"lengths is not stable (stiffness eigenvalue {lowest:.3g})")
            return positions
        try:
            positions[cmap.q] -= np.linalg.solve(jacobian, force)
        except np.linalg.LinAlgError:
            break
    raise BadInput(f"drake: {description}: no static equilibrium from the given free lengths "
                   f"(Newton did not reach {EQUILIBRIUM_RTOL:g} of the weight in "
                   f"{EQUILIBRIUM_ITERATIONS} steps)")
