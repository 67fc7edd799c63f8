"""Each engine's frequency response through its integrator (``harness.check.frequency``)."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from harness.check.compare import Tolerance, Verdict
from harness.check.faults import FaultyEngine, catalogue, find_fault
from harness.check.frequency import PERIOD, check_frequency, multisine, read_lines
from harness.check.frequency_model import NEAR_ZERO_CANCELLATION, LineCoefficients
from harness.engines import engine
from harness.model.zoo import load_vehicle
from harness.testing import assert_close

#: The read-out of lines sampled on the grid, over whole periods: a DFT at exact bins, exact
#: to round-off of 1e4-term sums.
READ_OUT = Tolerance("LINE_READ_OUT_RTOL", 1e-11, "a DFT at exact bins over whole periods: "
                     "round-off of 1e4-term sums")
DRIVES = {"u1": {"driven": (0,)}, "road at 20 m/s": {"speed": 20.0}}


def _lines(shift_hz: float = 0.0):
    model = load_vehicle()
    drive = multisine(model, driven=(0,))
    t = np.arange(0.0, 3 * PERIOD + 5e-4, 1e-3)
    f = drive.frequency_hz + shift_hz
    y = np.real(drive.amplitude[None, :] * np.exp(2j * np.pi * f[None, :] * t[:, None])).sum(1)
    got = read_lines(t, y[:, None], drive.frequency_hz)[:, 0]
    # assert_close compares reals: real and imaginary parts side by side
    return (np.column_stack([got.real, got.imag]),
            np.column_stack([drive.amplitude.real, drive.amplitude.imag]))


def test_read_out_recovers_every_line():
    got, want = _lines()
    assert_close("lines", got, want, READ_OUT)


def test_read_out_of_lines_off_the_grid_leaks():
    """Negative control: lines 0.03 Hz off the window's bins are not whole periods."""
    got, want = _lines(shift_hz=0.03)
    with pytest.raises(AssertionError):
        assert_close("lines off the grid", got, want, READ_OUT)


@pytest.fixture(scope="module")
def half_car():
    return load_vehicle()


@pytest.mark.crosscheck
@pytest.mark.slow
@pytest.mark.parametrize("drive", list(DRIVES))
@pytest.mark.parametrize("name", ["mujoco", "exudyn", "drake"])
def test_engine_frequency_response_within_its_bound(half_car, name, drive):
    check = check_frequency(engine(name), half_car, multisine(half_car, **DRIVES[drive]),
                            label=drive)
    assert check.verdict is Verdict.PASS, float(check.ratio.max())


@pytest.mark.crosscheck
@pytest.mark.slow
def test_a_damping_fault_inside_an_engine_fails(half_car):
    """Negative control: the suspension damping k3 x 1.05 inside Exudyn moves the lines near
    the body modes by far more than the bound."""
    fault = find_fault(catalogue(half_car, parameter_size=0.05), "k3")
    check = check_frequency(FaultyEngine(engine("exudyn"), fault), half_car,
                            multisine(half_car, driven=(0,)), label="u1")
    assert check.verdict is Verdict.FAIL
    # the line error model sees it on its own too, not only Parseval's amplitude bound
    assert max(check.gain_ratio.max(), check.phase_ratio.max()) > 1.0


@pytest.fixture(scope="module")
def exudyn_u1(half_car):
    """Exudyn generalized-alpha (its default) on u1 alone: its tightest lines are the step's
    (MuJoCo RK4's, at 1e-3 s, are the geometric floor's, whose G is the tractor's: there the
    controls below would not show the step model)."""
    return check_frequency(engine("exudyn"), half_car, multisine(half_car, driven=(0,)),
                           label="u1")


@pytest.mark.crosscheck
def test_a_sign_flipped_phase_fails(exudyn_u1):
    """Negative control: the measured lines with their phase negated (complex conjugate)."""
    assert exudyn_u1.verdict is Verdict.PASS
    flipped = dataclasses.replace(exudyn_u1, measured=np.conj(exudyn_u1.measured))
    assert flipped.verdict is Verdict.FAIL
    assert flipped.phase_ratio.max() > 1.0


@pytest.mark.crosscheck
def test_the_line_model_is_tight_and_its_order_counts(exudyn_u1):
    """Negative controls of the fit: the honest engine passes its fitted line error model,
    but not one order higher (the bound falls by omega h, 0.024 at 30 Hz), nor with the
    coefficients a tenth (the step dominates the tightest line)."""
    model = exudyn_u1.model
    assert model is not None and exudyn_u1.verdict is Verdict.PASS
    assert max(exudyn_u1.gain_ratio.max(), exudyn_u1.phase_ratio.max()) > 0.1  # not slack
    steeper = dataclasses.replace(model, order=model.order + 1)
    smaller = dataclasses.replace(model, c_gain=model.c_gain / 10, c_phase=model.c_phase / 10)
    for wrong in (steeper, smaller):
        assert dataclasses.replace(exudyn_u1, model=wrong).verdict is Verdict.FAIL, wrong


