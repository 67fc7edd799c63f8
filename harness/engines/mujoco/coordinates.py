"""The one mapping between MuJoCo's joints and the paper's coordinates.

Each paper coordinate (and each road input) is one MuJoCo joint, a slide [m] or a hinge [rad],
with a sign: ``paper = sign * (qpos - qpos0)``; velocities, accelerations and generalized forces
map with the same permutation and signs. The mapping is written down once, as ``Axis`` rows,
by whoever builds the model, and resolved to addresses in the compiled model here.
"""

from __future__ import annotations

import dataclasses

import mujoco
import numpy as np

from harness.arrays import frozen
from harness.engines.axis import Axis
from harness.errors import BadInput

__all__ = ["Axis", "CoordinateMap"]


_SCALAR_JOINTS = (int(mujoco.mjtJoint.mjJNT_SLIDE), int(mujoco.mjtJoint.mjJNT_HINGE))


@dataclasses.dataclass(frozen=True)
class CoordinateMap:
    """The axes of the coordinates and the inputs resolved to addresses in one compiled model.

    Parameters
    ----------
    qpos, dof : ndarray of int, shape (n,)
        Addresses of the paper's coordinates in ``qpos`` and in ``qvel`` / ``qacc`` / forces.
    sign : ndarray, shape (n,)
        Their signs.
    road_qpos, road_dof : ndarray of int, shape (m,)
        Addresses of the road inputs.
    road_sign : ndarray, shape (m,)
        Their signs.
    qpos0 : ndarray, shape (nq,)
        The reference pose (the static equilibrium) [m, rad]: the model's ``qpos0`` (the
        described pose), or the equilibrium MuJoCo reaches from given free lengths.
    """

    qpos: np.ndarray
    dof: np.ndarray
    sign: np.ndarray
    road_qpos: np.ndarray
    road_dof: np.ndarray
    road_sign: np.ndarray
    qpos0: np.ndarray

    def __post_init__(self) -> None:
        for field in ("qpos", "dof", "road_qpos", "road_dof"):
            object.__setattr__(self, field, frozen(getattr(self, field), dtype=int))
        for field in ("sign", "road_sign", "qpos0"):
            object.__setattr__(self, field, frozen(getattr(self, field)))

    @classmethod
    def of(cls, m: mujoco.MjModel, coordinates: tuple[Axis, ...],
           inputs: tuple[Axis, ...], *, rest: np.ndarray | None = None) -> CoordinateMap:
        """Resolve the axes in ``m``; ``rest`` [m, rad], shape (nq,), is the reference pose
        when it is not the model's ``qpos0`` (the equilibrium of given free lengths).

        Raises
        ------
        BadInput
            If a joint of the mapping is missing or is not a slide or hinge.
        """
        def resolve(axes: tuple[Axis, ...]):
            qpos, dof = [], []
            for axis in axes:
                jid = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_JOINT, axis.joint)
                if jid < 0:
                    raise BadInput(f"mujoco: no joint {axis.joint!r} for {axis.paper}")
                if int(m.jnt_type[jid]) not in _SCALAR_JOINTS:
                    raise BadInput(f"mujoco: joint {axis.joint!r} for {axis.paper} "
                                   "must be a slide or a hinge")
                qpos.append(m.jnt_qposadr[jid])
                dof.append(m.jnt_dofadr[jid])
            return np.array(qpos, dtype=int), np.array(dof, dtype=int), \
                np.array([a.sign for a in axes], dtype=float)

        q, v, s = resolve(coordinates)
        rq, rv, rs = resolve(inputs)
        return cls(q, v, s, rq, rv, rs, np.array(m.qpos0 if rest is None else rest))

    def q(self, qpos: np.ndarray) -> np.ndarray:
        """Paper coordinates [m, rad] from ``qpos`` of shape (..., nq)."""
        return self.sign * (qpos[..., self.qpos] - self.qpos0[self.qpos])

    def u(self, qpos: np.ndarray) -> np.ndarray:
        """Road coordinates [m] from ``qpos`` of shape (..., nq)."""
        return self.road_sign * (qpos[..., self.road_qpos] - self.qpos0[self.road_qpos])

    def v(self, vector: np.ndarray) -> np.ndarray:
        """Paper components of a velocity, acceleration or generalized force of shape (..., nv)."""
        return self.sign * vector[..., self.dof]

    def ud(self, qvel: np.ndarray) -> np.ndarray:
        """Road rates [m/s] from ``qvel`` of shape (..., nv)."""
        return self.road_sign * qvel[..., self.road_dof]

    def qpos_of(self, q: np.ndarray, u: np.ndarray) -> np.ndarray:
        """``qpos`` [m, rad] for paper coordinates ``q`` (n,) and road coordinates ``u`` (m,)."""
        qpos = np.array(self.qpos0)
        qpos[self.qpos] += self.sign * np.asarray(q, dtype=float)
        qpos[self.road_qpos] += self.road_sign * np.asarray(u, dtype=float)
        return qpos
