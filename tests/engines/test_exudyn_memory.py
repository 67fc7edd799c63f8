"""Memory of repeated Exudyn simulations: a long sweep calls ``simulate`` thousands of times.

Each call builds a system whose road is prescribed by symbolic user functions; the functions
and the system refer to each other through C++, out of reach of Python's garbage collector,
so unless ``simulate`` frees the system itself, every call leaves it in memory with its
sensors' data (measured: 4.4 MB per call for 10 s at dt = 1e-3, 2.2 MB for 4 s).
"""

from __future__ import annotations

import gc
import os
import subprocess
import sys
from pathlib import Path

import pytest

from harness.check.compare import Tolerance
from harness.engines import exudyn as ex
from harness.inputs.profiles import OneMinusCosine
from harness.inputs.road import excitation
from harness.model.zoo import load_vehicle

#: Calls timed after the warm-up [-].
CALLS = 15
#: Calls before the first reading: allocator pools and caches fill on the first calls.
WARM_UP = 3
RSS_GROWTH = Tolerance(
    "RSS_GROWTH_PER_CALL", 100e3,
    "resident memory growth per simulate call [bytes]: measured 1.5-4 kB per call once the "
    "system is released (allocator noise), 2.2 MB per call (4 s at dt = 1e-3) when it is "
    "not; 100 kB sits a decade above the noise and below the smallest leak (a system with a "
    "road and no sensors, 260 kB)")


def _rss() -> int:
    """Resident set size of this process [bytes] (Linux /proc)."""
    with open("/proc/self/statm") as statm:
        return int(statm.read().split()[1]) * os.sysconf("SC_PAGE_SIZE")


def _growth_per_call() -> float:
    """Mean RSS growth [bytes] over ``CALLS`` simulations of 4 s of a bump (806 breakpoints,
    so symbolic road functions)."""
    model = load_vehicle("half_car")
    road = excitation(OneMinusCosine(height=0.05, length=2.0, start=5.0), model, 10.0)
    for _ in range(WARM_UP):
        ex.simulate(model, road, t_end=4.0, dt=1e-3)
    gc.collect()
    before = _rss()
    for _ in range(CALLS):
        ex.simulate(model, road, t_end=4.0, dt=1e-3)
    gc.collect()
    return (_rss() - before) / CALLS


def _growth_in_a_fresh_interpreter(*, released: bool) -> float:
    """``_growth_per_call`` in an interpreter of its own: in a long test session freed heap of
    earlier tests can absorb an unreleased system without the RSS growing (seen once in the
    full suite: 0 kB for the negative control)."""
    code = ("import sys; sys.path.insert(0, sys.argv[1]); import test_exudyn_memory as t\n"
            "from harness.engines.exudyn.system import VehicleSystem\n"
            "if sys.argv[2] == 'kept': VehicleSystem.release = lambda self: None\n"
            "print(t._growth_per_call())")
    done = subprocess.run([sys.executable, "-c", code, str(Path(__file__).parent),
                           "released" if released else "kept"], capture_output=True,
                          text=True, check=True, cwd=Path(__file__).parents[2])
    return float(done.stdout.split()[-1])


@pytest.mark.slow
def test_repeated_simulations_do_not_grow_memory():
    growth = _growth_in_a_fresh_interpreter(released=True)
    assert growth <= RSS_GROWTH.value, (
        f"{RSS_GROWTH.name}: {growth / 1e3:.0f} kB per call > {RSS_GROWTH.value / 1e3:.0f} kB")


@pytest.mark.slow
def test_memory_check_catches_an_unreleased_system():
    """Negative control: with ``release`` doing nothing the systems stay and the check fails."""
    assert _growth_in_a_fresh_interpreter(released=False) > RSS_GROWTH.value
