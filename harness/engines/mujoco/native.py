"""MuJoCo's own rollout of the steps ``simulate`` takes: the floor its benchmarks measure.

``mujoco.rollout`` of the vehicle's model with the roads driven by their actuators only, as
rollout cannot write ``qpos``: the same model and step as the step loop's, without the road
writes.
"""

from __future__ import annotations

from collections.abc import Callable

import mujoco
import numpy as np
from mujoco import rollout

from harness.engines.mujoco.compiler import Compiled
from harness.engines.mujoco.integrate import Integrator
from harness.engines.mujoco.road import Drives, road_plan
from harness.inputs.excitation import Excitation

__all__ = ["native_rollout"]


def _initial(m: mujoco.MjModel, d: mujoco.MjData) -> np.ndarray:
    full = mujoco.mjtState.mjSTATE_FULLPHYSICS
    state = np.zeros((1, mujoco.mj_stateSize(m, full)))
    mujoco.mj_getState(m, d, state[0], full)
    return state


def native_rollout(engine: Compiled, excitation: Excitation, steps: int, dt: float,
                   integrator: Integrator) -> Callable[[], object]:
    """A call that runs ``mujoco.rollout`` over the steps ``simulate`` would take, prepared.

    Everything but the rollout (the road plan, the controls, the initial state) is done here,
    once; the call is what the benchmarks time.

    Parameters
    ----------
    engine : Compiled
        The compiled vehicle.
    excitation : Excitation
        The road [m, m/s, m/s^2].
    steps : int
        Steps to take [-].
    dt : float
        The time step [s].
    integrator : Integrator
        MuJoCo's integrator.
    """
    m = engine.m
    m.opt.timestep, m.opt.integrator = dt, integrator.mjt
    road = road_plan(engine, excitation, steps, dt)
    drives = Drives.of(engine)
    control = np.zeros((1, steps, m.nu + m.nv))
    control[0][:, drives.ctrl] = road.ctrl[:-1]
    control[0][:, m.nu + engine.cmap.road_dof] = road.static
    data = mujoco.MjData(m)
    data.qpos[:] = engine.cmap.qpos0  # the reference pose: the equilibrium of given free lengths
    data.act[drives.act] = road.act[0]
    state = _initial(m, data)
    spec = mujoco.mjtState.mjSTATE_CTRL | mujoco.mjtState.mjSTATE_QFRC_APPLIED
    return lambda: rollout.rollout(m, data, state, control, control_spec=spec, nstep=steps)
