"""The benchmark suite behind ``crosscheck bench``: each number pair is measured in one run.

Every benchmark compares the harness's way with a baseline measured in the same process, and
returns a ``Benchmark`` with both times and the ratio it aims to stay under. Nothing here is a
timed test: the numbers are printed, the targets are what the issues ask for.
"""

from __future__ import annotations

import dataclasses
import math
import time
from collections.abc import Callable

import numpy as np

from harness.analysis.benchmark import (
    RESPONSE_TARGET_RATIO,
    describe,
    response_cost,
    response_costs,
)
from harness.equations.scaling import ASSEMBLE_TARGET_RATIO, assembly_scaling
from harness.errors import BadInput
from harness.inputs.excitation import Excitation
from harness.inputs.profiles import OneMinusCosine
from harness.inputs.road import excitation
from harness.model.description import Model
from harness.model.zoo import load_vehicle

__all__ = ["BENCHMARKS", "Benchmark", "engine_build_benchmark", "exudyn_step_benchmark",
           "linear_response_benchmark", "mujoco_step_benchmark", "run_benchmarks"]

#: simulate against mujoco.rollout of the model it steps, per step, for RK4: its four stages
#: per step dilute the loop's per-step road writes and reads.
MUJOCO_TARGET_RATIO = 1.5
#: ... for the one-stage integrators (Euler, implicit, implicitfast, discrete), where the same
#: writes and reads weigh against a single forward pass: MuJoCo's own step loop with plain
#: numpy writes, no fast path.
MUJOCO_SINGLE_STAGE_TARGET_RATIO = 2.0
#: simulate against Exudyn solving the same model over the same road through its own symbolic
#: user functions, without the harness's sensors and mapping (issue 16 item 5).
EXUDYN_TARGET_RATIO = 1.3
#: Building and linearising a 9-DOF two-body vehicle in an engine must take less [s] (issue 17).
ENGINE_BUILD_BUDGET = 1.0


@dataclasses.dataclass(frozen=True)
class Benchmark:
    """One benchmark's result.

    Parameters
    ----------
    name : str
        ``"mujoco-step"``, ``"exudyn-step"``, ``"linear-response"``, ...
    seconds : float
        Time of the harness's way [s] (per step where the name says so).
    baseline_seconds : float
        Time of the baseline it is compared with, measured in the same run [s].
    target_ratio : float
        The ratio ``seconds / baseline_seconds`` the benchmark aims to stay under.
    note : str
        What was measured (model, steps, repetitions).
    """

    name: str
    seconds: float
    baseline_seconds: float
    target_ratio: float
    note: str = ""

    @property
    def ratio(self) -> float:
        return self.seconds / self.baseline_seconds

    @property
    def met(self) -> bool:
        return self.ratio <= self.target_ratio

    def to_json(self) -> dict:
        return {"seconds": self.seconds, "baseline_seconds": self.baseline_seconds,
                "ratio": self.ratio, "target_ratio": self.target_ratio, "met": self.met,
                "note": self.note}


def _best(action: Callable[[], object], repeat: int = 5) -> float:
    """The fastest of ``repeat`` runs of ``action`` [s]."""
    best = math.inf
    for _ in range(repeat):
        start = time.perf_counter()
        action()
        best = min(best, time.perf_counter() - start)
    return best


def _interleaved(first: Callable[[], object], second: Callable[[], object],
                 repeat: int) -> tuple[float, float]:
    """The fastest of ``repeat`` runs of each [s], alternating, so that drifts of a shared
    machine's load hit both alike."""
    best_first, best_second = math.inf, math.inf
    for _ in range(repeat):
        best_first = min(best_first, _best(first, 1))
        best_second = min(best_second, _best(second, 1))
    return best_first, best_second


def _bump_road(model: Model) -> Excitation:
    """A smooth 1-cos bump, 5 cm high and 2 m long, met by the front tyre at 0.5 s at 10 m/s."""
    return excitation(OneMinusCosine(height=0.05, length=2.0, start=5.0), model, 10.0)


