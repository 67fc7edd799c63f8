"""Giving memory back: glibc's heap (``release``) and rerun's mimalloc (``rerun_allocator``)."""

from __future__ import annotations

import os
import subprocess
import sys

import pytest

from harness.heap import MIMALLOC_PURGE_DELAY_MS, release


def _delay_after_import(env: dict[str, str]) -> str:
    """MIMALLOC_PURGE_DELAY as a fresh interpreter sees it after importing the recorder and
    rerun (the recorder must set it before rerun loads mimalloc)."""
    code = ("import os, sys; import harness.nightly.record; import rerun; "
            "print(os.environ.get('MIMALLOC_PURGE_DELAY', 'unset'), "
            "'rerun_bindings' in sys.modules)")
    done = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                          env=env, check=True)
    delay, loaded = done.stdout.split()
    assert loaded == "True"
    return delay


def _environment(**values: str) -> dict[str, str]:
    env = {k: v for k, v in os.environ.items() if k != "MIMALLOC_PURGE_DELAY"}
    return {**env, **values}


@pytest.mark.slow
def test_the_recorder_sets_the_purge_delay_before_rerun_loads():
    assert _delay_after_import(_environment()) == str(MIMALLOC_PURGE_DELAY_MS)


@pytest.mark.slow
def test_a_purge_delay_the_environment_sets_is_kept():
    # the control: the recorder only fills in a default
    assert _delay_after_import(_environment(MIMALLOC_PURGE_DELAY="250")) == "250"


def test_release_runs_on_glibc():
    assert release() is (sys.platform == "linux")