def test_settle_counts_the_slower_root_of_an_overdamped_mode_and_the_last_wheel():
    """A quarter car with a very stiff suspension damper has an overdamped pair: its slow root
    decays slower than the pair's zeta omega_n (the mean of the two). The settle counts the
    slow root, and the last wheel's delay. Negative control: zeta omega_n would settle sooner."""
    import math

    from harness.analysis.linear import modes, state_space
    from harness.check.frequency import FADE, SETTLE_DECADES, settle_time
    from harness.equations.deformation import assemble

    model = load_vehicle("quarter_car")
    stiff = model.with_values({"ks": model.values["ks"] * 200})
    mat = assemble(stiff)
    slow = float(np.min(-np.linalg.eigvals(state_space(mat).A).real))
    mean = min(m.damping_ratio * 2 * math.pi * m.frequency_hz for m in modes(mat).modes)
    assert slow < mean  # the overdamped pair: the case this guards
    got = settle_time(mat, 1e-3, delay=0.5)
    assert got >= 0.5 + FADE + SETTLE_DECADES * math.log(10) / slow - 1e-3
    assert got > FADE + SETTLE_DECADES * math.log(10) / mean


def _check(measured, exact, bound, *, kappa=1.0):
    """A made-up check of two lines and two coordinates, model ``2e-2 (omega h)^2``."""
    from harness.check.frequency_check import FrequencyCheck

    f = np.array([1.0, 2.0])
    return FrequencyCheck("x", "y", "u1", f, np.asarray(measured, complex),
                          np.asarray(exact, complex), np.asarray(bound), 1e-6,
                          np.ones(2, complex), 1e-3, np.full((2, 2), kappa),
                          np.zeros((2, 2)), LineCoefficients(2.0, 2e-2, 2e-2))


def test_an_output_at_rest_scores_zero_and_a_moving_one_inf():
    base = _check(np.zeros((2, 2)), np.zeros((2, 2)), [1.0, 0.0])
    assert np.all(base.ratio == 0.0) and base.verdict is Verdict.PASS
    moved = dataclasses.replace(base, measured=np.array([[0, 1e-3], [0, 0]], complex))
    assert np.isinf(moved.ratio[0, 1]) and moved.verdict is Verdict.FAIL
    assert np.all(np.isnan(base.gain_error))  # a zero of the exact transfer: no relative error


def test_a_line_near_a_zero_is_judged_by_its_amplitude_alone():
    """A relative error of 1e-3 is far beyond the model (3 x 2e-2 (2 pi 2e-3)^2 = 1e-5) but
    within the amplitude bound: it fails where the line is judged relatively, passes where the
    wheels cancel beyond ``NEAR_ZERO_CANCELLATION``; and the amplitude bound still holds
    there (negative control)."""
    exact = np.full((2, 2), 1e-3)
    far = _check(exact * (1 + 1e-3), exact, [1e-5, 1e-5])
    assert far.verdict is Verdict.FAIL and far.gain_ratio.max() > 1
    near = dataclasses.replace(far, cancellation=np.full((2, 2), 2 * NEAR_ZERO_CANCELLATION))
    assert near.verdict is Verdict.PASS and np.all(np.isnan(near.gain_bound))
    wide = dataclasses.replace(near, measured=exact * 1.1)
    assert wide.verdict is Verdict.FAIL and wide.ratio.max() > 1


def test_the_cancellation_of_two_wheels():
    """kappa = sum |parts| / |sum|: 1 for one part, 1 for parts in phase, 19 for parts 1
    and -0.9 (0.1 left of 1.9), inf at an exact zero."""
    from harness.check.frequency_model import cancellation

    parts = np.array([[[1.0, 0.0]], [[1.0, 1.0]], [[1.0, -0.9]], [[1.0, -1.0]]], complex)
    got = cancellation(parts, parts.sum(axis=2))[:, 0]
    np.testing.assert_allclose(got[:3], [1.0, 1.0, 19.0])
    assert np.isinf(got[3])


@pytest.mark.crosscheck
def test_the_read_out_floor_holds_a_vehicle_without_geometry():
    """The quarter car only translates (no floor ``G theta^2``): MuJoCo RK4's lowest lines err
    by about 1e-9 of the line, the read-out's residual transient, far above its step model.
    With the read-out floor the check passes; without it (the control) it fails there, and
    the suspension damping ks x 1.05 inside the engine still fails with it."""
    from harness.check.frequency import ROAD_SPEED

    model = load_vehicle("quarter_car")
    drive = multisine(model, speed=ROAD_SPEED)
    honest = check_frequency(engine("mujoco"), model, drive, label="road")
    assert honest.verdict is Verdict.PASS
    assert dataclasses.replace(honest, transient=None).verdict is Verdict.FAIL
    fault = find_fault(catalogue(model, parameter_size=0.05), "ks")
    wrong = check_frequency(FaultyEngine(engine("mujoco"), fault), model, drive, label="road")
    assert wrong.verdict is Verdict.FAIL
