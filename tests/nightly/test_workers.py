"""The job's worker processes: one BLAS thread each, results in task order, a dead worker
costs only its own unit."""

from __future__ import annotations

import concurrent.futures
import dataclasses
import os
import signal
import time
from concurrent.futures.process import BrokenProcessPool

import pytest

from harness.nightly.workers import BLAS_THREADS, Lost, Workers
from harness.sources import ENGINES, engine_of
from harness.testing import wait_until


@dataclasses.dataclass(frozen=True)
class Threads:
    """The thread pools of every native library, after loading every engine."""

    label: str = "threads"

    def run(self) -> list[tuple[str, int]]:
        from threadpoolctl import threadpool_info

        for source in ENGINES:
            engine_of(source)
        return [(info["filepath"], info["num_threads"]) for info in threadpool_info()]


@dataclasses.dataclass(frozen=True)
class Value:
    """Returns ``value`` after ``seconds``; kills its own process when ``value`` is None."""

    value: int | None
    seconds: float = 0.0

    @property
    def label(self) -> str:
        return f"value {self.value}"

    def run(self) -> int:
        time.sleep(self.seconds)
        if self.value is None:
            os.kill(os.getpid(), signal.SIGKILL)
        return self.value


def test_a_worker_runs_one_blas_thread():
    with Workers(2) as workers:
        if workers.jobs < 2:
            pytest.fail("this test needs two cores to start a worker")
        (pools,) = workers.map([Threads()])
    assert pools and all(threads == BLAS_THREADS for _path, threads in pools), pools


def test_the_job_itself_runs_one_blas_thread_inside_workers():
    """With one job every unit runs in this process: one thread inside, restored after."""
    if (os.cpu_count() or 1) < 2:
        pytest.fail("this test needs two cores")
    for source in ENGINES:  # as the job loads them: in its matrices stage, before the units
        engine_of(source)
    with Workers(1) as workers:
        (inside,) = workers.map([Threads()])
    after = Threads().run()
    assert inside and all(threads == BLAS_THREADS for _path, threads in inside), inside
    assert any(threads > BLAS_THREADS for _path, threads in after), after  # negative control


def test_negative_control_a_plain_worker_runs_more_blas_threads():
    """Without the initializer a forked worker keeps the parent's BLAS threads (one per core)."""
    if (os.cpu_count() or 1) < 2:
        pytest.fail("this test needs two cores")
    with concurrent.futures.ProcessPoolExecutor(1) as pool:
        pools = pool.submit(Threads().run).result()
    assert any(threads > BLAS_THREADS for _path, threads in pools), pools


def test_results_come_in_the_order_of_the_tasks():
    """The first unit is the slowest, so the workers finish out of order."""
    tasks = [Value(1, 0.6), Value(2), Value(3, 0.2), Value(4)]
    with Workers(2) as workers:
        assert workers.map(tasks) == [1, 2, 3, 4]
    assert Workers(1).map(tasks) == [1, 2, 3, 4]


def test_a_unit_that_kills_its_worker_is_lost_alone():
    """The unit running beside the killer is run again and kept; the killer is ``Lost``."""
    tasks = [Value(1, 0.3), Value(None, 0.1), Value(3), Value(4)]
    with Workers(2) as workers:
        got = workers.map(tasks)
        assert workers.map([Value(5)]) == [5]  # the pool works again afterwards
    assert [got[0], got[2], got[3]] == [1, 3, 4]
    assert isinstance(got[1], Lost) and got[1].label == "value None"
    assert "BrokenProcessPool" in got[1].message


def test_negative_control_a_dead_worker_breaks_every_unit_of_a_plain_pool():
    """Why ``Workers`` runs the unfinished units again: the executor fails them all."""
    tasks = [Value(1, 0.3), Value(None, 0.1), Value(3), Value(4)]
    with concurrent.futures.ProcessPoolExecutor(2) as pool:
        futures = [pool.submit(t.run) for t in tasks]
        broken = [isinstance(f.exception(), BrokenProcessPool) for f in futures]
    assert broken[1] and broken[0] and broken[2]


@pytest.mark.slow  # one short run, three engines
def test_a_dead_worker_is_a_failure_of_its_unit_only(monkeypatch):
    """MuJoCo's unit kills its worker (twice): its failure; Exudyn and Drake are kept."""
    from harness.nightly import tasks
    from harness.nightly.pipeline import RunConfig, run

    parent = os.getpid()
    real = tasks.simulate

    def dying(engine, *args, **kwargs):
        if engine.name == "mujoco" and os.getpid() != parent:
            os.kill(os.getpid(), signal.SIGKILL)
        return real(engine, *args, **kwargs)

    monkeypatch.setattr(tasks, "simulate", dying)  # the workers fork after this
    result = run(RunConfig(scenarios=("bump-10",), jobs=2, convergence=False,
                           sensitivity=False))
    assert [(f.source, f.stage) for f in result.failures] == [("mujoco", "response bump-10")]
    assert "BrokenProcessPool" in result.failures[0].message
    (scenario,) = result.scenarios
    assert [c.source for c in scenario.comparisons] == ["exudyn", "drake"]
    assert all(c.verdict.value == "pass" for c in scenario.comparisons)


def test_the_prediction_hands_units_to_the_first_free_worker():
    """A --jobs 1 log: 0.5 s before the units, units of 3, 1 and 1 s: two workers take
    3.5 s (the 3 s unit on one, the two others after each other on the other)."""
    from harness.check.tolerances import EXACT_TOLERANCE
    from harness.nightly.jobsbench import predicted
    from harness.testing import assert_close

    log = ("[   0.0 s] simulations\n[   0.5 s] scenario a mujoco\n[   3.5 s] scenario b mujoco\n"
           "[   4.5 s] scenario c mujoco\n[   5.5 s] judgement\n[   5.5 s] report\n")
    assert_close("serial and predicted [s]", predicted(log), (5.5, 3.5), EXACT_TOLERANCE)
    assert_close("one worker [s]", predicted(log, workers=1), (5.5, 5.5), EXACT_TOLERANCE)


def test_terminate_leaves_no_pool_thread_tearing_down_behind_it():
    """An interrupt terminates the workers mid-unit. The executor's manager thread then tears
    the pool down (closing its pipes); terminate waits for it, so that teardown never races
    the job's own exit (seen once in CI: a 'Bad file descriptor' traceback on Ctrl-C)."""
    for _ in range(5):
        workers = Workers(2)
        pool = workers._executor()
        units = [pool.submit(time.sleep, 5.0) for _ in range(2)]
        wait_until(lambda units=units: all(u.running() for u in units), timeout=30.0,
                   what="both units running")
        manager = pool._executor_manager_thread
        workers.terminate()
        assert manager is not None and not manager.is_alive()
