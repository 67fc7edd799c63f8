"""``crosscheck bench --only nightly``: the default nightly job against its physical floor, both
measured in one run.

The job is ``python -m harness run`` in a fresh interpreter (its imports counted), in a
recording mode: the registry hands out each engine wrapped so that every ``simulate`` call
(engine, model, duration, step, integrator and the road it was given, sampled on the half-step
grid) is written to a file, and every ``exact_response`` call (matrices, duration, step,
substeps) likewise. The floor is then, measured in this run:

- the job's imports: a fresh interpreter importing numpy, scipy.linalg, mujoco, exudyn and the
  pydrake modules the Drake engine imports;
- every recorded engine call again, by the engine's own fastest way: ``mujoco.rollout`` on the
  compiled model with the road driven by its actuators, Exudyn's own solver with the road as
  its symbolic user functions and no sensors, Drake's own ``Simulator`` on the plant with a
  ``TrajectorySource`` road (``harness.engines.drake.bench``); the same models, steps,
  durations, integrators, and the same road samples;
- every recorded linear reference again (``exact_response`` of the same matrices, duration,
  step and substeps, on a closed-form road: the recursion, not the road, is the floor).

The calls come from the job itself, so the floor follows the job when it changes (a new stage,
the sensitivity study, a longer ladder). The job's peak memory is that of all its processes
together (the job's, its computation's, any workers), sampled while it runs
(``harness.nightly.footprint``): the target holds the sum of their PSS. The time spent
recording is measured in the job and taken off its wall time.
"""

from __future__ import annotations

import dataclasses
import json
import os
import pickle
import subprocess
import sys
import tempfile
import time
from collections.abc import Callable
from pathlib import Path

import numpy as np

from harness.nightly.footprint import Footprint, Sampler

__all__ = ["NIGHTLY_TARGET_RATIO", "PEAK_RSS_TARGET_MB", "Call", "Floor", "nightly_floor"]

#: The job may cost at most this many times its floor (issue 16 item 1).
NIGHTLY_TARGET_RATIO = 3.0
#: The job's peak memory, its processes' PSS summed, must stay below this [MB] (issue 16
#: item 1).
PEAK_RSS_TARGET_MB = 400.0
#: What the job imports for the engines and the linear algebra (the Drake engine's modules).
FLOOR_IMPORTS = ("numpy", "scipy.linalg", "mujoco", "exudyn", "pydrake.systems.analysis",
                 "pydrake.multibody.plant", "pydrake.systems.primitives",
                 "pydrake.trajectories")
#: Environment variable naming the file a recording job writes its calls to.
_CALLS = "CROSSCHECK_FLOOR_CALLS"


@dataclasses.dataclass(frozen=True)
class Call:
    """One simulate (``engine`` set) or exact_response (``matrices`` set) call of the job.

    Parameters
    ----------
    engine : str or None
    model : Model or None
    matrices : Matrices or None
    t_end, dt : float
        Duration and step [s].
    integrator : str or None
        The engine's integrator by name (None: its default).
    substeps : int
        The reference's input samples per step [-].
    road : InputSample or None
        The road given to the engine at ``t = k dt / 2``, k = 0 .. 2 steps.
    seconds : float
        Wall time of the call in the job [s].
    """

    engine: str | None
    model: object
    matrices: object
    t_end: float
    dt: float
    integrator: str | None
    substeps: int
    road: object
    seconds: float


# -- the recording job (runs in the child interpreter) ---------------------------------------
class _Recorder:
    """Appends every call to a pickle stream, then the time spent recording it [s] (a float).

    Each write is flushed: the calls are made in the job's computation process, a fork of the
    one that opened the stream, which exits without flushing what it inherited.
    """

    def __init__(self, path: str) -> None:
        self.file = open(path, "wb")  # noqa: SIM115 - open for the job's lifetime

    def write(self, call: Call, started: float) -> None:
        pickle.dump(call, self.file)
        pickle.dump(time.perf_counter() - started, self.file)
        self.file.flush()


