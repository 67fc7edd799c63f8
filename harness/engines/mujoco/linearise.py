"""M, K, S, G, H of the MuJoCo model by the deformation method run on the engine.

At the static equilibrium (the described pose, or the one MuJoCo reaches from given free
lengths: ``statics``; ``Matrices.pose`` says where) each free coordinate, each velocity and
each road coordinate and rate is moved by ``±step`` in turn; MuJoCo's inverse dynamics
(``mj_inverse``) gives the generalized forces on the paper's coordinates, and their central
differences are the columns of S, K, -H, -G. M comes from ``mj_fullM``.
"""

from __future__ import annotations

import enum
from pathlib import Path

import mujoco
import numpy as np

import harness.engines.mujoco.compat as compat
from harness.engines.mujoco.blueprint import Gravity
from harness.engines.mujoco.compiler import Compiled, compiled
from harness.equations.matrices import Matrices
from harness.errors import BadInput
from harness.model.description import Model

__all__ = ["FD_STEP", "Slot", "check_step", "engine_matrices", "mass_matrix", "matrices",
           "representable"]

SOURCE = "mujoco"

#: Central-difference step [m, rad; m/s, rad/s] for the matrices, from ``step_sweep`` against
#: the assembler: the error is truncation, about 0.3 h^2 (sin and cos of the pitch), above
#: 1e-5 and round-off, about 3e-16 / h, below 1e-6; 1e-5 is the bottom (3e-11 worst, S).
FD_STEP = 1e-5


class Slot(enum.Enum):
    """Which part of the state a difference moves."""

    QPOS = "qpos"
    QVEL = "qvel"
    QACC = "qacc"


def representable(x: float, step: float) -> float:
    """A relative step ``step * max(1, |x|)`` made exact in floating point."""
    h = step * max(1.0, abs(x))
    return (x + h) - x


def check_step(step: float) -> float:
    """``step`` if it is a usable central-difference step, else BadInput."""
    if not (np.isfinite(step) and 0.0 < step < 1.0):
        raise BadInput(f"mujoco: finite-difference step must be in (0, 1), got {step!r}")
    return float(step)


def _inverse_force(engine: Compiled, qpos: np.ndarray, qvel: np.ndarray,
                   qacc: np.ndarray) -> np.ndarray:
    """Generalized force [N, N m] on the paper's coordinates that ``mj_inverse`` needs."""
    d = engine.d
    d.qpos[:], d.qvel[:], d.qacc[:] = qpos, qvel, qacc
    mujoco.mj_inverse(engine.m, d)
    return engine.cmap.v(d.qfrc_inverse).copy()


def _force_derivative(engine: Compiled, slot: Slot, address: int, sign: float,
                      step: float) -> np.ndarray:
    """Central difference of the inverse-dynamics force wrt one paper coordinate, shape (n,)."""
    base = {Slot.QPOS: np.array(engine.cmap.qpos0), Slot.QVEL: np.zeros(engine.m.nv),
            Slot.QACC: np.zeros(engine.m.nv)}
    h = representable(base[slot][address], step)
    forces = []
    for direction in (1.0, -1.0):
        state = {key: value.copy() for key, value in base.items()}
        state[slot][address] += direction * sign * h
        forces.append(_inverse_force(engine, state[Slot.QPOS], state[Slot.QVEL],
                                     state[Slot.QACC]))
    return (forces[0] - forces[1]) / (2.0 * h)


def _columns(engine: Compiled, slot: Slot, addresses, signs, step: float) -> np.ndarray:
    return np.column_stack([_force_derivative(engine, slot, int(a), float(s), step)
                            for a, s in zip(addresses, signs, strict=True)])


def mass_matrix(engine: Compiled) -> np.ndarray:
    """M [kg, kg m, kg m^2] in paper coordinates from ``mj_fullM`` at the reference pose."""
    m, d, cmap = engine.m, engine.d, engine.cmap
    d.qpos[:], d.qvel[:] = cmap.qpos0, 0.0
    mujoco.mj_forward(m, d)
    full = np.zeros((m.nv, m.nv))
    compat.full_mass(m, d, full)
    return np.outer(cmap.sign, cmap.sign) * full[np.ix_(cmap.dof, cmap.dof)]


def engine_matrices(engine: Compiled, model: Model, step: float) -> Matrices:
    """The matrices of an already compiled model (see ``matrices``)."""
    cmap = engine.cmap
    return Matrices(
        source=SOURCE,
        coordinates=model.coordinate_names,
        inputs=model.input_names,
        M=mass_matrix(engine),
        K=_columns(engine, Slot.QVEL, cmap.dof, cmap.sign, step),
        S=_columns(engine, Slot.QPOS, cmap.qpos, cmap.sign, step),
        G=-_columns(engine, Slot.QVEL, cmap.road_dof, cmap.road_sign, step),
        H=-_columns(engine, Slot.QPOS, cmap.road_qpos, cmap.road_sign, step),
        parameters=model.values,
        pose=_pose(engine, model),
    )


def _pose(engine: Compiled, model: Model) -> np.ndarray | None:
    """Where MuJoCo's equilibrium is, in paper coordinates from the described pose (the
    model's ``qpos0``) [m, rad]; None without given free lengths (the described pose)."""
    if not model.free_lengths_given:
        return None
    cmap = engine.cmap
    return cmap.sign * (cmap.qpos0[cmap.qpos] - engine.m.qpos0[cmap.qpos])


def matrices(model: Model, *, step: float = FD_STEP, gravity: Gravity = Gravity.ON,
             mjcf: str | Path | None = None) -> Matrices:
    """M, K, S, G, H of the MuJoCo model by the deformation method run on the engine.

    Parameters
    ----------
    model : Model
        The vehicle with its parameter values [SI].
    step : float
        Central-difference step [m for heave and road, rad for pitch; m/s, rad/s for rates],
        relative to ``max(1, |x|)``.
    gravity : Gravity
        Linearise the gravity-loaded, preloaded model (default) or the gravity-free one.
    mjcf : str or Path, optional
        The hand-written anchor MJCF instead of the model generated from the description.

    Returns
    -------
    Matrices
        With source ``"mujoco"``, in the paper's coordinates and SI units.
    """
    return engine_matrices(compiled(model, gravity, mjcf=mjcf), model, check_step(step))
