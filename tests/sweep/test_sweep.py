"""Population sweeps: ranges, the Latin hypercube, deterministic tasks, rows, resume, lost workers.

The cluster tests share one in-process LocalCluster of two worker processes (the same
``connect`` the command uses) and sweep a few half cars over a short bump at a coarse step.
"""

import dataclasses
import json
import math
import os
import shlex
import signal
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from harness.check.tolerances import Tolerance
from harness.cli import build_parser, main
from harness.commands import model_from_args
from harness.errors import BadInput
from harness.sweep.analysis import analyse
from harness.sweep.compute import Outcome, run_case
from harness.sweep.plan import SweepSpec, plan
from harness.sweep.population import Population, Range, Scale, load_ranges, parse_vary
from harness.sweep.runner import connect, run_sweep
from harness.sweep.store import ResultStore
from harness.sweep.summary import write_summary
from harness.testing import assert_close

#: Rows of one task computed twice (same machine, libraries and inputs) are the same floats.
SAME_ROWS = Tolerance("SAME_SEED_SAME_ROWS", 0.0,
                      "one task is one deterministic computation: same inputs, same floats")
ROOT = Path(__file__).resolve().parents[2]
#: The columns that depend on the machine's moment, not on the task.
_TIMING = {"wall_seconds"}


def _spec(size=4, seed=7, **kwargs):
    population = Population((parse_vary("c1=1.5e5:4e5:log"), parse_vary("k3=1200:2500")),
                            size, seed)
    kwargs.setdefault("dts", (4e-3,))
    return SweepSpec(population, ("bump-10",), **kwargs)


# -- ranges and the population ---------------------------------------------------------------
@pytest.mark.parametrize("item", ["c1", "c1=", "c1=1", "c1=a:2", "c1=1:b", "c1=2:1", "c1=1:1",
                                  "=1:2", "c1=1:2:cubic", "c1=-1:2:log", "c1=1:nan",
                                  "c1=1:2:3:4"])
