"""``crosscheck bench --only nightly-jobs``: the default job with ``--jobs 2`` against
``--jobs 1``, both measured in one bench run.

Each job runs as ``python -m harness run`` in a fresh interpreter (imports included) into a
temporary folder, alternated ``--jobs 2``, ``1``, ``1``, ``2`` (``--jobs 2`` first, so that a
cold file cache, if any, costs it and not the baseline); the best run of each counts. The
stages the workers run (``PARALLEL_STAGES``) are read from each run's summary.json
``timings_s``; their sum gives the benchmark's ratio (``--jobs 2`` over ``--jobs 1``, target
``1 / JOBS_TARGET_SPEEDUP``), the wall time of each process the overall speedup. The load
average is printed before each run, and the CPU time of each job with its workers: the
machine may be shared, and other processes take the cores the second worker would use. As a
control, the bench measures before and after the runs how much faster two plain CPU-bound
processes finish than one (2 on two idle cores): the jobs' speedup cannot exceed what the
machine gives them. The summaries are compared too: ``--jobs 2`` must give the results of
``--jobs 1`` to the last bit (every section but run id, provenance, timings and compute
times).
"""

from __future__ import annotations

import dataclasses
import json
import math
import multiprocessing
import os
import re
import resource
import subprocess
import sys
import tempfile
import time
from collections.abc import Mapping
from pathlib import Path

import numpy as np

__all__ = ["JOBS_TARGET_SPEEDUP", "PARALLEL_STAGES", "JobRun", "jobs_benchmark", "run_job"]

#: ``--jobs 2`` must be this much faster than ``--jobs 1`` on the stages it runs in the pool
#: (issue 16 item 2), on a 2-core machine.
JOBS_TARGET_SPEEDUP = 1.6
#: The stages whose units run in the workers (summary.json ``timings_s`` keys).
PARALLEL_STAGES = ("simulations", "judgement", "sensitivity", "recordings", "plots")
#: Iterations of the control's pure-Python unit (about 0.3 s on one idle core).
SPIN_COUNT = 3_000_000
#: summary.json sections that may differ between two runs of the same job.
_RUN_SPECIFIC = ("run_id", "provenance", "timings_s", "history", "drift")


@dataclasses.dataclass(frozen=True)
class JobRun:
    """One measured job.

    Parameters
    ----------
    jobs : int
        ``--jobs`` [-].
    wall : float
        Wall time of the process, interpreter start to exit [s].
    timings : mapping of str to float
        summary.json ``timings_s`` [s].
    load : float
        One-minute load average just before the run [-].
    cpu : float
        CPU time of the job and its workers, user + system [s].
    summary : dict
        summary.json.
    log : str
        The job's progress lines (stderr).
    """

    jobs: int
    wall: float
    timings: Mapping[str, float]
    load: float
    cpu: float
    summary: dict
    log: str = ""

    @property
    def parallel(self) -> float:
        """Seconds in the stages the workers run [s]."""
        return math.fsum(self.timings.get(s, 0.0) for s in PARALLEL_STAGES)


def run_job(jobs: int, folder: Path, arguments: tuple[str, ...] = ()) -> JobRun:
    """Run ``crosscheck run --jobs <jobs>`` into ``folder`` (a fresh interpreter) and read it."""
    folder.mkdir(parents=True, exist_ok=True)
    out = folder / f"jobs-{jobs}"
    root = str(Path(__file__).resolve().parents[2])
    env = {**os.environ, "PYTHONPATH": os.pathsep.join(
        p for p in (root, os.environ.get("PYTHONPATH")) if p)}
    cmd = [sys.executable, "-m", "harness", "run", "--out", str(out), "--jobs", str(jobs),
           "--history", str(folder / f"history-{jobs}.jsonl"), *arguments]
    load = os.getloadavg()[0]
    before = _children_cpu()
    start = time.perf_counter()
    done = subprocess.run(cmd, capture_output=True, text=True, env=env, check=False)
    wall = time.perf_counter() - start
    cpu = _children_cpu() - before
    if done.returncode not in (0, 1):
        raise RuntimeError(f"{' '.join(cmd)} exited {done.returncode}: "
                           f"{done.stderr.strip().splitlines()[-1:]}")
    summary = json.loads((out / "summary.json").read_text(encoding="utf-8"))
    return JobRun(jobs, wall, summary["timings_s"], load, cpu, summary, done.stderr)


def _children_cpu() -> float:
    """CPU time of the finished child processes and theirs (the workers) [s]."""
    usage = resource.getrusage(resource.RUSAGE_CHILDREN)
    return usage.ru_utime + usage.ru_stime


def _makespan(durations: list[float], workers: int) -> float:
    """When the last of ``durations`` ends, each unit given in turn to the first free worker
    (as the pool hands them out) [s]."""
    free = [0.0] * workers
    for duration in durations:
        free[free.index(min(free))] += duration
    return max(free)


