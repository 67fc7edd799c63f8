"""``mujoco-step``: the cost per step of MuJoCo's ``simulate`` against ``mujoco.rollout``."""

from __future__ import annotations

import numpy as np

from harness.engines.bench import bench_road
from harness.engines.mujoco.compiler import compiled
from harness.engines.mujoco.integrate import Integrator, grid, integrate
from harness.engines.mujoco.native import native_rollout
from harness.model.zoo import load_vehicle
from harness.timing import Benchmark, interleaved

__all__ = ["MUJOCO_SINGLE_STAGE_TARGET_RATIO", "MUJOCO_TARGET_RATIO", "mujoco_step_benchmark",
           "same_steps"]

#: simulate against mujoco.rollout of the model it steps, per step, for RK4: its four stages
#: per step dilute the loop's per-step road writes and reads.
MUJOCO_TARGET_RATIO = 1.5
#: ... for the one-stage integrators (Euler, implicit, implicitfast, discrete), where the same
#: writes and reads weigh against a single forward pass: MuJoCo's own step loop with plain
#: numpy writes, no fast path.
MUJOCO_SINGLE_STAGE_TARGET_RATIO = 2.0


def same_steps(engine, response, state) -> None:
    """Raise unless ``mujoco.rollout`` steps the model ``simulate`` steps, the same way.

    Until the road moves the two must agree to the bit (the same model, integrator, controls
    and applied forces); ``response.u`` says when it moves. From then on the rollout's road
    joints are driven by their actuators alone, without the loop's per-step writes of their
    position and velocity, and their stiff tyre mode is free to grow: its trajectory departs
    and is not the vehicle's. It stays a floor of cost only (no contact or constraint: a
    step's cost does not depend on the state), and must stay finite.
    """
    qpos = state[:, 1:1 + engine.m.nq]
    rolled = np.array([engine.cmap.q(p) for p in qpos])
    moving = np.flatnonzero(np.any(response.u != 0, axis=1) | np.any(response.ud != 0, axis=1))
    rest = int(moving[0]) if len(moving) else len(response.t)
    if rolled.shape != response.q[1:].shape or rest < 2 or not np.isfinite(state).all() \
            or not np.array_equal(rolled[:rest - 1], response.q[1:rest]):
        raise RuntimeError("mujoco-step: mujoco.rollout did not take the same steps as "
                           "simulate while the road was at rest; the benchmark would time "
                           "another model")


def mujoco_step_benchmark(*, t_end: float = 10.0, dt: float = 1e-3, repeats: int = 5,
                          integrator: str = "rk4") -> Benchmark:
    """Cost per step of MuJoCo's ``simulate`` against ``mujoco.rollout`` of the same steps.

    Both run the default half car for ``round(t_end / dt)`` steps with the same integrator.
    The harness's way is ``simulate`` without the model compilation: evaluating the road,
    stepping by MuJoCo's own step loop with its road writes, recording and mapping to paper
    coordinates. The
    baseline is ``mujoco.rollout`` of the model ``simulate`` steps, prepared beforehand
    (``harness.engines.mujoco.native``). Each is the best of ``repeats`` runs after a warm-up,
    the two alternating, in the same process.

    Parameters
    ----------
    t_end : float
        Simulated time [s].
    dt : float
        Time step [s].
    repeats : int
        Timed runs of each [-].
    integrator : str
        The MuJoCo integrator of both.
    """
    integrator = Integrator.parse(integrator)
    model = load_vehicle("half_car")
    engine = compiled(model)
    steps = grid(t_end, dt)
    road_input = bench_road(model)

    def ours():
        return integrate(engine, model, road_input, steps, dt, integrator)

    native = native_rollout(engine, road_input, steps, dt, integrator)
    same_steps(engine, ours(), native()[0][0])
    seconds, baseline = (best / steps for best in interleaved(ours, native, repeats))
    way = ("the step loop (road written each step) vs mujoco.rollout of the same model, "
           "roads driven by their actuators only (a floor of cost: its trajectory departs "
           "once the road moves)")
    return Benchmark(
        name="mujoco-step" if integrator is Integrator.RK4 else f"mujoco-step-{integrator.value}",
        seconds=seconds, baseline_seconds=baseline,
        target_ratio=(MUJOCO_TARGET_RATIO if integrator is Integrator.RK4
                      else MUJOCO_SINGLE_STAGE_TARGET_RATIO),
        note=(f"half_car, {steps} steps of {dt:g} s, {integrator.value}, best of {repeats}: "
              f"simulate ({way}; recorded, mapped); interleaved"))
