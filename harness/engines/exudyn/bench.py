"""``exudyn-step``: the cost per step of Exudyn's ``simulate`` against Exudyn's own solver."""

from __future__ import annotations

import numpy as np

from exudyn_models.roads import RoadTable
from harness.engines.bench import bench_road
from harness.engines.exudyn.integrate import (
    Integrator,
    integration_settings,
    simulate,
    solver_type,
)
from harness.engines.exudyn.system import build, quiet
from harness.model.description import Model
from harness.model.zoo import load_vehicle
from harness.timing import Benchmark, interleaved

__all__ = ["EXUDYN_TARGET_RATIO", "exudyn_step_benchmark", "same_final_state"]

#: simulate against Exudyn solving the same model over the same road through its own symbolic
#: user functions, without the harness's sensors and mapping.
EXUDYN_TARGET_RATIO = 1.3


def same_final_state(harness: np.ndarray, floor: np.ndarray) -> None:
    """Raise unless the harness's last sample and the floor's final coordinates are equal to
    the bit: the same solver over the same road; otherwise the benchmark times different
    work."""
    if not np.array_equal(harness, floor):
        raise RuntimeError("exudyn-step: simulate and the floor did not end in the same state; "
                           "the benchmark would time different work")


def exudyn_step_benchmark(model: Model | None = None, *, t_end: float = 10.0,
                          dt: float = 1.0e-3, repeats: int = 5) -> Benchmark:
    """Cost per step of Exudyn's ``simulate`` against Exudyn's own solver on the same road.

    Both are timed end to end in this run, building the system included (layout, preloads
    from the static solver, the road as symbolic user functions). The floor is Exudyn solving
    that system with no sensors; the harness's way also records every node by sensors and
    maps the result to paper coordinates. The best of ``repeats`` runs of each is kept,
    interleaved so that drifts of the machine hit both alike.

    Parameters
    ----------
    model : Model, optional
        The vehicle (default: the shipped half car).
    t_end : float, optional
        Simulated duration [s].
    dt : float, optional
        Step [s].
    repeats : int, optional
        Runs of each; the fastest counts.
    """
    model = load_vehicle("half_car") if model is None else model
    steps = round(t_end / dt)
    road_input = bench_road(model)
    alpha = Integrator.GENERALIZED_ALPHA

    def harness_run():
        return simulate(model, road_input, t_end=t_end, dt=dt)

    def floor_run():
        sample = road_input(np.arange(steps + 1) * dt)
        system = build(model, road=RoadTable(dt, sample.u, sample.ud))
        with quiet():
            system.mbs.SolveDynamic(integration_settings(alpha, steps, dt, sensors=False),
                                    solverType=solver_type(alpha))
        final = system.cmap.P @ np.asarray(system.mbs.systemData.GetODE2Coordinates())
        system.release()
        return final

    same_final_state(harness_run().q[-1], floor_run())
    harness_best, floor_best = interleaved(harness_run, floor_run, repeats)
    return Benchmark("exudyn-step", harness_best / steps, floor_best / steps,
                     EXUDYN_TARGET_RATIO,
                     note=(f"{model.name}, generalized-alpha, {steps} steps of {dt} s, best of "
                           f"{repeats}; harness: simulate() over a 1-cos bump (symbolic road "
                           f"functions, sensors, mapping); floor: the same system and road "
                           f"solved by Exudyn without sensors; both include building it"))
