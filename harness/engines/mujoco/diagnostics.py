"""Raw engine quantities the tests check the adapter against: MuJoCo's own derivatives.

Each function returns what MuJoCo computes, in the paper's coordinates, and nothing judged:
the comparison with the adapter's matrices or the assembler's lives in the tests.

- ``inverse_fd_matrices``: M, K, S, G, H from MuJoCo's ``mjd_inverseFD``;
- ``qacc_state_matrices``: A and B from central differences of ``qacc`` after ``mj_forward``;
- ``step_sweep``: the adapter's matrices for a range of steps (where ``FD_STEP`` comes from);
- ``equilibrium``: the accelerations at rest in the reference pose, gravity on.
"""

from __future__ import annotations

import dataclasses

import mujoco
import numpy as np

from harness.arrays import frozen
from harness.engines.mujoco.compiler import Compiled, compiled
from harness.engines.mujoco.integrate import Integrator
from harness.engines.mujoco.linearise import (
    FD_STEP,
    Slot,
    check_step,
    engine_matrices,
    representable,
)
from harness.equations.matrices import Matrices
from harness.model.description import Model

__all__ = ["SWEEP_STEPS", "Equilibrium", "StateMatrices", "StepSweep", "equilibrium",
           "inverse_fd_matrices", "qacc_state_matrices", "step_sweep"]

#: Steps [m, rad] that ``step_sweep`` tries by default.
SWEEP_STEPS = tuple(10.0 ** -k for k in range(1, 10))


def inverse_fd_matrices(model: Model, *, step: float = FD_STEP) -> Matrices:
    """M, K, S, G, H from MuJoCo's own ``mjd_inverseFD`` at the equilibrium.

    ``mjd_inverseFD`` returns the transposed Jacobians of ``qfrc_inverse`` wrt qpos, qvel and
    qacc; in paper coordinates M = DfDa', K = DfDv', S = DfDq' (vehicle block) and
    G = -DfDv', H = -DfDq' (vehicle rows, road columns).

    Parameters
    ----------
    model : Model
        The vehicle [SI].
    step : float
        The step of the differences [m, rad, m/s, rad/s, m/s^2].
    """
    engine = compiled(model)
    m, d, cmap = engine.m, engine.d, engine.cmap
    m.opt.integrator = Integrator.EULER.mjt  # mjd_inverseFD refuses RK4; irrelevant here
    d.qpos[:], d.qvel[:], d.qacc[:] = cmap.qpos0, 0.0, 0.0
    dfdq, dfdv, dfda = (np.zeros((m.nv, m.nv)) for _ in range(3))
    mujoco.mjd_inverseFD(m, d, check_step(step), False, dfdq, dfdv, dfda, None, None, None,
                         None)
    veh = np.outer(cmap.sign, cmap.sign)
    road = np.outer(cmap.sign, cmap.road_sign)
    return Matrices(
        source="mujoco-inverse-fd", coordinates=model.coordinate_names,
        inputs=model.input_names, parameters=model.values,
        M=veh * dfda.T[np.ix_(cmap.dof, cmap.dof)],
        K=veh * dfdv.T[np.ix_(cmap.dof, cmap.dof)],
        S=veh * dfdq.T[np.ix_(cmap.dof, cmap.dof)],
        G=-road * dfdv.T[np.ix_(cmap.dof, cmap.road_dof)],
        H=-road * dfdq.T[np.ix_(cmap.dof, cmap.road_dof)])


@dataclasses.dataclass(frozen=True)
class StateMatrices:
    """The first-order system x' = A x + B (u, u') with x = (q, q').

    Parameters
    ----------
    A : ndarray, shape (2n, 2n)
    B : ndarray, shape (2n, 2m)
    """

    A: np.ndarray  # noqa: N815 (the matrix's name)
    B: np.ndarray  # noqa: N815

    def __post_init__(self) -> None:
        object.__setattr__(self, "A", frozen(self.A))
        object.__setattr__(self, "B", frozen(self.B))


