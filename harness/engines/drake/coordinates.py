"""The one mapping between Drake's joints and the paper's coordinates: a permutation and signs.

Every paper coordinate (a free coordinate ``q_i`` or a road input ``u_j``) is one single-DOF
Drake joint: ``paper = sign * drake``, the same for positions, velocities, accelerations and
generalized forces. Drake orders its continuous state as ``x = [q; v]`` by each joint's
``position_start`` and ``velocity_start``; ``CoordinateMap`` holds those addresses in the
paper's order, so that every reordering and every sign of the adapter happens here only.

The vehicle faces Drake's +x (the paper's x, positive rearwards, is Drake's -x), heave slides
along +z and pitch turns about +y: a positive angle about +y moves a point at Drake
``(x_d, 0, 0)`` by ``-x_d sin(theta)`` = ``x sin(theta)`` vertically, which raises the rear
(the paper's positive pitch), so every sign is +1 by construction. The unit-displacement tests
(``tests/engines/test_drake_matrices.py``) check each of them on the points' positions, not on this
reasoning.
"""

from __future__ import annotations

import dataclasses

import numpy as np

from harness.arrays import frozen
from harness.engines.axis import Axis

__all__ = ["Axis", "CoordinateMap"]


@dataclasses.dataclass(frozen=True)
class CoordinateMap:
    """The axes resolved to addresses in one finalised ``MultibodyPlant``.

    Parameters
    ----------
    coordinates, inputs : tuple of Axis
        The free coordinates and the road inputs, in the description's order.
    q, v : ndarray of int, shape (n,)
        Addresses of the free coordinates in Drake's positions and velocities.
    sign : ndarray, shape (n,)
        Their signs [-].
    road_q, road_v : ndarray of int, shape (m,)
        Addresses of the road inputs.
    road_sign : ndarray, shape (m,)
        Their signs [-].
    nq : int
        Number of Drake positions (= velocities here: every joint has one DOF).
    origin : ndarray, shape (nq,), optional
        The Drake positions of the reference pose [m, rad], which the paper's coordinates
        are measured from: zero (the described pose) unless the description gives its free
        lengths, whose equilibrium it is then.
    """

    coordinates: tuple[Axis, ...]
    inputs: tuple[Axis, ...]
    q: np.ndarray
    v: np.ndarray
    sign: np.ndarray
    road_q: np.ndarray
    road_v: np.ndarray
    road_sign: np.ndarray
    nq: int
    origin: np.ndarray | None = None

    def __post_init__(self) -> None:
        object.__setattr__(self, "origin", frozen(
            np.zeros(self.nq) if self.origin is None else self.origin))
        for name in ("q", "v", "road_q", "road_v"):
            object.__setattr__(self, name, frozen(getattr(self, name), dtype=int))
        for name in ("sign", "road_sign"):
            object.__setattr__(self, name, frozen(getattr(self, name)))

    @classmethod
    def of(cls, plant, coordinates: tuple[Axis, ...], inputs: tuple[Axis, ...], *,
           origin: np.ndarray | None = None) -> CoordinateMap:
        """Resolve ``coordinates`` and ``inputs`` in ``plant`` (finalised); ``origin``: the
        reference pose's Drake positions [m, rad] (default zero)."""
        def resolve(axes):
            joints = [plant.GetJointByName(a.joint) for a in axes]
            return (np.array([j.position_start() for j in joints], dtype=int),
                    np.array([j.velocity_start() for j in joints], dtype=int),
                    np.array([a.sign for a in axes], dtype=float))

        q, v, s = resolve(coordinates)
        rq, rv, rs = resolve(inputs)
        if plant.num_positions() != plant.num_velocities() or not (
                np.array_equal(q, v) and np.array_equal(rq, rv)):
            raise ValueError("drake: every joint of the vehicle must have one position and "
                             "one velocity at the same address")
        return cls(tuple(coordinates), tuple(inputs), q, v, s, rq, rv, rs, plant.num_positions(),
                   origin)

    # -- from Drake to the paper ------------------------------------------------------------
    def paper_q(self, positions: np.ndarray) -> np.ndarray:
        """Free coordinates [m, rad] from Drake positions of shape (..., nq), measured from
        the reference pose ``origin``."""
        return self.sign * (positions[..., self.q] - self.origin[self.q])

    def paper_v(self, vector: np.ndarray) -> np.ndarray:
        """Free components of a velocity, acceleration or force of shape (..., nv)."""
        return self.sign * vector[..., self.v]

    def paper_u(self, positions: np.ndarray) -> np.ndarray:
        """Road inputs [m] from Drake positions of shape (..., nq)."""
        return self.road_sign * (positions[..., self.road_q] - self.origin[self.road_q])

    def paper_ud(self, velocities: np.ndarray) -> np.ndarray:
        """Road rates [m/s] (or accelerations) from Drake velocities of shape (..., nv)."""
        return self.road_sign * velocities[..., self.road_v]

    # -- from the paper to Drake ------------------------------------------------------------
    def positions(self, q, u=None) -> np.ndarray:
        """Drake positions (nq,) for free coordinates ``q`` (n,) and road inputs ``u`` (m,),
        measured from the reference pose ``origin``."""
        return self.origin + self._vector(q, u)

    def _vector(self, q, u=None) -> np.ndarray:
        out = np.zeros(self.nq)
        out[self.q] = self.sign * np.asarray(q, dtype=float)
        if u is not None:
            out[self.road_q] = self.road_sign * np.asarray(u, dtype=float)
        return out

    def velocities(self, qd, ud=None) -> np.ndarray:
        """Drake velocities (nv,) for rates ``qd`` (n,) [m/s, rad/s] and ``ud`` (m,) [m/s]."""
        return self._vector(qd, ud)

    def block(self, matrix: np.ndarray, rows: str, cols: str) -> np.ndarray:
        """A block of a Drake (nv, nv) matrix in paper coordinates and signs.

        ``rows`` and ``cols`` are ``"q"`` (free coordinates) or ``"u"`` (road inputs).
        """
        index = {"q": (self.v, self.sign), "u": (self.road_v, self.road_sign)}
        (ri, rs), (ci, cs) = index[rows], index[cols]
        return np.outer(rs, cs) * matrix[np.ix_(ri, ci)]
