"""The road on the time grid, in the units of MuJoCo's road joints and their drives."""

from __future__ import annotations

import dataclasses

import mujoco
import numpy as np

import harness.engines.mujoco.compat as compat
from harness.analysis.response import step_count
from harness.engines import refuse_load_histories
from harness.engines.mujoco.compiler import Compiled
from harness.errors import BadInput
from harness.inputs.excitation import Excitation

__all__ = ["Drives", "RoadPlan", "grid", "road_plan"]


@dataclasses.dataclass(frozen=True)
class Drives:
    """Addresses of the road drives: ``act`` in ``d.act``, ``ctrl`` in ``d.ctrl``; gains [N]."""

    act: np.ndarray
    ctrl: np.ndarray
    gain: np.ndarray

    @classmethod
    def of(cls, engine: Compiled) -> Drives:
        """The drives of ``engine``'s road joints, in the order of its inputs."""
        m, cmap = engine.m, engine.cmap
        act, ctrl, gain = [], [], []
        for name, dof in zip(engine.drives, cmap.road_dof, strict=True):
            aid = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_ACTUATOR, name)
            if aid < 0 or m.actuator_actnum[aid] != 1 or m.actuator_gainprm[aid, 0] == 0.0:
                raise BadInput(f"mujoco: no integrator actuator {name!r} with a gain")
            if m.jnt_dofadr[m.actuator_trnid[aid, 0]] != dof:
                raise BadInput(f"mujoco: actuator {name!r} must drive its road joint")
            act.append(m.actuator_actadr[aid])
            ctrl.append(aid)
            gain.append(m.actuator_gainprm[aid, 0])
        return cls(np.array(act), np.array(ctrl), np.array(gain))


@dataclasses.dataclass(frozen=True)
class RoadPlan:
    """The road prescription on the grid, in MuJoCo's units of the road joints and drives.

    ``qpos``, ``qvel``, ``act`` and ``ctrl`` (nt, m) are written before each step; ``static``
    (m,) is the applied force that carries the tyres' static load, set once.
    """

    u: np.ndarray
    ud: np.ndarray
    qpos: np.ndarray
    qvel: np.ndarray
    act: np.ndarray
    ctrl: np.ndarray
    static: np.ndarray


def grid(t_end: float, dt: float) -> int:
    """The number of steps of ``dt`` [s] to ``t_end`` [s]; BadInput unless both are > 0."""
    return step_count("mujoco", t_end, dt)


def road_plan(engine: Compiled, excitation: Excitation, steps: int, dt: float) -> RoadPlan:
    """Evaluate the excitation once, on the grid and at the RK4 stage times, and plan the road.

    The drive's act is the road acceleration at the start of the step and its ctrl the rate
    that makes it the acceleration at mid-step when RK4 evaluates its stages 2 and 3 (act grows
    by ctrl * dt / 2 by then): RK4 then integrates the road as the non-autonomous system it is.
    With ``stages=False`` (the integrators that leave the drives idle) the excitation is
    evaluated on the grid only and ctrl is zero.
    """
    cmap, m, d = engine.cmap, engine.m, engine.d
    drives = Drives.of(engine)
    half = excitation(np.arange(2 * steps + 1) * (0.5 * dt))
    refuse_load_histories("mujoco", excitation, half.w)
    u, ud, udd = half.u[::2], half.ud[::2], half.udd
    start = udd[::2]
    mid = np.vstack([udd[1::2], udd[-1:]])
    d.qpos[:], d.qvel[:], d.act[:] = cmap.qpos0, 0.0, 0.0
    mujoco.mj_forward(m, d)
    full = np.zeros((m.nv, m.nv))
    compat.full_mass(m, d, full)
    per_accel = cmap.road_sign * full[cmap.road_dof, cmap.road_dof] / drives.gain
    # The static load on the road joints (tyre preloads; the road's weight is compensated).
    static = d.qfrc_bias[cmap.road_dof] - d.qfrc_passive[cmap.road_dof]
    return RoadPlan(u=u, ud=ud,
                 qpos=np.ascontiguousarray(cmap.qpos0[cmap.road_qpos] + cmap.road_sign * u),
                 qvel=np.ascontiguousarray(cmap.road_sign * ud),
                 act=np.ascontiguousarray(per_accel * start),
                 ctrl=np.ascontiguousarray(per_accel * 2.0 * (mid - start) / dt),
                 static=static)
