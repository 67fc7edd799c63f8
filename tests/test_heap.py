"""rerun's mimalloc gives freed pages back at once (``rerun_allocator``); glibc's heap
(``release``) is tested in tests/test_floor.py."""

from __future__ import annotations

import os
import subprocess
import sys

import pytest

from harness.heap import MIMALLOC_PURGE_DELAY_MS

#: Reports MIMALLOC_PURGE_DELAY as it is when rerun's native module (and its mimalloc) loads.
_AT_LOAD = """
import os, sys
seen = []
def hook(event, args):
    if event == "import" and args[0] == "rerun_bindings" and not seen:
        seen.append(os.environ.get("MIMALLOC_PURGE_DELAY", "unset"))
sys.addaudithook(hook)
import {module}
print(seen[0] if seen else "not loaded")
"""


def _delay_at_load(module: str, **values: str) -> str:
    env = {k: v for k, v in os.environ.items() if k != "MIMALLOC_PURGE_DELAY"}
    done = subprocess.run([sys.executable, "-c", _AT_LOAD.format(module=module)],
                          capture_output=True, text=True, env={**env, **values}, check=True)
    return done.stdout.strip()


@pytest.mark.slow
def test_the_recorder_sets_the_purge_delay_before_rerun_loads():
    assert _delay_at_load("harness.nightly.record") == str(MIMALLOC_PURGE_DELAY_MS)


@pytest.mark.slow
def test_rerun_imported_alone_loads_without_it():
    # the control: the check sees the environment at rerun's load, not after it
    assert _delay_at_load("rerun") == "unset"


@pytest.mark.slow
def test_a_purge_delay_the_environment_sets_is_kept():
    assert _delay_at_load("harness.nightly.record", MIMALLOC_PURGE_DELAY="250") == "250"
