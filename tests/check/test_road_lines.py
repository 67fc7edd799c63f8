"""Each engine's ride statistics on the harness's ISO road (``harness.check.road_lines``): the
read-out, the road's exact lines against its own samples, each engine within its bound, and a
damping fault caught."""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest

from harness.check.compare import Tolerance, Verdict
from harness.check.faults import FaultyEngine, catalogue, find_fault
from harness.check.frequency import AMPLITUDE, FADE
from harness.check.ride_table import ride_rows
from harness.check.road_lines import ROAD_LINES, WINDOW, check_road, road_drive
from harness.check.road_lines import _basis as basis
from harness.check.road_lines import _fit as fit_window
from harness.check.road_lines import _read as read_lines
from harness.engines import engine
from harness.errors import BadInput
from harness.inputs.iso8608 import IsoClass, IsoRandomRoad
from harness.model.zoo import load_vehicle
from harness.testing import assert_close

#: Least squares onto the lines the signal is made of: exact but for the round-off of the
#: Gram matrix's inverse (its condition 1.6 at 1200 m) and of 1e4-term sums.
READ_OUT = Tolerance("ROAD_READ_OUT_RTOL", 1e-11, "least squares onto the signal's own lines: "
                     "round-off of a well-conditioned Gram matrix and 1e4-term sums")
#: The road's samples against its line sum after the fade: the same cosines, summed by the
#: angle-addition theorem on the grid (``iso8608.GRID_DEVIATION``: 3e-10 of an amplitude).
ROAD_SAMPLES = Tolerance("ROAD_LINES_SAMPLES_RTOL", 1e-9, "the road's grid evaluation: "
                         "3e-10 of an amplitude per line (iso8608.GRID_DEVIATION)")


@pytest.fixture(scope="module")
def half_car():
    return load_vehicle()


def _window(speed: float) -> tuple[np.ndarray, np.ndarray]:
    f = IsoRandomRoad(IsoClass.B, n_lines=ROAD_LINES).lines.n * speed
    return np.arange(10.0, 10.0 + WINDOW / speed, 1e-3), f


def test_read_out_recovers_every_line_and_the_window_resolves_them():
    t, f = _window(30.0)
    lines = np.exp(1j * np.arange(len(f)))[:, None] * np.array([1.0, 3.0])
    y = basis(t, f) @ np.vstack([lines.real, -lines.imag])
    fit = fit_window(t, f)
    got = read_lines(fit, t, f, y)
    assert_close("lines", np.hstack([got.real, got.imag]),
                 np.hstack([lines.real, lines.imag]), READ_OUT)
    # resolved: every line's bound within 7 % of an orthogonal read-out's sqrt(2)
    assert fit.line_norm.max() < 1.07 * math.sqrt(2) and fit.rms_norm < 1.3


def test_a_window_too_short_leaves_the_low_lines_unresolved():
    """Negative control: 100 m of road cannot tell the lowest lines apart; the read-out refuses
    it in one line rather than judge with a bound it cannot compute."""
    t, f = _window(30.0)
    with pytest.raises(BadInput, match="does not resolve"):
        fit_window(t[: int(100 / 30 / 1e-3)], f)


def test_the_exact_lines_are_the_roads_own_samples(half_car):
    """After the fade the drive's leading wheel is the line sum the check compares with.
    Negative control: the phases of another seed are not."""
    drive = road_drive(half_car, IsoClass.C, 20.0, t_end=30.0)
    t = np.arange(FADE + 1.0, 30.0, 1e-3)
    u = drive.excitation(t).u[:, 0]
    want = basis(t, drive.frequency_hz) @ np.concatenate([drive.amplitude.real,
                                                           -drive.amplitude.imag])
    assert_close("road", u, want, ROAD_SAMPLES)
    assert np.abs(drive.excitation(np.arange(0, 30.0, 1e-3)).u).max() == pytest.approx(
        AMPLITUDE, rel=1e-12)
    other = IsoRandomRoad(IsoClass.C, seed=1, n_lines=ROAD_LINES).lines
    shuffled = drive.amplitude * np.exp(1j * (other.phase - np.angle(drive.amplitude)))
    with pytest.raises(AssertionError):
        assert_close("another seed", u, basis(t, drive.frequency_hz) @ np.concatenate(
            [shuffled.real, -shuffled.imag]), ROAD_SAMPLES)