def linear_response_benchmark() -> Benchmark:
    """FOH-exact response vs scipy's solve_ivp (DOP853) at equal accuracy, 10 s at 1e-3 s.

    Fair by construction (``harness.analysis.benchmark.response_cost``): both get the road as
    one table of samples, solve_ivp looking it up by linear interpolation; its tolerance is
    tightened by decades until its error against the 16-substep truth is no larger than the
    exact response's. ``linear-modal`` holds the same response against ``scipy.signal.lsim``.
    """
    half = response_cost(load_vehicle())
    return Benchmark("linear-response", half.exact, half.ivp, RESPONSE_TARGET_RATIO,
                     f"{half.model}, iso-d-10 road as a table, 10 s at dt 1e-3: exact "
                     f"{half.exact:.3g} s (FOH error {half.error:.1e}) vs solve_ivp DOP853 rtol "
                     f"{half.ivp_rtol:.0e} {half.ivp:.3g} s at equal accuracy")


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
    from harness.engines.mujoco import compiled
    from harness.engines.mujoco.integrate import Integrator, grid, integrate
    from harness.engines.mujoco.native import native_rollout

    integrator = Integrator.parse(integrator)
    model = load_vehicle("half_car")
    engine = compiled(model)
    steps = grid(t_end, dt)
    road_input = _bump_road(model)

    def ours():
        integrate(engine, model, road_input, steps, dt, integrator)

    native = native_rollout(engine, road_input, steps, dt, integrator)
    ours()
    native()
    seconds, baseline = (best / steps for best in _interleaved(ours, native, repeats))
    way = ("the step loop (road written each step) vs mujoco.rollout of the same model, "
           "roads driven by their actuators")
    return Benchmark(
        name="mujoco-step" if integrator is Integrator.RK4 else f"mujoco-step-{integrator.value}",
        seconds=seconds, baseline_seconds=baseline,
        target_ratio=(MUJOCO_TARGET_RATIO if integrator is Integrator.RK4
                      else MUJOCO_SINGLE_STAGE_TARGET_RATIO),
        note=(f"half_car, {steps} steps of {dt:g} s, {integrator.value}, best of {repeats}: "
              f"simulate ({way}; recorded, mapped); interleaved"))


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
    from exudyn_models.roads import RoadTable
    from harness.engines.exudyn import build, simulate
    from harness.engines.exudyn.integrate import Integrator, integration_settings, solver_type
    from harness.engines.exudyn.system import quiet

    model = load_vehicle("half_car") if model is None else model
    steps = round(t_end / dt)
    road_input = _bump_road(model)
    alpha = Integrator.GENERALIZED_ALPHA

    def harness_run() -> None:
        simulate(model, road_input, t_end=t_end, dt=dt)

    def floor_run() -> None:
        sample = road_input(np.arange(steps + 1) * dt)
        system = build(model, road=RoadTable(dt, sample.u, sample.ud))
        with quiet():
            system.mbs.SolveDynamic(integration_settings(alpha, steps, dt, sensors=False),
                                    solverType=solver_type(alpha))
        system.release()

    harness_best, floor_best = _interleaved(harness_run, floor_run, repeats)
    return Benchmark("exudyn-step", harness_best / steps, floor_best / steps,
                     EXUDYN_TARGET_RATIO,
                     note=(f"{model.name}, generalized-alpha, {steps} steps of {dt} s, best of "
                           f"{repeats}; harness: simulate() over a 1-cos bump (symbolic road "
                           f"functions, sensors, mapping); floor: the same system and road "
                           f"solved by Exudyn without sensors; both include building it"))


def engine_build_benchmark(engine_name: str, *, vehicle: str = "tractor_semitrailer",
                           repeats: int = 3) -> Benchmark:
    """Time to build a vehicle in an engine from its description and linearise it there.

    The default vehicle is the 9-DOF two-body tractor and semitrailer; the time covers the
    layout, the engine's model, its preloads from the engine's own statics and the matrices
    (``Engine.matrices``), best of ``repeats`` after a warm-up (imports excluded). The
    baseline is not a measurement but the budget of issue 17 (1 s), so the ratio is the share
    of the budget used.

    Parameters
    ----------
    engine_name : str
        A registered engine (``"mujoco"``, ``"exudyn"``).
    vehicle : str
        A shipped vehicle.
    repeats : int
        Timed runs [-].
    """
    from harness.engines import engine

    model = load_vehicle(vehicle)
    adapter = engine(engine_name)
    adapter.matrices(model)
    seconds = _best(lambda: adapter.matrices(model), repeats)
    return Benchmark(f"engine-build-{engine_name}", seconds, ENGINE_BUILD_BUDGET, 1.0,
                     note=(f"{vehicle} ({len(model.coordinates)} DOF, {len(model.bodies)} "
                           f"bodies): build from the description, preload, linearise; best of "
                           f"{repeats}; baseline = the {ENGINE_BUILD_BUDGET:g} s budget"))


def _drake_step() -> Benchmark:
    from harness.engines.drake.bench import drake_step

    return drake_step()


def _sweep() -> Benchmark:
    from harness.sweep.benchmark import sweep_benchmark

    return sweep_benchmark()


def _nightly_jobs() -> Benchmark:
    from harness.nightly.jobsbench import jobs_benchmark

    return jobs_benchmark()


def _assemble() -> Benchmark:
    scaling = assembly_scaling()
    last = scaling.costs[-1]
    return Benchmark("assemble", last.seconds, last.baseline_seconds, ASSEMBLE_TARGET_RATIO,
                     f"ratio at n = {last.n}; {scaling.describe()}")


def _linear_modal() -> Benchmark:
    half, chain = response_costs()
    return Benchmark("linear-modal", half.exact, min(half.lsim, half.ivp), RESPONSE_TARGET_RATIO,
                     f"against the faster of lsim and solve_ivp; {describe(half, chain)}")


BENCHMARKS: dict[str, Callable[[], Benchmark]] = {
    "mujoco-step": mujoco_step_benchmark,
    "mujoco-step-euler": lambda: mujoco_step_benchmark(integrator="euler"),
    "mujoco-step-implicitfast": lambda: mujoco_step_benchmark(integrator="implicitfast"),
    "exudyn-step": exudyn_step_benchmark,
    "drake-step": _drake_step,
    "engine-build-mujoco": lambda: engine_build_benchmark("mujoco"),
    "engine-build-exudyn": lambda: engine_build_benchmark("exudyn"),
    "engine-build-drake": lambda: engine_build_benchmark("drake"),
    "linear-response": linear_response_benchmark,
    "sweep": _sweep,
    "assemble": _assemble,
    "linear-modal": _linear_modal,
    "nightly": lambda: __import__("harness.nightly.floor", fromlist=["_"]).nightly_floor(),
    "nightly-jobs": _nightly_jobs,
}


def run_benchmarks(names: list[str] | None = None) -> list[Benchmark]:
    """Run the named benchmarks (all by default)."""
    names = names or list(BENCHMARKS)
    for name in names:
        if name not in BENCHMARKS:
            raise BadInput(f"--only {name}: no such benchmark (known: {' '.join(BENCHMARKS)})")
    return [BENCHMARKS[name]() for name in names]
