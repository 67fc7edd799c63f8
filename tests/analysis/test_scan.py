"""The modal scan ``z[k+1] = f z[k] + d[k]`` against the plain recursion, mode by mode.

The scan runs each mode by a cumulative sum in rescaled blocks when ``|f|^-B`` stays in range,
by recursive doubling when it does not (``|f|`` near 0, ``|f|^-B`` beyond 1e300); both must give
the step-by-step recursion within round-off, for modes from nearly undamped (``|f|`` within
1e-12 of 1) to ones that vanish in a step (``|f| = e^-800``, and exactly 0).
"""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from harness.analysis import transition
from harness.analysis.transition import _block_lengths, _scan
from harness.check.compare import Tolerance
from harness.testing import assert_close

#: Most steps a test scans.
_STEPS = 3_000
#: The scan against the plain recursion, each error relative to the same recursion run on
#: absolute values (``y[k+1] = |f| y[k] + |d[k]|``, the sum of the magnitudes of what makes
#: ``z[k]``), so the cancellation in a mode (its condition) is divided out. Each way rounds a
#: complex product and sum per step (<= 4 eps, with the powers ``f^-(i+1)``, ``f^j`` of a block
#: and its chain factor ``f^B`` built by products too), over at most ``_STEPS`` steps: 8 eps per
#: step for the two ways together, times the steps.
SCAN_VS_RECURSION = Tolerance(
    "SCAN_VS_RECURSION_RTOL", 8 * _STEPS * np.finfo(float).eps,
    "each way <= 4 eps per step (one complex product and sum, powers by products), 3000 steps, "
    "relative to the recursion on magnitudes")


def _recursion(factor, drive, start, magnitude=False):
    """The plain recursion, step by step (on magnitudes: the scale each error is measured in)."""
    if magnitude:
        factor, drive, start = np.abs(factor), np.abs(drive), np.abs(start)
    z = np.empty((len(drive) + 1, len(factor)), complex)
    z[0] = start
    for k in range(len(drive)):
        z[k + 1] = factor * z[k] + drive[k]
    return z


def _factors(rates, phases):
    """``f = e^(-r + i phi)``; a rate of inf is the factor 0."""
    rates, phases = np.asarray(rates, float), np.asarray(phases, float)
    return np.where(np.isinf(rates), 0.0, np.exp(-np.where(np.isinf(rates), 0.0, rates)
                                                  + 1j * phases))


def _check(name, factor, steps, seed):
    rng = np.random.default_rng(seed)
    size = len(factor)
    drive = rng.normal(size=(steps, size)) + 1j * rng.normal(size=(steps, size))
    start = rng.normal(size=size) + 1j * rng.normal(size=size)
    got, want = _scan(factor, drive, start), _recursion(factor, drive, start)
    scale = _recursion(factor, drive, start, magnitude=True).real
    return assert_close(name, (got / scale).view(float), (want / scale).view(float),
                        SCAN_VS_RECURSION)


#: Rates ``-ln|f|`` per step from nearly undamped to gone in a step, and the factor 0.
_RATES = st.one_of(st.floats(-12.0, np.log10(800.0)).map(lambda e: 10.0**e),
                   st.sampled_from([0.0, np.inf]))


@settings(max_examples=40, deadline=None)
@given(modes=st.lists(st.tuples(_RATES, st.floats(0.0, np.pi)), min_size=1, max_size=8),
       steps=st.one_of(st.integers(1, _STEPS), st.sampled_from([1023, 1024, 1025, 2049])),
       seed=st.integers(0, 2**32 - 1))
def test_scan_equals_the_recursion_on_random_modes(modes, steps, seed):
    rates, phases = zip(*modes, strict=True)
    _check(f"scan of {len(modes)} modes, {steps} steps", _factors(rates, phases), steps, seed)


def test_every_kind_of_block_is_taken_and_agrees():
    """Modes with a full block, a shorter one, and the doubling scan, in one call."""
    rates = [1e-12, 1e-3, 1.0, 2.0, 50.0, 800.0, np.inf]
    factor = _factors(rates, np.linspace(0.1, 3.0, len(rates)))
    lengths = _block_lengths(factor, _STEPS)
    assert lengths[0] == lengths[1] == transition._RESCALED_BLOCK_MAX
    assert (lengths[2], lengths[3]) == (256, 128)  # 460 / rate, down to a power of two
    assert (lengths[4:] == 0).all()  # |f|^-64 beyond e^3200 (and 0): the doubling scan
    _check("scan of every kind of block", factor, _STEPS, seed=5)


@given(rate=st.floats(1e-15, 1e3), steps=st.integers(1, 10_000))
def test_block_keeps_the_powers_in_range(rate, steps):
    """``|f|^-B <= e^460`` for every rescaled block, and no block is longer than the scan."""
    (length,) = _block_lengths(np.array([np.exp(-rate)]), steps)
    assert 0 <= length <= min(steps, transition._RESCALED_BLOCK_MAX)
    if length:
        assert length * rate <= transition._RESCALE_LOG_BOUND * (1 + 1e-12)
    else:
        assert transition._SCAN_BLOCK * rate > transition._RESCALE_LOG_BOUND * (1 - 1e-12)


def test_off_by_one_block_chain_fails(monkeypatch):
    """Negative control: each block started from the block before's start fails the check."""
    factor = _factors([1e-6, 1e-3], [0.3, 1.1])
    assert (_block_lengths(factor, _STEPS) == transition._RESCALED_BLOCK_MAX).all()
    _check("right chain", factor, _STEPS, seed=9)
    right = transition._block_starts

    def shifted(power, sums, start):
        starts = right(power, sums, start)
        return np.vstack([starts[:1], starts[:-1]])

    monkeypatch.setattr(transition, "_block_starts", shifted)
    with pytest.raises(AssertionError, match="SCAN_VS_RECURSION_RTOL"):
        _check("off-by-one chain", factor, _STEPS, seed=9)
