"""``crosscheck bench --only nightly``: the default nightly job against its floor, both measured
in one run, in the benchmark's own fresh interpreter (``harness.benchmarks``).

The job is ``harness.nightly.job.job`` on the default configuration, its imports included:
the interpreter has loaded nothing of the computation when it starts. The floor is what no
harness could avoid:

- the imports: a fresh interpreter importing numpy, scipy.linalg, mujoco, exudyn and the
  pydrake modules the Drake engine imports;
- every engine call the job makes, taken again right after it by the engine's own fastest way
  on the same model, road, step, duration and integrator: ``mujoco.rollout`` of the model the
  step loop steps, Exudyn's own solver with the road as symbolic user functions and no
  sensors, Drake's own ``Simulator`` with a ``TrajectorySource`` road
  (``harness.engines.drake.bench``).

The calls are seen through the registry's own plug-in point (``harness.engines.register``):
each engine is registered wrapped, its ``simulate`` followed by its native counterpart, whose
time goes into the floor and is taken off the job's wall time. The job's references, linear
and nonlinear (the exact motion of the bump's work-precision ladder, of a vehicle off the
pitch axes), and everything else it does are its own cost. Peak memory is reported
(``ru_maxrss`` of this process), not targeted.
"""

from __future__ import annotations

import dataclasses
import resource
import subprocess
import sys
import tempfile
import time
from collections.abc import Callable
from pathlib import Path

import numpy as np

from harness.timing import Benchmark

__all__ = ["NIGHTLY_TARGET_RATIO", "Call", "Floor", "measure", "nightly_floor"]

#: The job may cost at most this many times its floor.
NIGHTLY_TARGET_RATIO = 3.0
#: What the job imports for the engines and the linear algebra (the Drake engine's modules).
FLOOR_IMPORTS = ("numpy", "scipy.linalg", "mujoco", "exudyn", "pydrake.systems.analysis",
                 "pydrake.multibody.plant", "pydrake.systems.primitives",
                 "pydrake.trajectories")


@dataclasses.dataclass(frozen=True)
class Call:
    """One ``simulate`` call of the job: engine, model, road, duration and step [s]."""

    engine: str
    model: object
    excitation: object
    t_end: float
    dt: float
    integrator: str | None


@dataclasses.dataclass
class _Tally:
    """What the floored engines measured: native seconds by engine, the time spent measuring
    them (prepare and run) [s], and the calls [-]."""

    by_engine: dict = dataclasses.field(default_factory=dict)
    measuring: float = 0.0
    calls: int = 0


class _Floored:
    """An engine whose every ``simulate`` is followed by its native counterpart, timed."""

    def __init__(self, inner, tally: _Tally) -> None:
        self._inner, self._tally = inner, tally

    def __getattr__(self, name: str):
        return getattr(self._inner, name)

    def simulate(self, model, excitation, *, t_end, dt, integrator=None):
        response = self._inner.simulate(model, excitation, t_end=t_end, dt=dt,
                                        integrator=integrator)
        call = Call(self._inner.name, model, excitation, float(t_end), float(dt),
                    getattr(integrator, "value", integrator))
        start = time.perf_counter()
        run = _NATIVE[call.engine](call)
        prepared = time.perf_counter()
        run()
        done = time.perf_counter()
        tally = self._tally
        tally.by_engine[call.engine] = tally.by_engine.get(call.engine, 0.0) + done - prepared
        tally.measuring += done - start
        tally.calls += 1
        return response


def _mujoco(call: Call) -> Callable[[], None]:
    """``mujoco.rollout`` of the model ``simulate`` steps (``harness.engines.mujoco.native``)."""
    from harness.engines.mujoco import compiled
    from harness.engines.mujoco.integrate import Integrator
    from harness.engines.mujoco.native import native_rollout

    integrator = Integrator.parse(call.integrator or Integrator.RK4.value)
    return native_rollout(compiled(call.model), call.excitation, round(call.t_end / call.dt),
                          call.dt, integrator)