def test_bad_vary_is_one_line_bad_input(item, capsys, tmp_path):
    with pytest.raises(BadInput, match="--vary"):
        parse_vary(item)
    assert main(["sweep", "--out", str(tmp_path / "s"), "--vary", item]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "--vary" in err and "Traceback" not in err
    assert not (tmp_path / "s").exists()


def test_vary_forms():
    assert parse_vary("c1=1e5:4e5") == Range("c1", 1e5, 4e5, Scale.UNIFORM)
    assert parse_vary(" k3 = 500:3000:LOG") == Range("k3", 500.0, 3000.0, Scale.LOG)


def test_ranges_file(tmp_path):
    path = tmp_path / "ranges.toml"
    path.write_text('[vary.c1]\nlow = 1e5\nhigh = 4e5\nscale = "log"\n'
                    "[vary.k3]\nlow = 500\nhigh = 3000\n")
    assert load_ranges(path) == (Range("c1", 1e5, 4e5, Scale.LOG), Range("k3", 500, 3000))
    path.write_text("[vary.c1]\nlow = 1e5\nhigh = 4e5\nstep = 2\n")
    with pytest.raises(BadInput, match="vary.c1"):
        load_ranges(path)


def test_unknown_parameter_is_bad_input():
    with pytest.raises(BadInput, match="--vary zz: unknown parameter"):
        SweepSpec(Population((parse_vary("zz=1:2"),), 2, 0), ("bump-10",)).base_model()


def _stratified(unit: np.ndarray) -> bool:
    """One point of [0, 1) in each of the n equal strata, per column."""
    n = len(unit)
    return all(sorted(np.floor(unit[:, j] * n).astype(int)) == list(range(n))
               for j in range(unit.shape[1]))


def test_latin_hypercube_strata():
    size = 16
    pop = Population((Range("c1", 1e5, 4e5, Scale.LOG), Range("k3", 500, 3000)), size, 3)
    values = np.array([[v["c1"], v["k3"]] for v in pop.vehicles()])
    unit = np.column_stack([np.log(values[:, 0] / 1e5) / np.log(4.0),
                            (values[:, 1] - 500) / 2500])
    assert _stratified(unit)
    # negative control: the same number of independent uniform points is not stratified
    assert not _stratified(np.random.default_rng(3).random((size, 2)))


def test_plan_is_deterministic(half_car):
    first, again = plan(_spec(), half_car), plan(_spec(), half_car)
    assert first == again
    ids = [t.task_id for c in first for t in c.tasks]
    assert len(ids) == len(set(ids)) == 4 * 3  # vehicles x engines
    other = plan(_spec(seed=8), half_car)  # negative control: another seed, other tasks
    assert not set(ids) & {t.task_id for c in other for t in c.tasks}


def test_integrators_per_engine():
    spec = _spec(integrators=("euler", "exudyn:trapezoidal", "drake:rk2"))
    assert spec.pairs() == (("mujoco", "euler"), ("exudyn", "trapezoidal"), ("drake", "rk2"))
    with pytest.raises(BadInput, match="none is an integrator of exudyn"):
        _spec(integrators=("euler",), engines=("mujoco", "exudyn")).pairs()
    with pytest.raises(BadInput, match="no chosen engine offers it"):
        _spec(integrators=("leapfrog",)).pairs()


# -- one case on this process ----------------------------------------------------------------
@pytest.mark.slow
def test_failures_and_divergence_are_rows(half_car):
    """An engine that raises, a vehicle that cannot exist, Euler at a large step: all rows."""
    spec = _spec(size=1, engines=("mujoco",), integrators=("euler",), dts=(4e-3, 2e-2))
    case = dataclasses.replace(plan(spec, half_car)[0], overrides={"c1": 1e6, "c2": 1e6})
    refused = dataclasses.replace(case.tasks[0], task_id="refused", integrator="leapfrog")
    case = dataclasses.replace(case, tasks=(*case.tasks, refused))
    rows = {r.task_id: r for r in run_case(case, half_car)}
    assert list(rows) == [t.task_id for t in case.tasks]
    fine, coarse = (rows[t.task_id] for t in case.tasks[:2])
    assert fine.outcome == Outcome.COMPUTED.value and fine.verdict == "pass"
    assert coarse.outcome == Outcome.DIVERGED.value
    assert rows["refused"].outcome == Outcome.FAILED.value
    assert "leapfrog" in rows["refused"].message and rows["refused"].verdict == "error"
    assert math.isfinite(rows["refused"].matrix_error)  # what was computed is kept
    impossible = dataclasses.replace(case, overrides={"m1": -1.0})
    lost = run_case(impossible, half_car)
    assert len(lost) == 3 and all(r.outcome == Outcome.FAILED.value for r in lost)
    assert all(r.message.startswith("vehicle: ") and "m1" in r.message for r in lost)


# -- what the sweep loads -------------------------------------------------------------------
def _loads_rerun(*modules: str) -> bool:
    code = f"import sys; import {', '.join(modules)}; print('rerun' in sys.modules)"
    done = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                          check=True, env={**os.environ, "PYTHONPATH": str(ROOT)})
    return done.stdout.strip() == "True"


@pytest.mark.slow
def test_rerun_is_loaded_only_to_write_a_recording():
    """The workers' modules and the sink itself import without rerun (it is the recorder's)."""
    assert not _loads_rerun("harness.sweep.compute", "harness.sweep.runner", "harness.sweep.job",
                            "harness.sweep.summary", "harness.sweep.record")
    assert _loads_rerun("harness.nightly.record.writer")  # negative control: a module that does


# -- the store -------------------------------------------------------------------------------
def test_store_refuses_to_mix_sweeps(tmp_path):
    store = ResultStore(tmp_path)
    store.start(_spec(), resume=False)
    store.append(run_case_stub(_spec()))
    with pytest.raises(BadInput, match="already holds a sweep"):
        store.start(_spec(), resume=False)
    with pytest.raises(BadInput, match="another sweep"):
        store.start(_spec(seed=8), resume=True)
    store.start(_spec(), resume=True)
    assert len(store.done_ids()) == 3


