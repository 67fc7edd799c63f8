"""M, K, S, G, H of the Exudyn model about its reference pose, in the paper's coordinates.

Two routes (``LinearisationMethod``): Exudyn's own ``ComputeLinearizedSystem``, and the
deformation method run on the engine (central differences of Exudyn's ODE2 right-hand side
under unit states, with Exudyn's mass matrix). Exudyn's equations are
``M q'' + D q' + K q = f`` in its own letters (K stiffness, D damping); the paper's are
``M q'' + K q' + S q = G u' + H u`` (see ``coordinates`` for the selections P and R).
"""

from __future__ import annotations

import enum

import exudyn as exu
import numpy as np

from harness.engines.exudyn.coordinates import CoordinateMap
from harness.engines.exudyn.system import STANDARD_GRAVITY, build, quiet, silent_settings
from harness.equations.matrices import Matrices
from harness.errors import parse_enum
from harness.model.description import Model

__all__ = ["POSITION_STEP", "VELOCITY_STEP", "LinearisationMethod", "Residual", "matrices"]

SOURCE = "exudyn"
#: Central-difference step in displacements for S and H [m, rad]: truncation (the pitch
#: geometry's sin) ~step^2 / 6 relative, round-off ~1e-16 * preload [N] / step absolute.
POSITION_STEP = 1.0e-5
#: Step in velocities for K and G [m/s, rad/s]: the damper forces are linear in the
#: velocities at a fixed pose (no truncation), so a large step only shrinks round-off.
VELOCITY_STEP = 1.0e-2


class LinearisationMethod(enum.Enum):
    """How the matrices are obtained from Exudyn."""

    #: ``MainSystem.ComputeLinearizedSystem``: Exudyn's own mass matrix and Jacobians.
    EXUDYN = "exudyn-linearized"
    #: The harness's central differences of Exudyn's ODE2 right-hand side (the residual
    #: forces) under unit states, with Exudyn's mass matrix: the deformation method run on the
    #: engine.
    RESIDUAL = "residual-differences"


def matrices(model: Model, *, method: LinearisationMethod | str = LinearisationMethod.EXUDYN,
             gravity: float = STANDARD_GRAVITY) -> Matrices:
    """M, K, S, G, H of the Exudyn vehicle about its reference pose, in paper coordinates.

    Parameters
    ----------
    model : Model
        The vehicle (its parameter values).
    method : LinearisationMethod or str, optional
        ``EXUDYN`` (``ComputeLinearizedSystem``) or ``RESIDUAL`` (central differences of
        Exudyn's residual forces, steps ``POSITION_STEP`` and ``VELOCITY_STEP``).
    gravity : float, optional
        Gravitational acceleration [m/s^2]; the springs are preloaded so that the reference
        pose is the static equilibrium, and the matrices do not depend on it.

    Returns
    -------
    Matrices
        Source ``"exudyn"``; M [kg, kg m^2], K [N s/m ...], S [N/m ...], G, H.

    Raises
    ------
    BadInput
        For a model Exudyn cannot represent, an unknown method or a bad gravity.
    """
    method = parse_enum(LinearisationMethod, method, "exudyn: linearisation method")
    system = build(model, gravity=gravity)
    cmap = system.cmap
    with quiet():
        if method is LinearisationMethod.EXUDYN:
            mass, stiffness, damping = system.mbs.ComputeLinearizedSystem(silent_settings())
            parts = _from_exudyn(cmap, np.asarray(mass), np.asarray(stiffness),
                                 np.asarray(damping))
        else:
            parts = _from_residual(system, cmap)
    return Matrices(SOURCE, model.coordinate_names, model.input_names, parameters=model.values,
                    pose=system.pose, **parts)


def _from_exudyn(cmap: CoordinateMap, mass: np.ndarray, stiffness: np.ndarray,
                 damping: np.ndarray) -> dict[str, np.ndarray]:
    T, Tu = cmap.T, cmap.Tu  # noqa: N806
    return {"M": T.T @ mass @ T, "K": T.T @ damping @ T, "S": T.T @ stiffness @ T,
            "G": -T.T @ damping @ Tu, "H": -T.T @ stiffness @ Tu}


class Residual:
    """Exudyn's ODE2 right-hand side ``f(x, x')`` (``M x'' = f``) at chosen states."""

    def __init__(self, system) -> None:
        self._mbs = system.mbs
        self._settings = silent_settings()
        self._solver = exu.MainSolverImplicitSecondOrder()
        self._solver.InitializeSolver(self._mbs, self._settings)
        self._size = self._solver.GetODE2size()

    def __call__(self, x: np.ndarray, v: np.ndarray) -> np.ndarray:
        current = exu.ConfigurationType.Current
        self._mbs.systemData.SetODE2Coordinates(list(x), current)
        self._mbs.systemData.SetODE2Coordinates_t(list(v), current)
        self._solver.ComputeODE2RHS(self._mbs)
        return np.array(self._solver.GetSystemResidual()[:self._size])

    def mass(self) -> np.ndarray:
        """Exudyn's mass matrix, shape (nODE2, nODE2)."""
        self._solver.ComputeMassMatrix(self._mbs)
        return np.array(self._solver.GetSystemMassMatrix())[:self._size, :self._size]

    def close(self) -> None:
        """Put the system back at its reference state and release the solver."""
        zero = [0.0] * self._size
        self._mbs.systemData.SetODE2Coordinates(zero, exu.ConfigurationType.Current)
        self._mbs.systemData.SetODE2Coordinates_t(zero, exu.ConfigurationType.Current)
        self._solver.FinalizeSolver(self._mbs, self._settings)


def _from_residual(system, cmap: CoordinateMap) -> dict[str, np.ndarray]:
    """Unit states of the paper's coordinates and inputs, forces by central differences.

    Each column is ``(Q(+h e_j) - Q(-h e_j)) / 2h`` of the generalised forces ``Q = T' f`` on
    the coordinates (virtual work); ``S = -dQ/dq``, ``K = -dQ/dq'``, ``H = dQ/du``,
    ``G = dQ/du'``.
    """
    residual = Residual(system)
    T = cmap.T  # noqa: N806
    n, m = cmap.T.shape[1], cmap.Tu.shape[1]
    # about the state 0 a step (eps + 0) - 0 is eps itself: exactly representable as written
    slots = {"q": (0, n, POSITION_STEP), "qd": (n, n, VELOCITY_STEP),
             "u": (2 * n, m, POSITION_STEP), "ud": (2 * n + m, m, VELOCITY_STEP)}
    width = 2 * (n + m)

    def force(state: np.ndarray) -> np.ndarray:
        x = cmap.to_exudyn(state[0:n], state[2 * n:2 * n + m])
        v = cmap.to_exudyn(state[n:2 * n], state[2 * n + m:])
        return T.T @ residual(x, v)

    def derivative(kind: str) -> np.ndarray:
        start, size, h = slots[kind]
        columns = []
        for j in range(size):
            step = np.zeros(width)
            step[start + j] = h
            columns.append((force(step) - force(-step)) / (2.0 * h))
        return np.column_stack(columns)

    try:
        parts = {"S": -derivative("q"), "K": -derivative("qd"), "H": derivative("u"),
                 "G": derivative("ud"), "M": T.T @ residual.mass() @ T}
    finally:
        residual.close()
    return parts
