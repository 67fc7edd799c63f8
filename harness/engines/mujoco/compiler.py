"""A vehicle in MuJoCo, compiled at its static equilibrium, and its MJCF export.

``build`` takes the spec generated from the description (``parts.blueprint``) or, given an
``mjcf`` file, the hand-written anchor (``anchor.anchor_blueprint``), and preloads every tendon
from MuJoCo's own statics: at the reference pose, with the springs switched off, the tendon
forces ``f`` that balance gravity solve ``J^T f = qfrc_bias - qfrc_passive`` on the vehicle's
degrees of freedom, and each spring length becomes ``length + f / stiffness``. A vehicle with
more springs than degrees of freedom (``three_axle``) has many such ``f``; the description's is
the structure's own, the forces springs of stiffness ``C`` take when loaded from unstressed at
the pose, ``f = C J (J^T C J)^-1 Q`` (``harness.engines.preload``; the exact reference's and
Exudyn's static solve take the same): the least-norm ``f`` would be another vehicle, whose
other free lengths show at large amplitude (``three_axle`` on kerb-150: 1.2e-5 of the peak, 33
times RK4's bound).

A description that gives its free lengths is built with each tendon's ``springlength`` equal
to its element's free length instead; its static equilibrium is MuJoCo's own
(``statics.equilibrium``), kept in the blueprint (``Blueprint.rest``) and in the spec as the
keyframe ``equilibrium``. ``qpos0`` stays the described pose (MuJoCo places the bodies at
``qpos - qpos0``); the coordinate map measures from the equilibrium, and every simulation and
linearisation starts there at rest.
"""

from __future__ import annotations

import copy
import dataclasses
from pathlib import Path

import mujoco
import numpy as np

import harness.engines.mujoco.compat as compat
from harness.engines.mujoco.anchor import MJCF_PATH, anchor_blueprint, first_line
from harness.engines.mujoco.blueprint import Blueprint, Gravity
from harness.engines.mujoco.coordinates import CoordinateMap
from harness.engines.mujoco.parts import blueprint
from harness.engines.mujoco.statics import equilibrium
from harness.engines.preload import structure_tensions
from harness.errors import BadInput
from harness.model.description import Model

__all__ = ["MJCF_PATH", "STATICS_RTOL", "Compiled", "build", "compiled", "export_xml"]

#: The preloads must reproduce the static load to round-off of weight-sized sums [-].
STATICS_RTOL = 1e-12
#: ... and absolutely [N], for loads near zero.
STATICS_ATOL = 1e-9


@dataclasses.dataclass(frozen=True)
class Compiled:
    """A compiled model, its data, its coordinate map and the preloaded spec it came from."""

    m: mujoco.MjModel
    d: mujoco.MjData
    cmap: CoordinateMap
    blueprint: Blueprint

    @property
    def drives(self) -> tuple[str, ...]:
        """The integrator actuator of each road joint, in the order of the inputs."""
        return self.blueprint.drives


def _compile(spec: mujoco.MjSpec, origin: str) -> mujoco.MjModel:
    try:
        return spec.compile()
    except ValueError as exc:
        raise BadInput(f"mujoco: {origin}: the vehicle does not compile with these parameters: "
                       f"{first_line(exc)}") from None


def _static_tendon_forces(m: mujoco.MjModel, plan: Blueprint) -> np.ndarray:
    """Tendon forces [N] (positive pushing the ends apart) that hold the reference pose."""
    work = copy.copy(m)
    compat.disable_springs(work)
    d = mujoco.MjData(work)
    mujoco.mj_forward(work, d)
    cmap = CoordinateMap.of(work, plan.coordinates, plan.inputs)
    moment = compat.tendon_jacobian(work, d)
    need = d.qfrc_bias[cmap.dof] - d.qfrc_passive[cmap.dof]
    springs = np.flatnonzero(m.tendon_stiffness > 0.0)
    solved = structure_tensions(moment[np.ix_(springs, cmap.dof)], m.tendon_stiffness[springs],
                                need)
    if not np.allclose(moment[np.ix_(springs, cmap.dof)].T @ solved, need, rtol=STATICS_RTOL,
                       atol=STATICS_ATOL):
        raise BadInput(f"mujoco: {plan.origin}: the springs cannot hold the reference pose "
                       "against gravity (a body rests on dampers only?)")
    forces = np.zeros(m.ntendon)
    forces[springs] = solved
    return forces


