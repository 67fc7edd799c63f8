"""Exact spectra (``harness.analysis.spectra``) against closed forms derived independently.

Anchors, each with its negative control:

- the quarter car with an undamped tyre under a white-noise road velocity: the variances of
  body acceleration, suspension working space and tyre load from the Lyapunov equation of a
  state space written here by hand in coordinates relative to the road (not from the
  assembler), against the spectral integral over 0..inf;
- the classical residue result for the same vehicle: the working space's variance is
  ``G0 (m_body + m_wheel) / (4 k_s)``, whatever the tyre's stiffness;
- the summed transfer of a half car over one road, both wheels delayed: a sum of cosines (an
  ISO road's lines) through ``H_sum`` equals the exact time response of the same road once
  the start has decayed.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
import scipy.linalg

from harness.analysis.linear import exact_response
from harness.analysis.spectra import mean_square, summed, transfer
from harness.check.compare import Tolerance
from harness.equations.deformation import assemble
from harness.inputs.excitation import Excitation, InputSample
from harness.model.zoo import load_vehicle
from harness.testing import assert_close

#: White road velocity, one-sided PSD [m^2/s^2 per Hz]: G0 = (2 pi n0)^2 Gd(n0) v for an ISO
#: road of waviness 2 (class C at 20 m/s: about 0.2).
G0 = 0.2
#: Spectral integral against the closed forms: quad is asked for 1e-13 per panel, and its
#: error estimates (returned with the value) stay below 1e-12 relative; the Lyapunov solve is
#: backward stable (condition of the 4x4 problem < 1e3): 1e-10 is the issue's target and holds
#: with two decades to spare.
ANCHOR = Tolerance("SPECTRAL_ANCHOR_RTOL", 1e-10, "quad at 1e-13 per panel (its own estimate "
                   "< 1e-12 relative) against a backward-stable Lyapunov solve (measured "
                   "2e-16 .. 3e-14)")
#: Steady-state line response against the exact time response: the first-order hold's error
#: (dt / 8)^2 |u''| / 8 relative to the peak, about 1e-7 on these lines at dt = 1e-3 s, and the
#: start's transient, decayed by exp(-zeta omega t) < 1e-9 after 30 s.
LINES = Tolerance("LINE_SPECTRUM_RTOL", 1e-6, "first-order hold at dt/8 (~1e-7 of the peak) "
                  "and a decayed start transient (< 1e-9); measured 7e-8 (q4) .. 4e-7 "
                  "(body acceleration)")


def _white_velocity(f):
    """The road displacement's PSD for a white road velocity of PSD G0 [m^2/Hz]."""
    return G0 / (2 * np.pi * f) ** 2


def _quarter_car():
    return load_vehicle("quarter_car").with_values({"kt": 0.0})


def _lyapunov_variances(values) -> dict[str, float]:
    """Stationary variances of the quarter car driven by a white road velocity xi.

    States ``[y_w, y_b, v_w, v_b]`` with ``y = z - u`` (relative to the road) and
    ``v = z'``; ``y' = v - xi``. Written from the vehicle's parameters alone. A white noise of
    one-sided PSD G0 has intensity W = G0 / 2 in ``A P + P A^T + B W B^T = 0``.
    """
    mw, mb, ct, cs, ks = (values[k] for k in ("mw", "mb", "ct", "cs", "ks"))
    a = np.array([[0, 0, 1, 0],
                  [0, 0, 0, 1],
                  [(-ct - cs) / mw, cs / mw, -ks / mw, ks / mw],
                  [cs / mb, -cs / mb, ks / mb, -ks / mb]])
    b = np.array([[-1.0], [-1.0], [0.0], [0.0]])
    p = scipy.linalg.solve_continuous_lyapunov(a, -b @ b.T * (G0 / 2))
    outputs = {"acc_q2": a[3], "travel_suspension": np.array([-1.0, 1.0, 0, 0]),
               "force_tyre": np.array([-ct, 0, 0, 0])}
    return {name: float(c @ p @ c) for name, c in outputs.items()}


@pytest.mark.parametrize("output", ["acc_q2", "travel_suspension", "force_tyre"])
def test_quarter_car_variances_equal_the_lyapunov_equation(output):
    model = _quarter_car()
    got = mean_square(model, assemble(model), output, _white_velocity, speed=20.0,
                      band_hz=(0.0, math.inf))
    want = _lyapunov_variances(model.values)[output]
    assert got.error <= 1e-12 * got.value
    assert_close(f"variance of {output}", got.value, want, ANCHOR)


def test_working_space_equals_the_residue_closed_form():
    model = _quarter_car()
    v = model.values
    got = mean_square(model, assemble(model), "travel_suspension", _white_velocity,
                      speed=20.0, band_hz=(0.0, math.inf)).value
    assert_close("G0 (mb + mw) / (4 ks)", got, G0 * (v["mb"] + v["mw"]) / (4 * v["ks"]), ANCHOR)


