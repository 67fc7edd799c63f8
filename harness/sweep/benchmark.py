"""``crosscheck bench --only sweep``: tasks per second on 1 and on 2 local workers, one run.

One task list (half cars x bump-10, smooth-bump-10 x mujoco, exudyn at each scenario's step:
the mix of the 1,000 x 2 x 2 target sweep) runs on a LocalCluster of one worker and on one of
two. Both clusters are started and warmed up before anything is timed (every worker has run one
case of another population: imports, engine libraries, first calls), every worker has one BLAS
thread (read back with threadpoolctl), and the two are timed alternately, 1 2 2 1 ..., so that
a burst of load from other processes does not fall on one side only; the fastest round of each
counts.

The benchmark's ratio is t(2 workers) / t(1 worker) on the same tasks: linear scaling is 0.5,
the target of at least 0.8 of linear a ratio of at most 1 / (2 x 0.8) = 0.625. What the
scaling is made of is printed beside it: with ``c_n`` the workers' CPU seconds per task and
``u_n = c_n x tasks / (n x wall)`` the share of n cores the workers had,

    scaling = rate_2 / (2 rate_1) = (u_2 / u_1) x (c_1 / c_2)

exactly: ``u_2 / u_1`` is lost to cores the workers did not get (the scheduler and the client
share the machine's two cores with them, other processes the load average says, the last case
running alone), ``c_1 / c_2`` to work that costs more when two run at once (shared cache and
memory bandwidth). On a machine loaded by other work the first factor is the load's, not the
sweep's; the note also gives what the two factors predict for two otherwise idle cores, where
the workers would lose only the cores the driver process (client and scheduler) uses.

``python -m harness.sweep.benchmark --vehicles 200`` times the target sweep's mix on a subset
and extrapolates its rate to the 1,000 vehicles.
"""

from __future__ import annotations

import argparse
import dataclasses
import os
import tempfile
import time
from pathlib import Path

from harness.sweep.plan import SweepSpec, plan
from harness.sweep.population import Population, Range, Scale
from harness.sweep.runner import connect, run_sweep
from harness.timing import Benchmark

__all__ = ["SCALING_TARGET", "SweepTiming", "sweep_benchmark", "timed_sweep"]

#: Fraction of linear speed-up from 1 to 2 workers the sweep must reach (issue 15).
SCALING_TARGET = 0.8
#: The target sweep: 1,000 vehicles x 2 scenarios x 2 engines, in under 10 minutes.
TARGET_VEHICLES, TARGET_SECONDS = 1000, 600.0
#: Engines and scenarios of the target sweep (each engine's default integrator).
ENGINES, SCENARIOS = ("mujoco", "exudyn"), ("bump-10", "smooth-bump-10")


def benchmark_spec(size: int, seed: int) -> SweepSpec:
    """``size`` half cars with varied tyres, suspension damping and body mass."""
    ranges = (Range("c1", 1.0e5, 4.0e5, Scale.LOG), Range("c2", 1.0e5, 4.0e5, Scale.LOG),
              Range("k3", 800.0, 3000.0), Range("k4", 800.0, 3000.0),
              Range("m3", 500.0, 800.0))
    return SweepSpec(Population(ranges, size, seed), SCENARIOS, ENGINES)


@dataclasses.dataclass(frozen=True)
class SweepTiming:
    """One timed sweep on a warmed-up cluster.

    Parameters
    ----------
    workers : int
    tasks : int
        Rows written.
    seconds : float
        Wall time of the sweep (submission to the last Parquet part) [s].
    worker_cpu : float
        CPU time of all worker processes over the sweep [s].
    driver_cpu : float
        CPU time of the submitting process (client, collection, Parquet; and the scheduler of
        a LocalCluster, which runs in it) [s].
    load : tuple of float
        The 1-minute load average before and after.
    """

    workers: int
    tasks: int
    seconds: float
    worker_cpu: float
    driver_cpu: float
    load: tuple[float, float]

    @property
    def rate(self) -> float:
        """Tasks per second of wall time [1/s]."""
        return self.tasks / self.seconds

    @property
    def cpu_per_task(self) -> float:
        """Worker CPU seconds per task [s]."""
        return self.worker_cpu / self.tasks

    @property
    def utilisation(self) -> float:
        """Share of ``workers`` cores the workers used over the wall time [-]."""
        return self.worker_cpu / (self.workers * self.seconds)


def _worker_cpu(client) -> float:
    return sum(client.run(time.process_time).values())


def _blas_threads() -> int:
    import threadpoolctl

    return max((i["num_threads"] for i in threadpoolctl.threadpool_info()), default=1)


def _warm_case(case):
    from harness.model.zoo import load_vehicle
    from harness.sweep.compute import run_case

    return len(run_case(case, load_vehicle()))


def warm_up(client) -> dict[str, int]:
    """One case on every worker (of a population no timed sweep uses); their BLAS threads."""
    workers = sorted(client.nthreads())
    spec = benchmark_spec(len(workers), seed=99)
    cases = plan(spec, spec.base_model())
    client.gather([client.submit(_warm_case, case, workers=[w], allow_other_workers=False,
                                 pure=False) for w, case in zip(workers, cases, strict=True)])
    return client.run(_blas_threads)