def run_case_stub(spec):
    """Three failed rows (one per engine) of the first case, without computing anything."""
    from harness.model.zoo import load_vehicle
    from harness.sweep.compute import failed_rows

    return failed_rows(plan(spec, load_vehicle())[0], "stub")


# -- on a local cluster ----------------------------------------------------------------------
@pytest.fixture(scope="module")
def client():
    with connect(None, 2) as active:
        yield active


def _rows(out) -> dict[str, dict]:
    table = ResultStore(out).table().to_pylist()
    ids = [r["task_id"] for r in table]
    assert len(ids) == len(set(ids)), "a task has two rows"
    return {r["task_id"]: r for r in table}


def _planned(spec, model) -> set[str]:
    return {t.task_id for c in plan(spec, model) for t in c.tasks}


def _same(a: dict, b: dict) -> None:
    for key, value in a.items():
        if key in _TIMING:
            continue
        if isinstance(value, float):
            assert math.isnan(value) == math.isnan(b[key]), key
            if not math.isnan(value):
                assert_close(f"{a['task_id']} {key}", b[key], value, SAME_ROWS)
        else:
            assert value == b[key], key


def _blas_threads(limit: int | None = None) -> list[int]:
    import numpy  # noqa: F401 - loads the BLAS threadpoolctl reads
    import threadpoolctl

    with threadpoolctl.threadpool_limits(limit):  # None: as they are
        return [i["num_threads"] for i in threadpoolctl.threadpool_info()]


@pytest.mark.slow
def test_workers_are_single_threaded(client):
    """What the BLAS libraries loaded in each worker actually use, not only the environment."""
    values = client.run(_blas_threads)
    assert len(values) == 2 and all(threads for threads in values.values())
    assert {n for threads in values.values() for n in threads} == {1}
    # negative control: the reading sees a worker's BLAS with two threads
    more = client.run(_blas_threads, 2)
    assert {n for threads in more.values() for n in threads} == {2}
    assert client.run(_blas_threads) == values  # and the limit is gone again


@pytest.mark.slow
def test_complete_stop_resume_same_rows(client, tmp_path, half_car):
    spec = _spec()
    full = run_sweep(spec, out=tmp_path / "full", client=client, progress=False)
    assert (full.written, full.failed, full.interrupted) == (12, 0, False)
    rows = _rows(tmp_path / "full")
    assert set(rows) == _planned(spec, half_car)
    assert all(r["outcome"] == "computed" and r["verdict"] == "pass" for r in rows.values())

    def stop(done, failed):
        raise KeyboardInterrupt  # what Ctrl-C raises in the driver

    part = run_sweep(spec, out=tmp_path / "part", client=client, progress=False,
                     on_progress=stop, chunk_rows=1)
    assert part.interrupted and 0 < part.written < 12
    kept = _rows(tmp_path / "part")
    assert len(kept) == part.written
    rest = run_sweep(spec, out=tmp_path / "part", resume=True, client=client, progress=False)
    assert (rest.done_before, rest.written) == (part.written, 12 - part.written)
    resumed = _rows(tmp_path / "part")
    assert set(resumed) == set(rows)
    for task_id, row in rows.items():
        _same(row, resumed[task_id])

    summary = write_summary(tmp_path / "full").read_text()
    assert "map-mujoco-rk4.png" in summary and (tmp_path / "full" / "sweep.rrd").stat().st_size
    worst = analyse(ResultStore(tmp_path / "full").table(), spec).worst[0]
    args = build_parser().parse_args(shlex.split(worst.response_command)[1:])
    assert model_from_args(args).values == half_car.with_values(worst.overrides).values
    assert (args.source, args.integrator, args.dt, args.scenario) == (
        worst.engine, worst.integrator, worst.dt, worst.scenario)