class _RecordedEngine:
    """An engine whose ``simulate`` calls are recorded; everything else is the engine's."""

    def __init__(self, inner, recorder: _Recorder) -> None:
        self._inner, self._recorder = inner, recorder

    def __getattr__(self, name: str):
        return getattr(self._inner, name)

    def simulate(self, model, excitation, *, t_end, dt, integrator=None):
        start = time.perf_counter()
        response = self._inner.simulate(model, excitation, t_end=t_end, dt=dt,
                                        integrator=integrator)
        seconds = time.perf_counter() - start
        started = time.perf_counter()
        steps = round(t_end / dt)
        road = excitation(np.arange(2 * steps + 1) * (dt / 2))
        name = getattr(integrator, "value", integrator)
        self._recorder.write(Call(self._inner.name, model, None, float(t_end), float(dt),
                                  name, 1, road, seconds), started)
        return response


def _install(recorder: _Recorder) -> None:
    """Wrap every registered engine and ``exact_response`` before anything imports them."""
    from harness import engines
    from harness.analysis import linear

    for name in engines.engine_names():
        engines.register(name, lambda n=name: _RecordedEngine(_load(n), recorder))
    exact = linear.exact_response

    def recorded(matrices, excitation, *, t_end, dt, substeps=1):
        start = time.perf_counter()
        response = exact(matrices, excitation, t_end=t_end, dt=dt, substeps=substeps)
        seconds, started = time.perf_counter() - start, time.perf_counter()
        recorder.write(Call(None, None, matrices, float(t_end), float(dt), None, substeps,
                            None, seconds), started)
        return response

    linear.exact_response = recorded


def _load(name: str):
    """The engine object its package exports (the registry now hands out the recorded one)."""
    import importlib

    return importlib.import_module(f"harness.engines.{name}").ENGINE


def _child(argv: list[str]) -> int:
    recorder = _Recorder(os.environ[_CALLS])
    _install(recorder)
    from harness.cli import main

    try:
        return main(argv)
    finally:
        recorder.file.close()


# -- the benchmark (runs in the parent) -------------------------------------------------------
@dataclasses.dataclass(frozen=True)
class Floor:
    """The job and its floor, measured in one run.

    Parameters
    ----------
    job_seconds : float
        Wall time of ``python -m harness run`` less the time spent recording [s].
    stages : dict of str to float
        The job's ``timings_s`` from its summary.json [s].
    memory : Footprint
        The job's processes' peak memory together.
    imports, engines, references : float
        The floor's parts [s]: imports, engine steps (by engine in ``by_engine``), references.
    by_engine : dict of str to float
    calls : int
        Engine calls replayed [-].
    """

    job_seconds: float
    stages: dict
    memory: Footprint
    imports: float
    engines: float
    references: float
    by_engine: dict
    calls: int

    @property
    def seconds(self) -> float:
        """The floor [s]."""
        return self.imports + self.engines + self.references

    def describe(self) -> str:
        stages = ", ".join(f"{k} {v:.1f}" for k, v in self.stages.items())
        engines = ", ".join(f"{k} {v:.2f}" for k, v in self.by_engine.items())
        return (f"job {self.job_seconds:.1f} s (stages: {stages}); floor {self.seconds:.1f} s "
                f"= imports {self.imports:.2f} + {self.calls} engine calls {self.engines:.2f} "
                f"({engines}) + linear references {self.references:.2f}; peak memory "
                f"{self.memory.describe()} (target < {PEAK_RSS_TARGET_MB:.0f} MB PSS)")


def _run_job(folder: Path, calls: Path, extra: tuple[str, ...]
             ) -> tuple[float, Footprint, dict, list[Call]]:
    """The recording job in a fresh interpreter: (wall time less recording [s], its
    processes' peak memory, its timings, its calls)."""
    env = {**os.environ, _CALLS: str(calls)}
    command = [sys.executable, "-c", "import sys; from harness.nightly.floor import _child; "
               "sys.exit(_child(sys.argv[1:]))", "run", "--out", str(folder / "run"),
               "--history", str(folder / "history.jsonl"), *extra]
    start = time.perf_counter()
    with tempfile.TemporaryFile("w+") as stderr:
        job = subprocess.Popen(command, env=env, stdout=subprocess.DEVNULL, stderr=stderr)
        with Sampler(job.pid) as sampler:
            code = job.wait()
        wall = time.perf_counter() - start
        if code not in (0, 1):
            stderr.seek(0)
            raise RuntimeError(f"the nightly job exited {code}: "
                               f"{stderr.read().strip().splitlines()[-1:]}")
    recorded, overhead = _read_calls(calls)
    summary = json.loads((folder / "run" / "summary.json").read_text())
    return wall - overhead, sampler.footprint, summary.get("timings_s", {}), recorded