def test_a_vehicle_one_ppm_off_misses_the_anchors():
    """Negative control: the suspension damping 1 ppm off moves both anchors by ~1e-6, far
    beyond their tolerance."""
    model = _quarter_car()
    wrong = model.with_values({"ks": model.values["ks"] * (1 + 1e-6)})
    for output in ("acc_q2", "travel_suspension"):
        got = mean_square(wrong, assemble(wrong), output, _white_velocity, speed=20.0,
                          band_hz=(0.0, math.inf)).value
        with pytest.raises(AssertionError):
            assert_close(output, got, _lyapunov_variances(model.values)[output], ANCHOR)


def _lines_excitation(model, speed, n, amplitude, phase):
    """The road sum a_i cos(2 pi n_i s + phi_i) met by each wheel at its delay."""
    x = np.array([float(model.evaluate(i.x, model.values)) for i in model.inputs])
    lag = x - x.min()

    def sample(t):
        s = speed * t[:, None, None] - lag[None, :, None]
        arg = 2 * np.pi * n * s + phase
        k = 2 * np.pi * n * speed
        return InputSample((amplitude * np.cos(arg)).sum(-1),
                           (-k * amplitude * np.sin(arg)).sum(-1),
                           (-k**2 * amplitude * np.cos(arg)).sum(-1))

    return Excitation(model.input_names, sample, "lines")


@pytest.mark.parametrize("output", ["q1", "q4", "acc_body_cg"])
def test_summed_transfer_is_the_steady_response_to_a_line_road(output):
    """A half car at 15 m/s over five road lines, wheels 2.7 m apart: the time response's
    coordinates after 30 s equal ``Re sum a_i H_sum(f_i) exp(j(omega_i t + phi_i))``. Negative
    control: without the rear wheel's delay (both wheels in phase) they do not."""
    model, speed = load_vehicle("half_car"), 15.0
    n = np.array([0.03, 0.07, 0.11, 0.4, 1.3])  # cycles/m: 0.45 .. 19.5 Hz at 15 m/s
    amplitude = np.array([4e-3, 2e-3, 1e-3, 2e-4, 3e-5])
    phase = np.array([0.3, 2.0, 4.1, 1.0, 5.5])
    exc = _lines_excitation(model, speed, n, amplitude, phase)
    mat = assemble(model)
    t_end, dt = 32.0, 1e-3
    resp = exact_response(mat, exc, t_end=t_end, dt=dt, substeps=8)
    f = n * speed
    h = transfer(model, mat, f)
    column = h.outputs.index(output)
    tail = resp.t >= 30.0
    t = resp.t[tail]

    def predicted(gain):
        return np.real((amplitude * gain * np.exp(1j * phase))[None, :]
                       * np.exp(2j * np.pi * f[None, :] * t[:, None])).sum(axis=1)

    if output.startswith("acc_body"):
        from harness.analysis.outputs import derived_outputs

        derived = derived_outputs(model, resp)
        got = derived.values[tail, derived.names.index(output)]
    else:
        got = resp.q[tail, model.coordinate_names.index(output)]
    want = predicted(summed(h, model, speed)[:, column])
    assert_close(f"{output} on road lines", got, want, LINES)
    in_phase = predicted(h.values[:, column, :].sum(axis=1))
    with pytest.raises(AssertionError):
        assert_close(f"{output} without the delay", got, in_phase, LINES)


def test_ride_rms_on_an_iso_road_is_the_band_integral():
    """On an ISO road (waviness 2: a white road velocity of PSD G0 = (2 pi n0)^2 Gd(n0) v) the
    band-limited mean square is below the whole-band anchor and approaches it as the band
    widens; the band itself is v times 0.01 .. 5 cycles/m."""
    from harness.analysis.spectra import BAND_CYCLES_PER_M, ride_mean_square
    from harness.inputs.iso8608 import N0, IsoClass

    model, speed = _quarter_car(), 20.0
    mat = assemble(model)
    got = ride_mean_square(model, mat, "travel_suspension", IsoClass.C, speed=speed)
    assert got.band_hz == tuple(b * speed for b in BAND_CYCLES_PER_M)
    g0 = (2 * np.pi * N0) ** 2 * IsoClass.C.gd_n0 * speed
    whole = g0 * (model.values["mb"] + model.values["mw"]) / (4 * model.values["ks"])
    assert 0.9 * whole < got.value < whole and got.error < 1e-12 * got.value


def test_bad_spectral_input_is_one_line():
    from harness.errors import BadInput

    model = _quarter_car()
    for action in (lambda: transfer(model, assemble(model), [-1.0]),
                   lambda: transfer(model, assemble(model), [1.0]).column("acc_nowhere"),
                   lambda: mean_square(model, assemble(model), "q1", _white_velocity,
                                       speed=-3.0, band_hz=(0.1, 1.0))):
        with pytest.raises(BadInput) as info:
            action()
        assert "\n" not in str(info.value)
