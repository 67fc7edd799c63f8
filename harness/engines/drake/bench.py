"""``drake_step``: the cost per step of ``simulate`` against Drake's cheapest own simulation.

Both run the same plant (``build`` of the default vehicle) with the same integrator and step
over the same road for ``round(t_end / dt)`` steps:

* ours: ``simulate`` as the harness calls it, from the model description to the ``Response``
  (building the plant and the diagram, evaluating the road, resetting the road joints onto
  the road and publishing state and accelerations every step, mapping to paper coordinates);
* the baseline: the cheapest way Drake's own API simulates that plant, timed over
  ``AdvanceTo`` only: the diagram is built beforehand, the road actuation is the same C++
  ``TrajectorySource`` (``road_table``: a first-order hold of ``m_road u''`` on the half-step
  grid, exact at every stage time of the fixed-step RK3: t, t + dt/2, t + dt), and only the
  state is logged.

Each is the best of ``repeats`` runs after a warm-up, in one process. That the table road is
the same road as ``RoadDrive``'s (to round-off) is a test
(``tests/engines/test_drake_responses.py``).
"""

from __future__ import annotations

from collections.abc import Callable

from harness.inputs.excitation import Excitation
from harness.inputs.scenarios import CONVERGENCE_SCENARIO, get_scenario
from harness.model.description import Model
from harness.model.zoo import load_vehicle
from harness.timing import Benchmark, best

from .build import DrakeVehicle, build
from .integrate import (
    ACCURACY,
    Integrator,
    configure,
    diagram,
    road_table,
    simulate,
    start,
)

__all__ = ["TARGET_RATIO", "drake_step", "native_run"]

#: The road: the smooth convergence cleat (a cheap closed form, so that the road generator's
#: own cost does not hide the adapter's, as an ISO road's would).
SCENARIO = CONVERGENCE_SCENARIO
#: The benchmark's target: simulate at most twice as expensive per step as Drake alone.
TARGET_RATIO = 2.0


def native_run(vehicle: DrakeVehicle, excitation: Excitation, steps: int, dt: float,
               integrator: Integrator) -> Callable[[], None]:
    """Drake's own run of the plant with a TrajectorySource road (the floor of
    ``simulate``; also the nightly floor's replay of a Drake call)."""
    table, _ = road_table(vehicle, excitation, steps, dt)
    run = diagram(vehicle, table, dt, accelerations=False)
    configure(run, integrator, dt, ACCURACY)
    first = excitation(0.0)

    def once() -> None:
        start(run, first.u[0], first.ud[0])
        run.simulator.AdvanceTo(steps * dt)

    return once


def drake_step(model: Model | None = None, *, t_end: float = 10.0, dt: float = 1e-3,
               repeats: int = 3, integrator: Integrator = Integrator.RK3_FIXED) -> Benchmark:
    """Seconds per step of ``simulate`` against Drake's cheapest run of the same vehicle.

    Parameters
    ----------
    model : Model, optional
        The vehicle (default: the shipped half car) [SI].
    t_end : float
        Simulated time [s].
    dt : float
        Step [s].
    repeats : int
        Timed runs of each [-].
    integrator : Integrator
        A fixed-step integrator (the baseline's road is exact at its stage times only for
        RK3's and lower orders').

    Returns
    -------
    Benchmark
        ``"drake-step"``: seconds per step of each, target ratio ``TARGET_RATIO``.
    """
    model = model or load_vehicle()
    steps = round(t_end / dt)
    excitation = get_scenario(SCENARIO).excitation(model)

    def ours():
        return simulate(model, excitation, t_end=t_end, dt=dt, integrator=integrator)

    run = native_run(build(model), excitation, steps, dt, integrator)
    ours()
    run()
    seconds = best(ours, repeats) / steps
    baseline = best(run, repeats) / steps
    return Benchmark(
        name="drake-step", seconds=seconds, baseline_seconds=baseline,
        target_ratio=TARGET_RATIO,
        note=(f"{model.name}, {steps} steps of {dt:g} s, {integrator.value}, best of {repeats}: "
              "simulate (build, road table, road joints reset each step, q and q'' "
              "published, mapped to the paper) vs "
              "Simulator.AdvanceTo on a built diagram with the same road, state logged"))