def test_every_class_is_one_input_at_the_common_amplitude(half_car):
    """Scaled to AMPLITUDE, classes B and E drive the same road; only the scale back differs,
    by sqrt(Gd_E / Gd_B) = 8."""
    b = road_drive(half_car, IsoClass.B, 15.0, t_end=20.0)
    e = road_drive(half_car, IsoClass.E, 15.0, t_end=20.0)
    assert np.allclose(b.amplitude, e.amplitude, rtol=1e-12, atol=0)
    assert b.scale / e.scale == pytest.approx(8.0, rel=1e-12)


@pytest.mark.crosscheck
def test_mujoco_passes_and_a_damping_fault_inside_it_fails(half_car):
    """The check at 30 m/s, and its negative control: the suspension damping k3 x 1.05 inside
    MuJoCo moves the lines near the body modes by far more than their bounds."""
    good = check_road(engine("mujoco"), half_car, IsoClass.B, 30.0)
    assert good.verdict is Verdict.PASS, (good.line_ratio.max(), good.rms_ratio.max())
    fault = find_fault(catalogue(half_car, parameter_size=0.05), "k3")
    bad = check_road(FaultyEngine(engine("mujoco"), fault), half_car, IsoClass.B, 30.0)
    assert bad.verdict is Verdict.FAIL
    assert bad.rms_ratio.max() > 10 and bad.line_ratio.max() > 10


@pytest.mark.crosscheck
@pytest.mark.slow
@pytest.mark.parametrize(("name", "speed"), [("exudyn", 15.0), ("drake", 30.0)])
def test_engine_ride_statistics_within_their_bounds(half_car, name, speed):
    """One speed per engine here, for CI's time (MuJoCo's test runs 30 m/s; the command
    ``crosscheck ride --engines`` and ``check_roads`` run both speeds for every engine)."""
    check = check_road(engine(name), half_car, IsoClass.B, speed)
    assert check.verdict is Verdict.PASS, (check.line_ratio.max(), check.rms_ratio.max())


@pytest.mark.crosscheck
def test_ride_rows_judge_each_metric_and_a_perturbed_engine_fails(half_car):
    """Every ride metric gets each engine's value within its bound; negative control: the
    engine's lines 1 % too large fail every a_w, travel and tyre-load row."""
    from harness.analysis.ride import ride_metrics
    from harness.equations.deformation import assemble

    metrics = ride_metrics(half_car, assemble(half_car), IsoClass.B, speed=30.0)
    check = check_road(engine("mujoco"), half_car, IsoClass.B, 30.0)
    rows = ride_rows(metrics, [check])
    judged = [r for r in rows if r.engines]
    assert {r.metric for r in judged} >= {"a_w (Wk)", "a_w (We)", "RMS", "DLC"}
    assert all(e.verdict is Verdict.PASS for r in judged for e in r.engines)
    for r in judged:  # the line road and the continuous spectrum agree closely
        assert r.lines == pytest.approx(r.spectrum, rel=0.05)
    loud = dataclasses.replace(check, measured=1.01 * check.measured)
    assert all(e.verdict is Verdict.FAIL for r in ride_rows(metrics, [loud])
               for e in r.engines if r.metric != "lift share")


def test_an_unknown_output_is_one_line(half_car):
    with pytest.raises(BadInput, match="unknown"):
        check_road(engine("mujoco"), half_car, IsoClass.B, 30.0, outputs=("nope",))
