"""The one mapping between Exudyn's ODE2 coordinates and the paper's, built with the model.

Exudyn's x points forwards (x_exudyn = -x_paper) and its rotations are counter-clockwise, so a
positive rotation lifts the points ahead of a body's node; the paper's pitch lifts the points
behind the reference point: pitch = -rotation. A rigid body's node sits at its centre of mass,
``cg`` behind the reference point whose heave is the paper's coordinate, so
``heave = y + cg * rotation`` and, the other way, ``y = heave + cg * pitch``.

The map is linear: ``x = T q + Tu u`` (paper to Exudyn, shape (size, n) and (size, m)) and
``q = P x``, ``u = R x`` (Exudyn to paper), with ``P T = I``. The paper's matrices are then
``M = T' M_e T``, ``K = T' D_e T``, ``S = T' K_e T``, ``G = -T' D_e Tu``, ``H = -T' K_e Tu``
in Exudyn's letters (K_e stiffness, D_e damping): the road terms move to the right-hand side.
"""

from __future__ import annotations

import dataclasses

import numpy as np

from harness.arrays import frozen

__all__ = ["CoordinateMap", "Entry"]


@dataclasses.dataclass(frozen=True)
class Entry:
    """One coefficient of the map: ``factor`` times coordinate ``coordinate`` of ``node``.

    Parameters
    ----------
    node : object
        The Exudyn node (an ``exudyn.NodeIndex``).
    coordinate : int
        The node's ODE2 coordinate (0 x, 1 y, 2 rotation).
    column : int
        The paper coordinate or input it belongs to.
    factor : float
        [-] or [m] (a centre-of-mass offset times a rotation).
    """

    node: object
    coordinate: int
    column: int
    factor: float


@dataclasses.dataclass(frozen=True)
class CoordinateMap:
    """The map resolved to Exudyn's ODE2 indices of one assembled system.

    Parameters
    ----------
    T, Tu : ndarray, shape (size, n), (size, m)
        Exudyn coordinates of a unit paper coordinate and of a unit road input.
    P, R : ndarray, shape (n, size), (m, size)
        The paper coordinates and inputs of an Exudyn state.
    """

    T: np.ndarray  # noqa: N815 (the matrices' names)
    Tu: np.ndarray  # noqa: N815
    P: np.ndarray  # noqa: N815
    R: np.ndarray  # noqa: N815

    def __post_init__(self) -> None:
        for name in ("T", "Tu", "P", "R"):
            object.__setattr__(self, name, frozen(getattr(self, name)))

    @classmethod
    def of(cls, mbs, n: int, m: int, *, to_exudyn: list[Entry], to_exudyn_u: list[Entry],
           to_paper: list[Entry], to_paper_u: list[Entry]) -> CoordinateMap:
        """Resolve the entries on the assembled system ``mbs`` (n coordinates, m inputs)."""
        size = mbs.systemData.ODE2Size()

        def fill(shape, entries, transpose: bool):
            out = np.zeros(shape)
            for e in entries:
                index = int(mbs.systemData.GetNodeLTGODE2(e.node)[e.coordinate])
                out[(e.column, index) if transpose else (index, e.column)] += e.factor
            return out

        return cls(fill((size, n), to_exudyn, False), fill((size, m), to_exudyn_u, False),
                   fill((n, size), to_paper, True), fill((m, size), to_paper_u, True))

    @property
    def size(self) -> int:
        """Number of Exudyn ODE2 coordinates."""
        return self.T.shape[0]

    @property
    def vehicle_indices(self) -> tuple[int, ...]:
        """The ODE2 coordinates the paper's coordinates move."""
        return tuple(int(i) for i in np.flatnonzero(np.any(self.T != 0.0, axis=1)))

    def to_exudyn(self, q: np.ndarray, u: np.ndarray | None = None) -> np.ndarray:
        """Exudyn ODE2 vector (size,) of paper coordinates ``q`` (n,) and inputs ``u`` (m,)."""
        x = self.T @ np.asarray(q, dtype=float)
        return x if u is None else x + self.Tu @ np.asarray(u, dtype=float)
