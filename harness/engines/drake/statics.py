"""The static equilibrium Drake's own plant reaches from given free lengths.

With the springs' free lengths given (``Element.free_length``), each ``LinearSpringDamper`` has
that free length and the described pose is no equilibrium. ``equilibrium`` finds the plant's:
Newton's method on the generalized force that holds a pose at rest, Drake's inverse dynamics at
``v = v' = 0`` under its force elements' forces (``CalcForceElementsContribution``: the
springs' spatial forces on the bodies and gravity's), on the vehicle's velocities, the roads
held at 0, with its Jacobian by central differences of the same force
(``harness.engines.newton``). No value of the exact reference is used; the coordinate map then
measures from the pose found (``CoordinateMap.origin``).
"""

from __future__ import annotations

import numpy as np
from pydrake.multibody.tree import MultibodyForces

from harness.engines import newton

from .coordinates import CoordinateMap

__all__ = ["equilibrium"]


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
        One line, if Newton does not reach ``newton.EQUILIBRIUM_RTOL`` of the weight, or
        reaches a pose whose stiffness (the holding force's Jacobian) is not positive definite.
    """
    context = plant.CreateDefaultContext()
    positions = np.zeros(plant.num_positions())
    plant.SetPositions(context, positions)
    weight = float(np.max(np.abs(plant.CalcGravityGeneralizedForces(context)[cmap.v]),
                          initial=0.0))
    return newton.equilibrium(lambda q: _holding_force(plant, context, q, cmap), positions,
                              cmap.q, weight, f"drake: {description}")
