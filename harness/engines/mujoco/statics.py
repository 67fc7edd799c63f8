"""The static equilibrium MuJoCo's own dynamics reach from given free lengths.

When a description gives its springs' free lengths (``Element.free_length``), each tendon's
``springlength`` is that free length and the described pose is no equilibrium. ``equilibrium``
finds the one MuJoCo's model has: Newton's method on the generalized force that holds a pose at
rest, ``mj_inverse`` at ``qvel = qacc = 0`` (gravity minus the tendons' spring forces) on the
vehicle's degrees of freedom, the roads held at 0, with its Jacobian by central differences of
the same ``mj_inverse`` (``harness.engines.newton``). No value of
the exact reference is used. The coordinate map then measures from that pose
(``CoordinateMap.qpos0``; the model's own ``qpos0`` stays the described pose, since MuJoCo
places its bodies at ``qpos - qpos0``), and every simulation starts there at rest.
"""

from __future__ import annotations

import mujoco
import numpy as np

from harness.engines import newton
from harness.engines.mujoco.coordinates import CoordinateMap

__all__ = ["equilibrium"]


def _holding_force(m: mujoco.MjModel, d: mujoco.MjData, cmap: CoordinateMap,
                   qpos: np.ndarray) -> np.ndarray:
    """The generalized force [N, N m] on the vehicle's dofs that holds ``qpos`` at rest."""
    d.qpos[:], d.qvel[:], d.qacc[:] = qpos, 0.0, 0.0
    mujoco.mj_inverse(m, d)
    return d.qfrc_inverse[cmap.dof].copy()


def equilibrium(m: mujoco.MjModel, cmap: CoordinateMap, origin: str) -> np.ndarray:
    """``qpos`` [m, rad] of the model's static equilibrium, reached by Newton from ``qpos0``
    (the described pose; the roads stay there).

    Raises
    ------
    BadInput
        One line, if Newton does not reach ``newton.EQUILIBRIUM_RTOL`` of the weight, or
        reaches a pose whose stiffness (d(qfrc_inverse)/dq) is not positive definite.
    """
    d = mujoco.MjData(m)
    d.qpos[:], d.qvel[:] = m.qpos0, 0.0
    mujoco.mj_forward(m, d)
    weight = float(np.max(np.abs(d.qfrc_bias[cmap.dof]), initial=0.0))
    return newton.equilibrium(lambda qpos: _holding_force(m, d, cmap, qpos),
                              np.array(m.qpos0), cmap.qpos, weight, f"mujoco: {origin}")
