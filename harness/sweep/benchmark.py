"""``crosscheck bench --only sweep``: tasks per second on 1 and 2 local workers, one run each.

The same population (vehicles x 2 scenarios x 2 engines at each scenario's step, the mix of
the 1,000-vehicle target sweep) runs on a LocalCluster of one worker and of two; each cluster
is warmed up first (imports, one case per worker) so that only the sweep is timed. The
benchmark's ratio is t(2 workers) / t(1 worker): linear scaling is 0.5, and the target of at
least 0.8 of linear is a ratio of at most 1 / (2 x 0.8) = 0.625.
"""

from __future__ import annotations

import os
import tempfile
from pathlib import Path

from harness.benchmarks import Benchmark
from harness.sweep.plan import SweepSpec, plan
from harness.sweep.population import Population, Range, Scale
from harness.sweep.runner import connect, run_sweep

__all__ = ["SCALING_TARGET", "sweep_benchmark"]

#: Fraction of linear speed-up from 1 to 2 workers the sweep must reach (issue 15).
SCALING_TARGET = 0.8
#: The target sweep: 1,000 vehicles x 2 scenarios x 2 engines, in under 10 minutes.
TARGET_TASKS, TARGET_SECONDS = 1000 * 2 * 2, 600.0


def _spec(size: int, seed: int) -> SweepSpec:
    ranges = (Range("c1", 1.0e5, 4.0e5, Scale.LOG), Range("c2", 1.0e5, 4.0e5, Scale.LOG),
              Range("k3", 800.0, 3000.0), Range("k4", 800.0, 3000.0),
              Range("m3", 500.0, 800.0))
    return SweepSpec(Population(ranges, size, seed), ("bump-10", "smooth-bump-10"))


def _timed(workers: int, vehicles: int, folder: Path) -> tuple[float, int]:
    """Seconds and rows of the sweep on a warmed-up cluster of ``workers`` processes."""
    with connect(None, workers) as client:
        warm = _spec(workers, seed=99)
        cases = plan(warm, warm.base_model())
        client.gather(client.map(_warm_case, cases[:workers], pure=False))
        run = run_sweep(_spec(vehicles, seed=1), out=folder, client=client, progress=False)
    return run.seconds, run.written


def _warm_case(case):
    from harness.model.zoo import load_vehicle
    from harness.sweep.compute import run_case

    return len(run_case(case, load_vehicle()))


def sweep_benchmark(vehicles: int = 16) -> Benchmark:
    """Time ``vehicles`` x 2 scenarios x 2 engines on 1 and on 2 workers."""
    load_before = os.getloadavg()[0]
    with tempfile.TemporaryDirectory(prefix="crosscheck-sweep-bench-") as tmp:
        one, rows = _timed(1, vehicles, Path(tmp) / "one")
        two, rows_two = _timed(2, vehicles, Path(tmp) / "two")
    rate1, rate2 = rows / one, rows_two / two
    scaling = rate2 / (2 * rate1)
    estimate = TARGET_TASKS / rate2
    return Benchmark(
        "sweep", two, one, 1 / (2 * SCALING_TARGET),
        f"{vehicles} half cars x bump-10, smooth-bump-10 x mujoco rk4, exudyn generalized-alpha "
        f"at dt 1e-3 ({rows} tasks): {rate1:.2f} tasks/s on 1 worker, {rate2:.2f} on 2, "
        f"scaling {scaling:.2f} of linear (target >= {SCALING_TARGET}); 1,000 x 2 x 2 "
        f"estimated {estimate:.0f} s at this rate (target < {TARGET_SECONDS:.0f} s); load "
        f"average {load_before:.1f} before, {os.getloadavg()[0]:.1f} after, "
        f"{os.cpu_count()} cores")