def _kill_a_busy_worker(client, killed: list):
    def on_progress(done, failed):
        if killed:
            return
        busy = [w for w, keys in client.processing().items() if keys]
        if busy:
            pid = client.run(os.getpid, workers=busy[:1])[busy[0]]
            os.kill(pid, signal.SIGKILL)
            killed.append(busy[0])
    return on_progress


@pytest.mark.slow
@pytest.mark.parametrize("allowed_failures", [3, 0])
def test_worker_killed_mid_sweep(client, tmp_path, half_car, allowed_failures):
    """Its cases run again elsewhere (Dask's retries), or, out of retries, are failed rows."""
    client.wait_for_workers(2, timeout=120)
    client.cluster.scheduler.allowed_failures = allowed_failures
    spec = _spec(size=6, engines=("mujoco",))
    killed: list = []
    run = run_sweep(spec, out=tmp_path, client=client, progress=False,
                    on_progress=_kill_a_busy_worker(client, killed))
    assert killed, "no worker was busy to kill"
    rows = _rows(tmp_path)
    assert set(rows) == _planned(spec, half_car)  # none lost
    failed = [r for r in rows.values() if r["outcome"] == Outcome.FAILED.value]
    assert run.failed == len(failed)
    if allowed_failures:
        assert not failed
    else:
        assert failed and all("KilledWorker" in r["message"] for r in failed)
    assert all(r["outcome"] == "computed" for r in rows.values() if r not in failed)


# -- the command -----------------------------------------------------------------------------
@pytest.mark.slow
def test_command_end_to_end(client, tmp_path, capsys):
    """The command on a running cluster, as ``--scheduler`` reaches a remote one."""
    out = tmp_path / "s"
    argv = ["sweep", "--vary", "c1=1.5e5:4e5:log", "--population", "2", "--dt", "4e-3",
            "--engines", "exudyn", "--scheduler", client.scheduler.address, "--out", str(out),
            "--no-progress"]
    assert main(argv) == 0
    assert "2 rows written (0 failed, 0 diverged)" in capsys.readouterr().out
    assert json.loads((out / "sweep.json").read_text())["population"]["size"] == 2
    assert (out / "summary.md").exists() and (out / "map-exudyn-generalized-alpha.png").exists()
    assert main(["sweep", "--out", str(out), "--resume", "--no-progress"]) == 0
    assert "0 rows written" in capsys.readouterr().out
    assert main(["sweep", "--out", str(out), "--resume", "--population", "3"]) == 2


# -- the benchmark's arithmetic --------------------------------------------------------------
#: The scaling's split into utilisation and CPU per task is an identity of three quotients.
SPLIT = Tolerance("SCALING_SPLIT_RTOL", 1e-12, "a product of quotients: float round-off only")


def test_benchmark_times_the_target_mix_and_splits_the_scaling():
    from harness.sweep.benchmark import ENGINES, SCENARIOS, SweepTiming, benchmark_spec

    spec = benchmark_spec(3, seed=1)
    assert (spec.engines, spec.scenarios) == (ENGINES, SCENARIOS) == (
        ("mujoco", "exudyn"), ("bump-10", "smooth-bump-10"))
    assert len(spec.pairs()) == 2  # one integrator per engine: 2 x 2 tasks per vehicle
    one = SweepTiming(1, 96, 12.0, 9.6, 0.5, (1.0, 1.0))
    two = SweepTiming(2, 96, 7.0, 10.5, 0.5, (1.0, 1.0))
    scaling = two.rate / (2 * one.rate)
    split = (two.utilisation / one.utilisation) * (one.cpu_per_task / two.cpu_per_task)
    assert_close("scaling", split, scaling, SPLIT)
    # negative control: work that costs twice as much per task on two workers halves it
    slower = dataclasses.replace(two, worker_cpu=2 * two.worker_cpu)
    assert_close("CPU factor", one.cpu_per_task / slower.cpu_per_task,
                 0.5 * one.cpu_per_task / two.cpu_per_task, SPLIT)
