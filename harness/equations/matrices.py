"""The matrices of ``M q'' + K q' + S q = G u' + H u + f(t)``: numeric, as every source returns
them, and symbolic (closed form), as the derivations return them."""

from __future__ import annotations

import dataclasses
from collections.abc import Mapping
from typing import TYPE_CHECKING

import numpy as np

from harness.arrays import frozen

if TYPE_CHECKING:
    import sympy

__all__ = ["LOAD_MATRIX", "MATRIX_NAMES", "SINGULAR_INERTIA_RTOL", "Matrices", "SymbolicMatrices",
           "singular_inertia"]

#: The paper's letters: M inertia, K damping, S stiffness (free coordinates); G damping and
#: H stiffness of the constraint coordinates (right-hand side).
MATRIX_NAMES = ("M", "K", "S", "G", "H")
#: The letter of the load matrix: ``f(t) = F w(t)``, one column per load (not every source
#: has it: the engines are compared on ``MATRIX_NAMES``).
LOAD_MATRIX = "F"
#: Relative size below which an eigenvalue of M counts as zero: the model is then singular to
#: working precision (M^-1 carries round-off cond(M) * eps above 1e-6, and the exact response
#: overflows: a mass of 1e-300 kg beside 650 kg). The zoo's masses and inertias span less than
#: 1e3, so any real vehicle is far from it.
SINGULAR_INERTIA_RTOL = 1e-10


@dataclasses.dataclass(frozen=True)
class Matrices:
    """M, K, S (n x n) and G, H (n x m) of one source, in the paper's coordinates and SI units.

    Parameters
    ----------
    source : str
        Who produced them: ``"deformation"``, ``"newton"``, ``"lagrange"``, ``"mujoco"``, ...
    coordinates : tuple of str
        Names of the free coordinates, the row order (``q1..q4`` for the 4-DOF vehicle).
    inputs : tuple of str
        Names of the constraint coordinates, the column order of G and H (``u1, u2``).
    M, K, S : ndarray, shape (n, n)
        Inertia [kg, kg m, kg m^2], damping [N s/m, N s, N m s] and stiffness [N/m, N, N m].
    G, H : ndarray, shape (n, m)
        Damping [N s/m, N s] and stiffness [N/m, N] of the inputs.
    parameters : mapping of str to float
        The parameter values they were computed for.
    loads : tuple of str
        Names of the loads, the column order of F (none if the source does not give F).
    F : ndarray, shape (n, n_loads), optional
        Generalised force [N, N m] of each load per unit of its time history ``w``.
    pose : ndarray, shape (n,), optional
        The static equilibrium they are taken at, in the paper's coordinates measured from
        the described pose [m, rad], as the source found it; None: the described pose (the
        equilibrium unless the description gives its free lengths, and the only pose the
        deformation method knows).
    """

    source: str
    coordinates: tuple[str, ...]
    inputs: tuple[str, ...]
    M: np.ndarray
    K: np.ndarray
    S: np.ndarray
    G: np.ndarray
    H: np.ndarray
    parameters: Mapping[str, float] = dataclasses.field(default_factory=dict)
    loads: tuple[str, ...] = ()
    F: np.ndarray | None = None
    pose: np.ndarray | None = None

    def __post_init__(self) -> None:
        n, m, nl = len(self.coordinates), len(self.inputs), len(self.loads)
        if self.F is None:
            object.__setattr__(self, "F", np.zeros((n, nl)))
        if self.pose is not None:
            object.__setattr__(self, "pose", frozen(self.pose))
            if self.pose.shape != (n,):
                raise ValueError(f"pose of {self.source} must be ({n},), got {self.pose.shape}")
        for name in (*MATRIX_NAMES, LOAD_MATRIX):
            value = frozen(getattr(self, name))
            object.__setattr__(self, name, value)
            want = {"G": (n, m), "H": (n, m), "F": (n, nl)}.get(name, (n, n))
            if value.shape != want:
                raise ValueError(
                    f"matrix {name} of {self.source} must be {want}, got {value.shape}")

    def matrix(self, name: str) -> np.ndarray:
        """One of ``MATRIX_NAMES`` (or ``LOAD_MATRIX``) by its letter."""
        return getattr(self, name)

    def to_json(self) -> dict:
        """The JSON form: source, coordinates, inputs, parameters, matrices (rows as lists).

        With loads, also ``loads`` (their names) and ``F`` among the matrices; with a pose,
        ``pose`` [m, rad].
        """
        out = {
            "source": self.source,
            "coordinates": list(self.coordinates),
            "inputs": list(self.inputs),
            "parameters": dict(self.parameters),
            "matrices": {name: self.matrix(name).tolist() for name in MATRIX_NAMES},
        }
        if self.loads:
            out["loads"] = list(self.loads)
            out["matrices"][LOAD_MATRIX] = self.F.tolist()
        if self.pose is not None:
            out["pose"] = self.pose.tolist()
        return out


@dataclasses.dataclass(frozen=True)
class SymbolicMatrices:
    """The matrices in closed form (sympy), every parameter a symbol."""

    coordinates: tuple[str, ...]
    inputs: tuple[str, ...]
    M: sympy.Matrix
    K: sympy.Matrix
    S: sympy.Matrix
    G: sympy.Matrix
    H: sympy.Matrix
    F: sympy.Matrix

    def matrix(self, name: str) -> sympy.Matrix:
        return getattr(self, name)


def singular_inertia(coordinates: tuple[str, ...], inertia: np.ndarray, *,
                     blocks: list[list[int]] | None = None) -> str | None:
    """What is wrong with an inertia matrix near singular (None if it is not).

    Parameters
    ----------
    coordinates : tuple of str
        Row names.
    inertia : ndarray, shape (n, n)
        M [kg, kg m, kg m^2], symmetric.
    blocks : list of list of int, optional
        Index sets of M's diagonal blocks, when M is known to be block diagonal (one per body):
        the eigenvalues are then the blocks', found in O(n).
    """
    found = []  # (eigenvalue, coordinate index of its eigenvector's largest entry)
    for index in blocks or [list(range(len(coordinates)))]:
        values, vectors = np.linalg.eigh(inertia[np.ix_(index, index)])
        found += [(v, index[int(np.argmax(np.abs(vectors[:, i])))]) for i, v in enumerate(values)]
    smallest, culprit = min(found)
    largest = max(v for v, _ in found)
    if smallest > SINGULAR_INERTIA_RTOL * largest:
        return None
    return (f"the inertia matrix M is singular to working precision (smallest eigenvalue "
            f"{smallest:.3g}, largest {largest:.3g}, ratio below {SINGULAR_INERTIA_RTOL:g}): "
            f"the mass or inertia of {coordinates[culprit]} is out of scale")