def _preload(plan: Blueprint, m: mujoco.MjModel) -> None:
    """Set every tendon's springlength so that the reference pose is the static equilibrium."""
    forces = _static_tendon_forces(m, plan)
    d = mujoco.MjData(m)
    mujoco.mj_fwdPosition(m, d)
    for i in range(m.ntendon):
        stiffness = m.tendon_stiffness[i]
        length = d.ten_length[i] + (forces[i] / stiffness if forces[i] != 0.0 else 0.0)
        compat.element(plan.spec, "tendon", m.tendon(i).name).springlength = [length, length]


def _given_free_lengths(plan: Blueprint, model: Model) -> None:
    """Set every spring tendon's springlength to its element's free length [m]."""
    for e in model.elements:
        if e.free_length is not None:
            compat.element(plan.spec, "tendon", e.name).springlength = [e.free_length] * 2


def _prepared(model: Model, gravity: Gravity, mjcf: str | Path | None) -> Blueprint:
    plan = blueprint(model) if mjcf is None else anchor_blueprint(model, mjcf)
    if gravity is Gravity.OFF:
        plan.spec.option.gravity = [0.0, 0.0, 0.0]
    if not model.free_lengths_given:
        _preload(plan, _compile(plan.spec, plan.origin))
        return plan
    _given_free_lengths(plan, model)
    m = _compile(plan.spec, plan.origin)
    rest = equilibrium(m, CoordinateMap.of(m, plan.coordinates, plan.inputs), plan.origin)
    plan.spec.add_key(name="equilibrium", qpos=list(rest))
    return dataclasses.replace(plan, rest=rest)


def build(model: Model, *, gravity: Gravity = Gravity.ON,
          mjcf: str | Path | None = None) -> mujoco.MjModel:
    """Compile the vehicle of ``model`` at its static equilibrium.

    Parameters
    ----------
    model : Model
        The vehicle with its parameter values [SI].
    gravity : Gravity
        ``ON``: gravity on, each tendon's ``springlength`` preloaded by its static force [N] so
        that the reference pose is the static equilibrium. ``OFF``: no gravity, unloaded springs
        (the reference pose is the equilibrium as well). With the free lengths given, they
        are the spring lengths, and the keyframe ``equilibrium`` is the pose MuJoCo reaches
        under ``gravity``.
    mjcf : str or Path, optional
        A hand-written MJCF of the half car [path] (``MJCF_PATH``: the anchor) whose elements
        take the parameter values by name; by default the model is generated from the
        description's geometry.

    Raises
    ------
    BadInput
        For a part MuJoCo cannot represent, or a model that does not compile.
    """
    plan = _prepared(model, gravity, mjcf)
    return _compile(plan.spec, plan.origin)


def compiled(model: Model, gravity: Gravity = Gravity.ON, *,
             mjcf: str | Path | None = None) -> Compiled:
    """``build`` the model and resolve its coordinate map and road drives."""
    plan = _prepared(model, gravity, mjcf)
    m = _compile(plan.spec, plan.origin)
    return Compiled(m, mujoco.MjData(m), CoordinateMap.of(m, plan.coordinates, plan.inputs,
                                                          rest=plan.rest), plan)


def export_xml(model: Model) -> str:
    """The MJCF of the vehicle generated from ``model``, preloaded, as MuJoCo writes it.

    The file opens on its own (``python -m mujoco.viewer --mjcf=FILE``) at the static
    equilibrium (with given free lengths, at its keyframe ``equilibrium``); the road drives
    are idle there.
    """
    plan = _prepared(model, Gravity.ON, None)
    _compile(plan.spec, plan.origin)
    return plan.spec.to_xml()
