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

__all__ = ["MATRIX_NAMES", "Matrices", "SymbolicMatrices"]

#: The paper's letters: M inertia, K damping, S stiffness (free coordinates); G damping and
#: H stiffness of the constraint coordinates (right-hand side).
MATRIX_NAMES = ("M", "K", "S", "G", "H")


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

    def __post_init__(self) -> None:
        n, m = len(self.coordinates), len(self.inputs)
        for name in MATRIX_NAMES:
            value = frozen(getattr(self, name))
            object.__setattr__(self, name, value)
            want = (n, n) if name in "MKS" else (n, m)
            if value.shape != want:
                raise ValueError(
                    f"matrix {name} of {self.source} must be {want}, got {value.shape}")

    def matrix(self, name: str) -> np.ndarray:
        """One of ``MATRIX_NAMES`` by its letter."""
        return getattr(self, name)

    def to_json(self) -> dict:
        """The JSON form: source, coordinates, inputs, parameters, matrices (rows as lists)."""
        return {
            "source": self.source,
            "coordinates": list(self.coordinates),
            "inputs": list(self.inputs),
            "parameters": dict(self.parameters),
            "matrices": {name: self.matrix(name).tolist() for name in MATRIX_NAMES},
        }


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