def _exudyn(call: Call) -> Callable[[], None]:
    """Exudyn's own solver on the same system and road (symbolic user functions), no sensors;
    building the system is part of it, as Exudyn cannot reset a solved system."""
    from exudyn_models.roads import RoadTable
    from harness.engines.exudyn import build
    from harness.engines.exudyn.integrate import Integrator, integration_settings, solver_type
    from harness.engines.exudyn.system import quiet

    integrator = Integrator(call.integrator or Integrator.GENERALIZED_ALPHA.value)
    steps = round(call.t_end / call.dt)
    sample = call.excitation(np.arange(steps + 1) * call.dt)
    u, ud = sample.u, sample.ud

    def once() -> None:
        system = build(call.model, road=RoadTable(call.dt, u, ud))
        with quiet():
            system.mbs.SolveDynamic(integration_settings(integrator, steps, call.dt,
                                                         sensors=False),
                                    solverType=solver_type(integrator))

    return once


def _drake(call: Call) -> Callable[[], None]:
    """Drake's own Simulator on the plant, the road a TrajectorySource (timed: AdvanceTo)."""
    from harness.engines.drake.bench import native_run
    from harness.engines.drake.build import build
    from harness.engines.drake.integrate import Integrator

    integrator = Integrator(call.integrator or Integrator.RK3_FIXED.value)
    return native_run(build(call.model), call.excitation, round(call.t_end / call.dt), call.dt,
                     integrator)


_NATIVE: dict[str, Callable[[Call], Callable[[], None]]] = {
    "mujoco": _mujoco, "exudyn": _exudyn, "drake": _drake}


@dataclasses.dataclass(frozen=True)
class Floor:
    """The job and its floor, measured in one run.

    Parameters
    ----------
    job_seconds : float
        Wall time of the job less the time spent measuring the floor's engine calls [s].
    stages : dict of str to float
        The job's ``timings_s`` from its summary.json [s].
    peak_rss_mb : float
        This process's peak resident memory, the job's included [MB].
    imports : float
        The floor's imports [s].
    by_engine : dict of str to float
        The floor's engine calls by engine [s].
    calls : int
        Engine calls [-].
    """

    job_seconds: float
    stages: dict
    peak_rss_mb: float
    imports: float
    by_engine: dict
    calls: int

    @property
    def seconds(self) -> float:
        """The floor [s]."""
        return self.imports + sum(self.by_engine.values())

    def describe(self) -> str:
        stages = ", ".join(f"{k} {v:.1f}" for k, v in self.stages.items())
        engines = ", ".join(f"{k} {v:.2f}" for k, v in self.by_engine.items())
        return (f"job {self.job_seconds:.1f} s (stages: {stages}); floor {self.seconds:.1f} s "
                f"= imports {self.imports:.2f} + {self.calls} engine calls "
                f"{sum(self.by_engine.values()):.2f} ({engines}); peak memory "
                f"{self.peak_rss_mb:.0f} MB RSS")


def _imports() -> float:
    start = time.perf_counter()
    subprocess.run([sys.executable, "-c", "import " + ", ".join(FLOOR_IMPORTS)], check=True)
    return time.perf_counter() - start


def measure(config=None) -> Floor:
    """Run the job (default: the default nightly) with its engines floored, then the imports."""
    import json

    from harness import engines
    from harness.nightly.config import RunConfig
    from harness.nightly.job import job

    tally = _Tally()
    inner = {name: engines.engine(name) for name in engines.engine_names()}
    for name, engine in inner.items():
        engines.register(name, lambda engine=engine: _Floored(engine, tally))
    try:
        with tempfile.TemporaryDirectory(prefix="crosscheck-floor-") as tmp:
            start = time.perf_counter()
            job(config or RunConfig(), out=str(Path(tmp) / "run"),
                history=str(Path(tmp) / "history.jsonl"))
            wall = time.perf_counter() - start
            stages = json.loads((Path(tmp) / "run" / "summary.json").read_text())["timings_s"]
    finally:
        for name, engine in inner.items():
            engines.register(name, lambda engine=engine: engine)
    peak = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024.0
    return Floor(wall - tally.measuring, dict(stages), peak, _imports(), tally.by_engine,
                 tally.calls)


def nightly_floor() -> Benchmark:
    """The ``nightly`` benchmark: the default job against its floor (``Floor``)."""
    floor = measure()
    return Benchmark("nightly", floor.job_seconds, floor.seconds, NIGHTLY_TARGET_RATIO,
                     floor.describe())
