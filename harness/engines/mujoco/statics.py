"""The static equilibrium MuJoCo's own dynamics reach from given free lengths.

When a description gives its springs' free lengths (``Element.free_length``), each tendon's
``springlength`` is that free length and the described pose is no equilibrium. ``equilibrium``
finds the one MuJoCo's model has: Newton's method on the generalized force that holds a pose at
rest, ``mj_inverse`` at ``qvel = qacc = 0`` (gravity minus the tendons' spring forces) on the
vehicle's degrees of freedom, the roads held at 0, with its Jacobian by central differences of
the same ``mj_inverse`` (the step and its representable form of ``linearise``). No value of
the exact reference is used. The coordinate map then measures from that pose
(``CoordinateMap.qpos0``; the model's own ``qpos0`` stays the described pose, since MuJoCo
places its bodies at ``qpos - qpos0``), and every simulation starts there at rest.
"""

from __future__ import annotations

import mujoco
import numpy as np

from harness.engines.mujoco.coordinates import CoordinateMap
from harness.errors import BadInput

__all__ = ["EQUILIBRIUM_ITERATIONS", "EQUILIBRIUM_RTOL", "EQUILIBRIUM_STEP", "equilibrium"]

#: Newton stops when the generalized force left is below this share of gravity's [-]. Its
#: round-off is ``eps`` times the largest tendon force term ``c L`` (2e5 N/m times 0.3 m on
#: the half car's tyres: 1e-11 N, 2e-15 of its 6.4 kN body weight); 1e-11 leaves a factor
#: 5000 and moves the pose by 1e-11 W / lambda_min(S), 3e-12 m on the half car.
EQUILIBRIUM_RTOL = 1e-11
#: Newton's steps at most: from centimetres of sag, with a Jacobian of relative error ~1e-10,
#: each step gains about ten digits; 4-6 are needed.
EQUILIBRIUM_ITERATIONS = 50
#: Central-difference step of the Jacobian [m, rad], relative to ``max(1, |qpos|)``:
#: ``linearise.FD_STEP``'s choice (truncation and round-off balanced at ~1e-10).
EQUILIBRIUM_STEP = 1e-5


def _holding_force(m: mujoco.MjModel, d: mujoco.MjData, cmap: CoordinateMap,
                   qpos: np.ndarray) -> np.ndarray:
    """The generalized force [N, N m] on the vehicle's dofs that holds ``qpos`` at rest."""
    d.qpos[:], d.qvel[:], d.qacc[:] = qpos, 0.0, 0.0
    mujoco.mj_inverse(m, d)
    return d.qfrc_inverse[cmap.dof].copy()


def _jacobian(m, d, cmap: CoordinateMap, qpos: np.ndarray) -> np.ndarray:
    columns = []
    for address in cmap.qpos:
        h = (qpos[address] + EQUILIBRIUM_STEP * max(1.0, abs(qpos[address]))) - qpos[address]
        plus, minus = qpos.copy(), qpos.copy()
        plus[address] += h
        minus[address] -= h
        columns.append((_holding_force(m, d, cmap, plus)
                        - _holding_force(m, d, cmap, minus)) / (2.0 * h))
    return np.column_stack(columns)


def equilibrium(m: mujoco.MjModel, cmap: CoordinateMap, origin: str) -> np.ndarray:
    """``qpos`` [m, rad] of the model's static equilibrium, reached by Newton from ``qpos0``
    (the described pose; the roads stay there).

    Raises
    ------
    BadInput
        One line, if Newton does not reach ``EQUILIBRIUM_RTOL`` of the weight, or reaches a
        pose whose stiffness (the Jacobian's negative) is not positive definite.
    """
    d = mujoco.MjData(m)
    qpos = np.array(m.qpos0)
    d.qpos[:], d.qvel[:] = qpos, 0.0
    mujoco.mj_forward(m, d)
    scale = max(float(np.max(np.abs(d.qfrc_bias[cmap.dof]), initial=0.0)), 1.0)
    for _ in range(EQUILIBRIUM_ITERATIONS + 1):
        force = _holding_force(m, d, cmap, qpos)
        if not np.all(np.isfinite(force)):
            break
        jacobian = _jacobian(m, d, cmap, qpos)
        if np.max(np.abs(force), initial=0.0) <= EQUILIBRIUM_RTOL * scale:
            stiffness = 0.5 * (jacobian + jacobian.T)  # d(holding force)/dq = S
            lowest = float(np.min(np.linalg.eigvalsh(stiffness)))
            if not lowest > 0.0:
                raise BadInput(f"mujoco: {origin}: the equilibrium of the given free lengths "
                               f"is not stable (stiffness eigenvalue {lowest:.3g})")
            return qpos
        try:
            qpos[cmap.qpos] -= np.linalg.solve(jacobian, force)
        except np.linalg.LinAlgError:
            break
    raise BadInput(f"mujoco: {origin}: no static equilibrium from the given free lengths "
                   f"(Newton did not reach {EQUILIBRIUM_RTOL:g} of the weight in "
                   f"{EQUILIBRIUM_ITERATIONS} steps)")
