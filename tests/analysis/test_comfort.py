"""ISO 2631-1 comfort: Wk against the standard's table, the time-domain filter against the
gain, the weighted RMS of an exact spectrum, and the comfort bands; each with its control."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from harness.analysis import comfort
from harness.analysis.comfort import Weighting, crest_factor, gain, vdv, weighted
from harness.check.compare import Tolerance
from harness.errors import BadInput
from harness.testing import assert_close

#: ISO 2631-1:1997 Table 3, Wk x 1000 at the one-third-octave band centres 0.1 .. 100 Hz.
TABLE_HZ = (0.1, 0.125, 0.16, 0.2, 0.25, 0.315, 0.4, 0.5, 0.63, 0.8, 1, 1.25, 1.6, 2, 2.5,
            3.15, 4, 5, 6.3, 8, 10, 12.5, 16, 20, 25, 31.5, 40, 50, 63, 80, 100)
WK_X1000 = (31.2, 48.6, 79.0, 121, 182, 263, 352, 418, 459, 477, 482, 484, 494, 531, 631, 804,
            967, 1039, 1054, 1036, 988, 902, 768, 636, 513, 405, 314, 246, 186, 132, 88.7)
#: The table gives three significant digits: one unit of its last digit bounds its rounding
#: (the largest difference to the filter is 0.7 units, at 16 Hz).
TABLE_UNITS = 1.0
#: A sine's steady weighted amplitude against |Wk(f)|: lsim is exact for a piecewise-linear
#: input, so only the hold of the sine at dt = 1e-4 s (omega dt)^2 / 12 ~ 1e-4 at 25 Hz.
SINE = Tolerance("WEIGHTED_SINE_RTOL", 2e-4, "first-order hold of a sine at dt = 1e-4 s: "
                 "(omega dt)^2 / 12 = 2e-4 at 25 Hz")


#: The weighted anchor's own accuracy: the Lyapunov equation of the vehicle with Wk's states,
#: balanced (residual 9e-15 of its right-hand side), whose balancing spans 12 decades (the
#: filter's companion form): measured 2.3e-10 from the spectral integral, whose own error
#: estimate is 1.6e-14. Ten times the measured.
WEIGHTED_ANCHOR = Tolerance("WEIGHTED_ANCHOR_RTOL", 2e-9, "the augmented Lyapunov solve, "
                            "balanced over 12 decades: measured 2.3e-10")


def _last_digit_unit(v: float) -> float:
    return 0.1 if v < 100 else 1.0


def _table_misses(weighting) -> list[tuple[float, float, float]]:
    got = 1000 * np.abs(gain(weighting, TABLE_HZ))
    return [(f, g, want) for f, g, want in zip(TABLE_HZ, got, WK_X1000, strict=True)
            if abs(g - want) > TABLE_UNITS * _last_digit_unit(want)]


def test_wk_equals_the_standards_table():
    assert _table_misses(Weighting.WK) == []


def test_a_wrong_filter_parameter_misses_the_table(monkeypatch):
    """Negative control: the upward step at 2.5 Hz instead of 2.37 Hz."""
    wrong = dataclasses.replace(Weighting.WK.value, f5=2.5)
    monkeypatch.setattr(comfort, "_polynomials", lambda w, real=comfort._polynomials:
                        real(type("W", (), {"value": wrong})()))
    assert _table_misses(Weighting.WK)


@pytest.mark.parametrize("f", [0.8, 5.0, 25.0])
def test_the_time_filter_has_the_gain(f):
    """A sine through the filter settles to |Wk(f)| times its amplitude. Negative control: the
    gain at another frequency is not it."""
    t = np.arange(0.0, 30.0, 1e-4)
    out = weighted(Weighting.WK, t, np.sin(2 * np.pi * f * t))
    settled = out[t > 20.0]
    amplitude = np.sqrt(2 * np.mean(settled**2))  # over whole periods
    assert_close(f"weighted sine at {f} Hz", amplitude, abs(gain(Weighting.WK, f)), SINE)
    with pytest.raises(AssertionError):
        assert_close("another band", amplitude, abs(gain(Weighting.WK, 2 * f)), SINE)


def test_vdv_and_crest_factor_of_a_sine():
    """A sine of amplitude A over whole periods T: VDV^4 = 3 A^4 T / 8 (trapezoidal rule on
    a periodic integrand: exact to round-off), crest factor sqrt(2) (the samples of whole
    periods, each once, and the peak on the grid). Negative control: half the amplitude."""
    t = np.arange(0.0, 10.0 + 5e-5, 1e-4)
    a = 2.0 * np.sin(2 * np.pi * 2.5 * t)
    exact = Tolerance("PERIODIC_SAMPLES_RTOL", 1e-9, "sums of a periodic signal over whole "
                      "periods: round-off of 1e5 terms")
    assert_close("VDV", vdv(t, a), (3 * 2.0**4 * 10.0 / 8) ** 0.25, exact)
    assert_close("crest factor", crest_factor(a[:-1]), np.sqrt(2), exact)
    with pytest.raises(AssertionError):
        assert_close("VDV at half", vdv(t, a / 2), (3 * 2.0**4 * 10.0 / 8) ** 0.25, exact)


def test_comfort_bands_overlap_as_the_standards():
    assert comfort.comfort(0.1) == ("not uncomfortable",)
    assert comfort.comfort(0.55) == ("a little uncomfortable", "fairly uncomfortable")
    assert comfort.comfort(3.0) == ("extremely uncomfortable",)
    with pytest.raises(BadInput):
        comfort.comfort(float("nan"))
    with pytest.raises(BadInput):
        weighted(Weighting.WK, np.arange(3.0), np.array([0.0, np.nan, 1.0]))
    with pytest.raises(BadInput):
        weighted(Weighting.WK, np.array([0.0, 1.0, 3.0]), np.zeros(3))


def test_weighted_rms_of_an_exact_spectrum_equals_the_augmented_lyapunov_equation():
    """a_w^2 of the quarter car's body acceleration under a white road velocity: the spectral
    integral of |Wk|^2 |H|^2 G against the Lyapunov equation of the vehicle's road-relative
    state space (written by hand, ``test_spectra``) with Wk's states appended, driven by the
    body acceleration. Negative control: unweighted, the variance is another."""
    import math

    import scipy.linalg
    import scipy.signal
    from test_spectra import G0, _quarter_car, _white_velocity

    from harness.equations.deformation import assemble

    model = _quarter_car()
    v = model.values
    mw, mb, ct, cs, ks = (v[k] for k in ("mw", "mb", "ct", "cs", "ks"))
    a = np.array([[0, 0, 1, 0], [0, 0, 0, 1],
                  [(-ct - cs) / mw, cs / mw, -ks / mw, ks / mw],
                  [cs / mb, -cs / mb, ks / mb, -ks / mb]])
    b = np.array([[-1.0], [-1.0], [0.0], [0.0]])
    fa, fb, fc, fd = scipy.signal.tf2ss(*comfort._polynomials(Weighting.WK))
    assert np.allclose(fd, 0.0)  # strictly proper: no feedthrough
    nf = fa.shape[0]
    big = np.block([[a, np.zeros((4, nf))], [fb @ a[3:4], fa]])
    drive = np.vstack([b, np.zeros((nf, 1))])
    out = np.hstack([np.zeros(4), fc[0]])
    # the filter's companion form spans 0.4 .. 100 Hz (cond 1e13): solve it balanced
    balanced, t = scipy.linalg.matrix_balance(big, permute=False)
    inv = np.linalg.inv(t)
    p = scipy.linalg.solve_continuous_lyapunov(balanced, -(inv @ drive) @ (inv @ drive).T
                                               * (G0 / 2))
    want = float(out @ t @ p @ t.T @ out)
    got = comfort.weighted_mean_square(model, assemble(model), "acc_q2", _white_velocity,
                                       speed=20.0, band_hz=(0.0, math.inf))
    assert got.error <= 1e-12 * got.value
    assert_close("a_w^2", got.value, want, WEIGHTED_ANCHOR)
    unweighted = float(a[3] @ (t @ p @ t.T)[:4, :4] @ a[3])
    with pytest.raises(AssertionError):
        assert_close("unweighted", unweighted, want, WEIGHTED_ANCHOR)


#: We at ISO 8041's reference frequency for it, 100 rad/s (15.915 Hz), to the four digits
#: ZETLAB's page on its weighting filters prints (ISO 8041's reference values): We 0.06287.
#: (Wd 0.1261 and Wc 0.5145 there follow from the same table's parameters as well.)
WE_REFERENCE = (100 / (2 * np.pi), 0.06287)
#: Half a unit of the fourth significant digit: the printed value's rounding.
WE_DIGITS = 0.5e-5


def test_we_equals_its_value_at_the_reference_frequency():
    f, want = WE_REFERENCE
    assert abs(abs(gain(Weighting.WE, f)) - want) <= WE_DIGITS


def test_a_wrong_we_transition_misses_its_reference_value(monkeypatch):
    """Negative control: the a-v transition at 2 Hz (Wd's) instead of 1 Hz."""
    wrong = dataclasses.replace(Weighting.WE.value, f3=2.0, f4=2.0)
    monkeypatch.setattr(comfort, "_polynomials", lambda w, real=comfort._polynomials:
                        real(type("W", (), {"value": wrong})()))
    f, want = WE_REFERENCE
    assert abs(abs(gain(Weighting.WE, f)) - want) > WE_DIGITS
