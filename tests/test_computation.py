"""The job's computation in its own process: results, errors, deaths and signals come back."""

from __future__ import annotations

import json
import os
import signal

import pytest

from harness.errors import BadInput
from harness.nightly import pipeline
from harness.nightly.computation import TERMINATE_GRACE_S, ComputationLost, compute
from harness.nightly.job import Interrupted, job
from harness.nightly.pipeline import RunConfig
from harness.sources import Source

#: A small run: one engine, one scenario, no studies.
SMALL = RunConfig(engines=(Source.MUJOCO,), scenarios=("bump-10",), convergence=False,
                  sensitivity=False)


def _replace_run(monkeypatch, action):
    """``pipeline.run`` as the computation's process will find it after the fork."""
    def run(config, *, run_id=None, progress=lambda _m: None, workers=None):
        progress("before")
        return action()

    monkeypatch.setattr(pipeline, "run", run)


@pytest.mark.crosscheck
def test_the_result_and_progress_come_back_as_computed_in_process():
    lines: list[str] = []
    computed = compute(SMALL, run_id="r1", progress=lines.append)
    here = pipeline.run(SMALL, run_id="r1")
    there = computed.result
    assert there.run_id == "r1" and lines[0] == "matrices" and "scenario bump-10 mujoco" in lines
    assert [s.name for s in there.scenarios] == [s.name for s in here.scenarios]
    # the same computation in either process: every response sample equal, bit for bit
    for a, b in zip(there.scenarios[0].responses.values(), here.scenarios[0].responses.values(),
                    strict=True):
        assert (a.q == b.q).all()
    assert computed.peak_rss_mb > 50.0


def test_bad_input_in_the_computation_is_bad_input_here(monkeypatch):
    def bad():
        raise BadInput("--set m1=-3: must be positive")

    _replace_run(monkeypatch, bad)
    with pytest.raises(BadInput, match="m1=-3: must be positive"):
        compute(SMALL)


def test_an_error_that_does_not_pickle_keeps_its_text(monkeypatch):
    class Odd(Exception):
        def __init__(self, a, b):  # pickles as Odd(args) and fails to unpickle
            super().__init__(f"{a}/{b}")

    def odd():
        raise Odd(1, 2)

    _replace_run(monkeypatch, odd)
    with pytest.raises(RuntimeError, match="Odd: 1/2"):
        compute(SMALL)


def test_a_killed_computation_is_lost_not_the_job(monkeypatch):
    _replace_run(monkeypatch, lambda: os.kill(os.getpid(), signal.SIGKILL))
    with pytest.raises(ComputationLost, match="killed by SIGKILL"):
        compute(SMALL)


def test_a_computation_ended_by_sigterm_is_an_interruption(monkeypatch):
    _replace_run(monkeypatch, lambda: os.kill(os.getpid(), signal.SIGTERM))
    with pytest.raises(Interrupted) as caught:
        compute(SMALL)
    assert caught.value.status == 143


def test_the_job_reports_a_lost_computation_and_exits_1(monkeypatch, tmp_path, capsys):
    _replace_run(monkeypatch, lambda: os.kill(os.getpid(), signal.SIGKILL))
    status = job(SMALL, out=str(tmp_path / "run"), history=str(tmp_path / "h.jsonl"))
    summary = json.loads((tmp_path / "run" / "summary.json").read_text())
    assert status == 1
    assert summary["status"] == "failed" and "SIGKILL" in summary["verdict"]
    assert "killed by SIGKILL" in capsys.readouterr().err


def test_a_computation_stuck_in_its_exit_is_stopped(monkeypatch):
    import threading
    import time

    def stuck():
        # a non-daemon thread keeps the process from exiting after it has sent its result
        threading.Thread(target=time.sleep, args=(60,), daemon=False).start()
        return "the result"

    _replace_run(monkeypatch, stuck)
    start = time.perf_counter()
    assert compute(SMALL).result == "the result"
    assert time.perf_counter() - start < 4 * TERMINATE_GRACE_S