def _read_calls(path: Path) -> tuple[list[Call], float]:
    """The calls in the stream and the time spent recording them [s]."""
    calls, overhead = [], 0.0
    with path.open("rb") as stream:
        while True:
            try:
                item = pickle.load(stream)  # noqa: S301 - our own file, written just now
            except EOFError:
                return calls, overhead
            if isinstance(item, Call):
                calls.append(item)
            else:
                overhead += item


def _imports() -> float:
    start = time.perf_counter()
    subprocess.run([sys.executable, "-c", "import " + ", ".join(FLOOR_IMPORTS)], check=True)
    return time.perf_counter() - start


def _table(call: Call):
    """The recorded road as an excitation, exact at the half steps (all any engine asks)."""
    from harness.inputs.excitation import Excitation, InputSample

    road, t = call.road, np.arange(len(call.road.u)) * (call.dt / 2)

    def function(times):
        return InputSample(*(np.stack([np.interp(times, t, c) for c in a.T], axis=1)
                             for a in (road.u, road.ud, road.udd)))

    return Excitation(call.model.input_names, function, "recorded road")


def _mujoco(call: Call) -> Callable[[], None]:
    """``mujoco.rollout`` of the model ``simulate`` steps (``harness.engines.mujoco.native``)."""
    from harness.engines.mujoco import compiled
    from harness.engines.mujoco.integrate import Integrator
    from harness.engines.mujoco.native import native_rollout

    integrator = Integrator.parse(call.integrator or Integrator.RK4.value)
    return native_rollout(compiled(call.model), _table(call), round(call.t_end / call.dt),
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
    u, ud = call.road.u[::2], call.road.ud[::2]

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
    return native_run(build(call.model), _table(call), round(call.t_end / call.dt), call.dt,
                     integrator)


_NATIVE: dict[str, Callable[[Call], Callable[[], None]]] = {
    "mujoco": _mujoco, "exudyn": _exudyn, "drake": _drake}


def _timed(function: Callable[[], object]) -> float:
    start = time.perf_counter()
    function()
    return time.perf_counter() - start


def _reference(call: Call) -> float:
    """``exact_response`` of the recorded matrices, duration, step and substeps, on a
    closed-form road (0.01 m sin 2 pi t on every input)."""
    from harness.analysis.linear import exact_response
    from harness.inputs.excitation import Excitation, InputSample

    m = len(call.matrices.inputs)

    def function(t):
        u = np.repeat(0.01 * np.sin(2 * np.pi * t)[:, None], m, axis=1)
        ud = np.repeat(0.02 * np.pi * np.cos(2 * np.pi * t)[:, None], m, axis=1)
        return InputSample(u, ud, -(2 * np.pi) ** 2 * u)

    road = Excitation(call.matrices.inputs, function, "sine")
    return _timed(lambda: exact_response(call.matrices, road, t_end=call.t_end, dt=call.dt,
                                         substeps=call.substeps))


def measure(extra: tuple[str, ...] = ()) -> Floor:
    """Run the default job (``extra``: more ``crosscheck run`` options) and its floor."""
    with tempfile.TemporaryDirectory(prefix="crosscheck-floor-") as tmp:
        folder = Path(tmp)
        calls_path = folder / "calls.pickle"
        job, peak, stages, calls = _run_job(folder, calls_path, extra)
    imports = _imports()
    by_engine: dict[str, float] = {}
    engine_calls = [c for c in calls if c.engine is not None]
    for call in engine_calls:
        run = _NATIVE[call.engine](call)
        by_engine[call.engine] = by_engine.get(call.engine, 0.0) + _timed(run)
    references = sum(_reference(c) for c in calls if c.engine is None)
    return Floor(job, dict(stages), peak, imports, sum(by_engine.values()), references,
                 by_engine, len(engine_calls))


def nightly_floor():
    """The ``nightly`` benchmark: the default job against its floor (``Floor``)."""
    from harness.benchmarks import Benchmark

    floor = measure()
    return Benchmark("nightly", floor.job_seconds, floor.seconds, NIGHTLY_TARGET_RATIO,
                     floor.describe())
