"""``engine-build-*``: building and linearising a vehicle in an engine; the road the engines'
step benchmarks share."""

from __future__ import annotations

from harness.engines import engine
from harness.inputs.excitation import Excitation
from harness.inputs.profiles import OneMinusCosine
from harness.inputs.road import excitation
from harness.model.description import Model
from harness.model.zoo import load_vehicle
from harness.timing import Benchmark, best

__all__ = ["ENGINE_BUILD_BUDGET", "bench_road", "engine_build_benchmark"]

#: Building and linearising a 9-DOF two-body vehicle in an engine must take less [s].
ENGINE_BUILD_BUDGET = 1.0


def bench_road(model: Model) -> Excitation:
    """A smooth 1-cos bump, 5 cm high and 2 m long, met by the front tyre at 0.5 s at 10 m/s."""
    return excitation(OneMinusCosine(height=0.05, length=2.0, start=5.0), model, 10.0)


def engine_build_benchmark(engine_name: str, *, vehicle: str = "tractor_semitrailer",
                           repeats: int = 3) -> Benchmark:
    """Time to build a vehicle in an engine from its description and linearise it there.

    The default vehicle is the 9-DOF two-body tractor and semitrailer; the time covers the
    layout, the engine's model, its preloads from the engine's own statics and the matrices
    (``Engine.matrices``), best of ``repeats`` after a warm-up (imports excluded). The
    baseline is not a measurement but the build budget (1 s), so the ratio is the share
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
    model = load_vehicle(vehicle)
    adapter = engine(engine_name)
    adapter.matrices(model)
    seconds = best(lambda: adapter.matrices(model), repeats)
    return Benchmark(f"engine-build-{engine_name}", seconds, ENGINE_BUILD_BUDGET, 1.0,
                     note=(f"{vehicle} ({len(model.coordinates)} DOF, {len(model.bodies)} "
                           f"bodies): build from the description, preload, linearise; best of "
                           f"{repeats}; baseline = the {ENGINE_BUILD_BUDGET:g} s budget"))