def timed_sweep(client, spec: SweepSpec, out: Path) -> SweepTiming:
    """``spec`` into ``out`` on ``client``'s (warmed-up) cluster, with its CPU times."""
    load = os.getloadavg()[0]
    workers, driver = _worker_cpu(client), time.process_time()
    run = run_sweep(spec, out=out, client=client, progress=False)
    driver, workers = time.process_time() - driver, _worker_cpu(client) - workers
    return SweepTiming(run.workers, run.written, run.seconds, workers, driver,
                       (load, os.getloadavg()[0]))


def _describe(t: SweepTiming) -> str:
    return (f"{t.workers} worker(s): {t.rate:.2f} tasks/s, {t.cpu_per_task * 1e3:.0f} ms "
            f"worker CPU per task, workers used {t.utilisation:.0%} of {t.workers} core(s), "
            f"driver CPU {t.driver_cpu / t.tasks * 1e3:.1f} ms per task, load "
            f"{t.load[0]:.1f}->{t.load[1]:.1f}")


def sweep_benchmark(vehicles: int = 24, rounds: int = 2) -> Benchmark:
    """Time ``vehicles`` x 2 scenarios x 2 engines on 1 and on 2 workers, alternately."""
    spec = benchmark_spec(vehicles, seed=1)
    order = [n for r in range(rounds) for n in ((1, 2) if r % 2 == 0 else (2, 1))]
    timings: dict[int, list[SweepTiming]] = {1: [], 2: []}
    with tempfile.TemporaryDirectory(prefix="crosscheck-sweep-bench-") as tmp, \
            connect(None, 1) as one, connect(None, 2) as two:
        clients = {1: one, 2: two}
        blas = {**warm_up(one), **warm_up(two)}
        for i, n in enumerate(order):
            timings[n].append(timed_sweep(clients[n], spec, Path(tmp) / f"run-{i}"))
    best = {n: max(ts, key=lambda t: t.rate) for n, ts in timings.items()}
    b1, b2 = best[1], best[2]
    scaling = b2.rate / (2 * b1.rate)
    estimate = TARGET_VEHICLES * len(SCENARIOS) * len(ENGINES) / b2.rate
    rates = {n: " ".join(f"{t.rate:.2f}" for t in ts) for n, ts in timings.items()}
    driver_cores = b2.driver_cpu / b2.seconds
    free = b1.cpu_per_task / b2.cpu_per_task * (1 - driver_cores / 2)
    return Benchmark(
        "sweep", b2.seconds, b1.seconds, 1 / (2 * SCALING_TARGET),
        f"{vehicles} half cars x {', '.join(SCENARIOS)} x {', '.join(ENGINES)} (default "
        f"integrators, scenario steps; {b1.tasks} tasks), warm, BLAS threads per worker "
        f"{max(blas.values())}, rounds {' '.join(map(str, order))}, fastest of each: "
        f"{_describe(b1)}; {_describe(b2)}; scaling {scaling:.2f} of linear (target >= "
        f"{SCALING_TARGET}) = utilisation {b2.utilisation / b1.utilisation:.2f} x CPU per "
        f"task {b1.cpu_per_task / b2.cpu_per_task:.2f}; on two otherwise idle cores the "
        f"utilisation would be what the driver leaves, 1 - {driver_cores:.2f}/2, predicting "
        f"{free:.2f} of linear (a prediction, not a measurement); all rounds tasks/s: 1 worker "
        f"{rates[1]}, 2 workers {rates[2]}; 1,000 x 2 x 2 estimated {estimate:.0f} s at the "
        f"2-worker rate (target < {TARGET_SECONDS:.0f} s); {os.cpu_count()} cores")


def main(argv: list[str] | None = None) -> None:
    """Time the target sweep's mix on ``--vehicles`` vehicles; extrapolate to 1,000."""
    parser = argparse.ArgumentParser(prog="python -m harness.sweep.benchmark")
    parser.add_argument("--vehicles", type=int, default=200)
    parser.add_argument("--workers", type=int, default=2)
    args = parser.parse_args(argv)
    spec = benchmark_spec(args.vehicles, seed=1)
    with tempfile.TemporaryDirectory(prefix="crosscheck-sweep-target-") as tmp, \
            connect(None, args.workers) as client:
        blas = warm_up(client)
        t = timed_sweep(client, spec, Path(tmp) / "rows")
    factor = TARGET_VEHICLES / args.vehicles
    print(f"{args.vehicles} vehicles x {len(SCENARIOS)} scenarios x {len(ENGINES)} engines = "
          f"{t.tasks} tasks in {t.seconds:.1f} s wall; {_describe(t)}; BLAS threads per worker "
          f"{max(blas.values())}")
    print(f"1,000 vehicles extrapolated at this rate: {t.seconds * factor:.0f} s wall; from "
          f"CPU time alone on {args.workers} fully available cores: "
          f"{t.worker_cpu * factor / args.workers:.0f} s (target < {TARGET_SECONDS:.0f} s)")


if __name__ == "__main__":
    main()
