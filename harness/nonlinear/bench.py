"""``crosscheck bench --only nonlinear-derive | nonlinear-integrate``: the exact reference's
cost against the budgets issue 26 sets.

The budgets are absolute, not relative to another way of doing the same thing (no other
implementation of these equations exists to compare with), so each benchmark's baseline is its
budget and its ratio the share of the budget used (target at most 1):

- ``nonlinear-derive``: deriving and compiling the tractor-semitrailer's equations (9
  coordinates), budget 10 s, CPU time of this process from empty caches;
- ``nonlinear-integrate``: 10 s of the half car over its shipped bump, each of the two methods
  (DOP853, Radau), budget 10 s each; the slower is reported, both are in the note.

CPU time (``time.process_time``) rather than wall time: the figure a loaded machine disturbs
least.
"""

from __future__ import annotations

import dataclasses
import time

import numpy as np

from harness.timing import Benchmark

__all__ = ["DERIVE_BUDGET", "INTEGRATE_BUDGET", "derive_benchmark", "integrate_benchmark"]

#: Deriving and compiling the 9-DOF vehicle's equations [s].
DERIVE_BUDGET = 10.0
#: 10 s of the half car, per method [s].
INTEGRATE_BUDGET = 10.0
#: Simulated time of the integration benchmark [s].
SIMULATED = 10.0


def derive_benchmark() -> Benchmark:
    """The tractor-semitrailer's equations derived and compiled, from empty caches."""
    from harness.model.zoo import load_vehicle
    from harness.nonlinear import compiled as compiled_module
    from harness.nonlinear import equations

    model = load_vehicle("tractor_semitrailer")
    start = time.process_time()
    compiled_module._compile(equations._derive(model))
    seconds = time.process_time() - start
    return Benchmark("nonlinear-derive", seconds, DERIVE_BUDGET, 1.0,
                     "tractor_semitrailer: derive + compile, CPU s; the baseline is the budget")


def integrate_benchmark() -> Benchmark:
    """10 s of the half car over bump-10 by each method, on a 1 ms output grid."""
    from harness.inputs.scenarios import get_scenario
    from harness.model.zoo import load_vehicle
    from harness.nonlinear.compiled import compiled
    from harness.nonlinear.equations import derive
    from harness.nonlinear.integrate import METHODS, STANDARD_GRAVITY, trajectory
    from harness.nonlinear.kinks import kink_times
    from harness.nonlinear.statics import statics

    model = load_vehicle("half_car")
    scenario = dataclasses.replace(get_scenario("bump-10"), duration=SIMULATED)
    excitation = scenario.excitation(model)
    t = np.arange(round(SIMULATED / scenario.dt) + 1) * scenario.dt
    equations = derive(model)
    held = statics(model, equations, compiled(equations), STANDARD_GRAVITY)
    seconds = {}
    for method in METHODS:
        start = time.process_time()
        trajectory(model, excitation, t, constants=held.constants, method=method,
                   kinks=kink_times(scenario, model), pose=held.pose)
        seconds[method] = time.process_time() - start
    note = ", ".join(f"{m} {s:.2f} s" for m, s in seconds.items())
    return Benchmark("nonlinear-integrate", max(seconds.values()), INTEGRATE_BUDGET, 1.0,
                     f"half_car, {SIMULATED:g} s of bump-10, CPU s: {note}; the baseline is "
                     "the budget per method")