def _qacc(engine: Compiled, qpos: np.ndarray, qvel: np.ndarray) -> np.ndarray:
    d = engine.d
    d.qpos[:], d.qvel[:] = qpos, qvel
    mujoco.mj_forward(engine.m, d)
    return engine.cmap.v(d.qacc).copy()


def _qacc_derivative(engine: Compiled, slot: Slot, address: int, sign: float,
                     step: float) -> np.ndarray:
    cmap = engine.cmap
    h = representable(0.0, step)
    out = []
    for direction in (1.0, -1.0):
        qpos, qvel = np.array(cmap.qpos0), np.zeros(engine.m.nv)
        (qpos if slot is Slot.QPOS else qvel)[address] += direction * sign * h
        out.append(_qacc(engine, qpos, qvel))
    return (out[0] - out[1]) / (2.0 * h)


def qacc_state_matrices(model: Model, *, step: float = FD_STEP) -> StateMatrices:
    """A (2n, 2n) and B (2n, 2m) from central differences of ``qacc`` after ``mj_forward``.

    Parameters
    ----------
    model : Model
        The vehicle [SI].
    step : float
        Step [m, rad, m/s, rad/s].
    """
    engine = compiled(model)
    cmap, step = engine.cmap, check_step(step)

    def cols(slot, addresses, signs):
        return np.column_stack([_qacc_derivative(engine, slot, int(a), float(s), step)
                                for a, s in zip(addresses, signs, strict=True)])

    n, nu = len(cmap.qpos), len(cmap.road_qpos)
    a = np.block([[np.zeros((n, n)), np.eye(n)],
                  [cols(Slot.QPOS, cmap.qpos, cmap.sign), cols(Slot.QVEL, cmap.dof, cmap.sign)]])
    b = np.block([[np.zeros((n, 2 * nu))],
                  [cols(Slot.QPOS, cmap.road_qpos, cmap.road_sign),
                   cols(Slot.QVEL, cmap.road_dof, cmap.road_sign)]])
    return StateMatrices(a, b)


@dataclasses.dataclass(frozen=True)
class StepSweep:
    """The adapter's finite-difference matrices for each of a range of steps.

    Parameters
    ----------
    steps : ndarray, shape (ns,)
        The steps tried [m, rad, m/s, rad/s].
    matrices : tuple of Matrices
        The matrices at each step, in the order of ``steps``.
    """

    steps: np.ndarray
    matrices: tuple[Matrices, ...]

    def __post_init__(self) -> None:
        object.__setattr__(self, "steps", frozen(self.steps))


def step_sweep(model: Model, *, steps: tuple[float, ...] = SWEEP_STEPS) -> StepSweep:
    """The matrices by central differences at each step in ``steps`` [m, rad, m/s, rad/s]."""
    engine = compiled(model)
    return StepSweep(np.array(steps, float),
                     tuple(engine_matrices(engine, model, check_step(h)) for h in steps))


@dataclasses.dataclass(frozen=True)
class Equilibrium:
    """The reference pose at rest, gravity on.

    Parameters
    ----------
    qacc : ndarray, shape (n,)
        Accelerations of the paper's coordinates [m/s^2, rad/s^2]; 0 in equilibrium.
    road_qacc : ndarray, shape (m,)
        Accelerations of the (unprescribed) road joints there [m/s^2].
    """

    qacc: np.ndarray
    road_qacc: np.ndarray

    def __post_init__(self) -> None:
        object.__setattr__(self, "qacc", frozen(self.qacc))
        object.__setattr__(self, "road_qacc", frozen(self.road_qacc))


def equilibrium(model: Model) -> Equilibrium:
    """The accelerations at rest in the reference pose of the gravity-loaded, preloaded model."""
    engine = compiled(model)
    cmap, d = engine.cmap, engine.d
    d.qpos[:], d.qvel[:] = cmap.qpos0, 0.0
    mujoco.mj_forward(engine.m, d)
    return Equilibrium(cmap.v(d.qacc), cmap.road_sign * d.qacc[cmap.road_dof])
