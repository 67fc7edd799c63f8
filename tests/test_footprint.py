"""Sampling a process tree's memory: a child's allocation is seen, and only when it is made."""

from __future__ import annotations

import subprocess
import sys

import pytest

from harness.nightly.footprint import Sampler

#: What the sampled child allocates and touches [MB]: far above an idle interpreter's ~10 MB.
ALLOCATED_MB = 200


def _footprint(allocate_mb: int):
    # a parent that allocates nothing itself and one child that allocates, both sampled
    code = ("import subprocess, sys; subprocess.run([sys.executable, '-c', "
            f"'import time; b = bytearray({allocate_mb} * 2**20); time.sleep(0.6)'])")
    process = subprocess.Popen([sys.executable, "-c", code])
    with Sampler(process.pid, interval=0.02) as sampler:
        process.wait()
    return sampler.footprint


@pytest.mark.slow
def test_a_grandchilds_allocation_counts_in_the_tree():
    seen = _footprint(ALLOCATED_MB)
    assert seen.processes == 2 and seen.samples > 10
    assert ALLOCATED_MB <= seen.pss_mb <= seen.rss_mb


@pytest.mark.slow
def test_a_tree_that_allocates_nothing_stays_small():
    # the control: the same two processes without the allocation
    assert _footprint(0).pss_mb < ALLOCATED_MB / 4