def predicted(log: str, workers: int = 2) -> tuple[float, float]:
    """The pool stages' time in a ``--jobs 1`` run and as predicted on ``workers`` idle cores
    from its units' times [s] (stages with a line per unit: simulations, judgement,
    sensitivity, recordings; each stage's work before its first unit stays serial)."""
    lines = [(float(t), m) for t, m in re.findall(r"^\[\s*([\d.]+) s\] (.+)$", log, re.M)]
    serial = parallel = 0.0
    for k, (start, stage) in enumerate(lines):
        if stage not in PARALLEL_STAGES:
            continue
        end = next((k + 1 + j for j, (_t, m) in enumerate(lines[k + 1:]) if " " not in m),
                   len(lines) - 1)
        times = [t for t, _m in lines[k + 1:end]] + [lines[end][0]]
        if len(times) < 2:
            continue
        serial += times[-1] - start
        parallel += times[0] - start + _makespan(list(np.diff(times)), workers)
    return serial, parallel


def _spin(count: int) -> int:
    """Pure-Python work of a fixed size: one CPU, no memory traffic."""
    total = 0
    for k in range(count):
        total += k * k
    return total


def machine_parallelism(count: int = SPIN_COUNT) -> float:
    """How much faster two CPU-bound processes finish two units than one process does [-]:
    2 on two idle cores, less when other processes hold them (the control of the benchmark)."""
    start = time.perf_counter()
    _spin(count)
    _spin(count)
    one = time.perf_counter() - start
    with multiprocessing.get_context("fork").Pool(2) as pool:
        start = time.perf_counter()
        pool.map(_spin, [count, count])
        two = time.perf_counter() - start
    return one / two


def _results(summary: Mapping) -> dict:
    """The summary without what differs between runs (run id, timings, every ``seconds``: the
    compute times of scenarios and sensitivity outcomes; recordings' sizes, which hold ids)."""
    out = _timeless({k: v for k, v in summary.items() if k not in _RUN_SPECIFIC})
    out["recordings"] = [{k: v for k, v in r.items() if k == "file"}
                         for r in summary.get("recordings", [])]
    return out


def _timeless(value):
    if isinstance(value, Mapping):
        return {k: _timeless(v) for k, v in value.items() if k != "seconds"}
    if isinstance(value, list):
        return [_timeless(v) for v in value]
    return value


def differences(one: Mapping, other: Mapping) -> list[str]:
    """The summary sections in which two runs' results differ (none: identical)."""
    a, b = _results(one), _results(other)
    return sorted(k for k in set(a) | set(b) if a.get(k) != b.get(k))


def describe(serial: JobRun, parallel: JobRun, control: tuple[float, float]) -> str:
    """Per-stage times, speedups, load averages and the comparison of results, one line."""
    stages = [s for s in serial.timings if s in parallel.timings]
    cells = []
    for s in stages:
        one, two = serial.timings[s], parallel.timings[s]
        mark = "*" if s in PARALLEL_STAGES else ""
        cells.append(f"{s}{mark} {one:.1f}/{two:.1f}" + (f" ({one / two:.2f}x)" if two else ""))
    diff = differences(serial.summary, parallel.summary)
    now, then = predicted(serial.log)
    return (f"stages [s] jobs 1/jobs 2: {', '.join(cells)} (* in the pool); pool stages "
            f"{serial.parallel:.1f}/{parallel.parallel:.1f} s = "
            f"{serial.parallel / parallel.parallel:.2f}x (target {JOBS_TARGET_SPEEDUP:g}x); "
            f"whole process {serial.wall:.1f}/{parallel.wall:.1f} s = "
            f"{serial.wall / parallel.wall:.2f}x; CPU {serial.cpu:.1f}/{parallel.cpu:.1f} s; "
            f"load average before the runs "
            f"{serial.load:.2f}/{parallel.load:.2f} on {os.cpu_count()} cores; control: two "
            f"CPU-bound processes {control[0]:.2f}x / {control[1]:.2f}x faster than one "
            f"(before / after the runs); predicted on two idle cores from the --jobs 1 "
            f"run's unit times (simulations, judgement, sensitivity, recordings: {now:.1f} s -> "
            f"{then:.1f} s) {now / then:.2f}x; results "
            + ("identical" if not diff else f"DIFFER in {', '.join(diff)}"))


def jobs_benchmark(arguments: tuple[str, ...] = (), *, rounds: int = 2):
    """The default job (plus ``arguments``) with ``--jobs 2`` and ``--jobs 1``, ``rounds``
    runs of each alternated 2 1 1 2 ...; the run of each with the least time in the pool
    stages counts (the one least disturbed by the machine's other processes)."""
    from harness.timing import Benchmark

    before = machine_parallelism()
    order = [jobs for k in range(rounds) for jobs in ((2, 1) if k % 2 == 0 else (1, 2))]
    runs: dict[int, list[JobRun]] = {1: [], 2: []}
    with tempfile.TemporaryDirectory(prefix="crosscheck-jobs-") as tmp:
        for k, jobs in enumerate(order):
            runs[jobs].append(run_job(jobs, Path(tmp) / str(k), arguments))
    after = machine_parallelism()
    serial = min(runs[1], key=lambda r: r.parallel)
    parallel = min(runs[2], key=lambda r: r.parallel)
    same = all(not differences(serial.summary, r.summary) for r in runs[1] + runs[2])
    note = describe(serial, parallel, (before, after))
    if not same:
        note += "; the runs of one --jobs DIFFER among themselves"
    return Benchmark("nightly-jobs", parallel.parallel, serial.parallel,
                     1 / JOBS_TARGET_SPEEDUP, f"best of {rounds} runs each; {note}")
