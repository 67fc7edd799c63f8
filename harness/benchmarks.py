"""The benchmark suite behind ``crosscheck bench``: each benchmark in a fresh interpreter.

Each benchmark lives beside what it times and returns a ``harness.timing.Benchmark`` (both
times measured in one run and the ratio it aims to stay under). ``run_benchmarks`` runs each
in a child interpreter of its own (``python -m harness.benchmarks NAME``), so every one starts
from a clean state: no cluster, pool, cache or allocator state of an earlier benchmark is
still alive, and a benchmark's figure is the same whether it runs alone or in the suite.
"""

from __future__ import annotations

import importlib
import json
import subprocess
import sys

from harness.errors import BadInput
from harness.timing import Benchmark

__all__ = ["BENCHMARKS", "run_benchmark", "run_benchmarks"]

#: Each benchmark: (module, function, keyword arguments).
BENCHMARKS: dict[str, tuple[str, str, dict]] = {
    "mujoco-step": ("harness.engines.mujoco.bench", "mujoco_step_benchmark", {}),
    "mujoco-step-euler": ("harness.engines.mujoco.bench", "mujoco_step_benchmark",
                          {"integrator": "euler"}),
    "mujoco-step-implicitfast": ("harness.engines.mujoco.bench", "mujoco_step_benchmark",
                                 {"integrator": "implicitfast"}),
    "exudyn-step": ("harness.engines.exudyn.bench", "exudyn_step_benchmark", {}),
    "drake-step": ("harness.engines.drake.bench", "drake_step", {}),
    "engine-build-mujoco": ("harness.engines.bench", "engine_build_benchmark",
                            {"engine_name": "mujoco"}),
    "engine-build-exudyn": ("harness.engines.bench", "engine_build_benchmark",
                            {"engine_name": "exudyn"}),
    "engine-build-drake": ("harness.engines.bench", "engine_build_benchmark",
                           {"engine_name": "drake"}),
    "linear-response": ("harness.analysis.benchmark", "linear_response_benchmark", {}),
    "linear-modal": ("harness.analysis.benchmark", "linear_modal_benchmark", {}),
    "assemble": ("harness.equations.scaling", "assemble_benchmark", {}),
    "sweep": ("harness.sweep.benchmark", "sweep_benchmark", {}),
    "nightly": ("harness.nightly.floor", "nightly_floor", {}),
    "nonlinear-derive": ("harness.nonlinear.bench", "derive_benchmark", {}),
    "nonlinear-integrate": ("harness.nonlinear.bench", "integrate_benchmark", {}),
    "nightly-jobs": ("harness.nightly.jobsbench", "jobs_benchmark", {}),
}


def run_benchmark(name: str) -> Benchmark:
    """Run one benchmark in this process."""
    module, function, kwargs = BENCHMARKS[name]
    return getattr(importlib.import_module(module), function)(**kwargs)


def _check(names: list[str]) -> None:
    for name in names:
        if name not in BENCHMARKS:
            raise BadInput(f"--only {name}: no such benchmark (known: {' '.join(BENCHMARKS)})")


def run_benchmarks(names: list[str] | None = None) -> list[Benchmark]:
    """Run the named benchmarks (all by default), each in a fresh interpreter.

    Raises
    ------
    BadInput
        For an unknown name, before anything runs.
    RuntimeError
        When a benchmark's interpreter fails (its last line of stderr).
    """
    names = names or list(BENCHMARKS)
    _check(names)
    out = []
    for name in names:
        child = subprocess.run([sys.executable, "-m", "harness.benchmarks", name],
                               capture_output=True, text=True, check=False)
        if child.returncode:
            last = (child.stderr.strip().splitlines() or ["no output"])[-1]
            raise RuntimeError(f"benchmark {name} failed: {last}")
        out.append(Benchmark.from_json(json.loads(child.stdout.strip().splitlines()[-1])))
    return out


if __name__ == "__main__":
    print(json.dumps(run_benchmark(sys.argv[1]).to_json()))
