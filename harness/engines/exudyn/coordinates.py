"""The one mapping between Exudyn's ODE2 coordinates and the paper's.

Exudyn's x points forwards and its rotation is counter-clockwise, so a positive rotation lifts
the front (at x = +b1); the paper's pitch q4 lifts the rear: q4 = -rotation. With ``P``
(n x nODE2) and ``R`` (m x nODE2) the signed selections (``q = P x``, ``u = R x``), the paper's
matrices are ``M = P M_e P^T``, ``K = P D_e P^T``, ``S = P K_e P^T``, ``G = -P D_e R^T`` and
``H = -P K_e R^T`` in Exudyn's letters (K_e stiffness, D_e damping).
"""

from __future__ import annotations

import dataclasses

import numpy as np

__all__ = ["COORDINATE_MAP", "COORDINATES", "INPUTS", "CoordinateMap", "coordinate_map"]

#: The one mapping: paper coordinate -> (node of ``HalfCarSystem``, node coordinate, sign).
COORDINATE_MAP = {
    "q1": ("front_axle", 1, 1.0),
    "q2": ("rear_axle", 1, 1.0),
    "q3": ("body", 1, 1.0),
    "q4": ("body", 2, -1.0),
    "u1": ("road_front", 1, 1.0),
    "u2": ("road_rear", 1, 1.0),
}
COORDINATES = ("q1", "q2", "q3", "q4")
INPUTS = ("u1", "u2")


@dataclasses.dataclass(frozen=True)
class CoordinateMap:
    """``COORDINATE_MAP`` resolved to Exudyn's ODE2 indices of one assembled system.

    Parameters
    ----------
    size : int
        Number of Exudyn ODE2 coordinates.
    q_index, u_index : tuple of int
        The ODE2 index of each paper coordinate and input.
    q_sign, u_sign : tuple of float
        The sign relating them: ``q_i = q_sign[i] * x[q_index[i]]``.
    """

    size: int
    q_index: tuple[int, ...]
    q_sign: tuple[float, ...]
    u_index: tuple[int, ...]
    u_sign: tuple[float, ...]

    @property
    def P(self) -> np.ndarray:  # noqa: N802 (the matrix's name)
        """Selection ``q = P x``, shape (n, size)."""
        return _selection(self.size, self.q_index, self.q_sign)

    @property
    def R(self) -> np.ndarray:  # noqa: N802
        """Selection ``u = R x``, shape (m, size)."""
        return _selection(self.size, self.u_index, self.u_sign)

    def to_exudyn(self, q: np.ndarray, u: np.ndarray | None = None) -> np.ndarray:
        """Exudyn ODE2 vector (size,) of paper coordinates ``q`` (n,) and inputs ``u`` (m,)."""
        x = self.P.T @ np.asarray(q, dtype=float)
        return x if u is None else x + self.R.T @ np.asarray(u, dtype=float)


def _selection(size: int, index: tuple[int, ...], sign: tuple[float, ...]) -> np.ndarray:
    out = np.zeros((len(index), size))
    out[np.arange(len(index)), index] = sign
    return out


def coordinate_map(system) -> CoordinateMap:
    """Resolve ``COORDINATE_MAP`` on an assembled ``HalfCarSystem``."""
    def entry(name: str) -> tuple[int, float]:
        node, coordinate, sign = COORDINATE_MAP[name]
        ltg = system.mbs.systemData.GetNodeLTGODE2(getattr(system, node))
        return int(ltg[coordinate]), sign

    q = [entry(name) for name in COORDINATES]
    u = [entry(name) for name in INPUTS]
    return CoordinateMap(system.mbs.systemData.ODE2Size(), tuple(i for i, _ in q),
                         tuple(s for _, s in q), tuple(i for i, _ in u), tuple(s for _, s in u))
