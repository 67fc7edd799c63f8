"""Linear analysis: modes, frequency response and the exact discrete-time response."""

import numpy as np
import pytest
from scipy.integrate import solve_ivp

from harness.analysis.linear import (
    Transition,
    exact_response,
    frequency_response,
    modes,
    state_space,
    undamped_frequencies_hz,
)
from harness.check.compare import Tolerance
from harness.equations.deformation import assemble
from harness.inputs.excitation import Excitation, InputSample
from harness.testing import assert_close

#: FOH-exact vs an adaptive RK45 at rtol 1e-10: the reference's own error plus the hold error
#: (dt/substeps)^2 * |u''| / 8 with h = 1.25e-4 s on a 2 Hz sine (~1e-7 of the peak).
FOH_VS_ADAPTIVE_RTOL = 1e-6
#: Static limit of the frequency response: round-off of one 4x4 solve.
STATIC = Tolerance("STATIC_RTOL", 1e-10, "round-off of one 4x4 solve, relative to the largest")
#: The modes' eigenvalues against numpy's of the same A: the same LAPACK call, sorted.
EIGENVALUES = Tolerance("SAME_EIGENPROBLEM_RTOL", 1e-12, "one LAPACK eigenvalue problem both ways")
#: The equation of motion at every sample: qdd is solved from it, so only that solve's round-off
#: separates the two sides (relative to the largest force).
RESIDUAL = Tolerance("EQUATION_OF_MOTION_RTOL", 1e-10, "round-off of one 4x4 solve per sample")


def _sine(inputs, amplitude=0.01, hz=2.0, delay=0.1):
    w = 2 * np.pi * hz

    def function(t):
        cols = [np.clip(t - k * delay, 0, None) for k in range(len(inputs))]
        tt = np.stack(cols, axis=1)
        on = (tt > 0).astype(float)
        # (1 - cos) ramp-free: u = a sin^2(w t / 2) is smooth at the start
        u = amplitude * np.sin(w * tt / 2) ** 2 * on
        ud = amplitude * w / 2 * np.sin(w * tt) * on
        udd = amplitude * w**2 / 2 * np.cos(w * tt) * on
        return InputSample(u, ud, udd)

    return Excitation(inputs, function, "sin^2")


def test_modes_are_the_eigenvalues(half_car):
    mat = assemble(half_car)
    table = modes(mat)
    eig = np.linalg.eigvals(state_space(mat).A)
    upper = np.sort_complex(eig[eig.imag > 0])
    got = np.sort_complex(np.array([m.eigenvalue for m in table.modes]))
    assert_close("eigenvalues", np.column_stack([got.real, got.imag]),
                 np.column_stack([upper.real, upper.imag]), EIGENVALUES)
    freqs = [m.frequency_hz for m in table.modes]
    assert freqs == sorted(freqs)
    assert all(0 < m.damping_ratio < 1 for m in table.modes)


def test_undamped_frequencies_bracket_the_damped(half_car):
    f = undamped_frequencies_hz(assemble(half_car))
    assert 0.9 < f[0] < 1.6 and 9 < f[-1] < 14  # bounce/pitch and wheel hop of a car


def test_static_frequency_response(half_car):
    mat = assemble(half_car)
    fr = frequency_response(mat, np.array([0.0]))
    assert_close("static frequency response", fr.displacement[0].real,
                 np.linalg.solve(mat.S, mat.H), STATIC)


@pytest.mark.parametrize("substeps", [8])
def test_foh_exact_agrees_with_adaptive(half_car, substeps):
    mat = assemble(half_car)
    exc = _sine(mat.inputs)
    t_end, dt = 2.0, 1e-3
    resp = exact_response(mat, exc, t_end=t_end, dt=dt, substeps=substeps)
    ss = state_space(mat)

    def rhs(t, x):
        s = exc(np.array([t]))
        return ss.A @ x + ss.B @ np.concatenate([s.u[0], s.ud[0]])

    sol = solve_ivp(rhs, (0, t_end), np.zeros(8), t_eval=resp.t, rtol=1e-10, atol=1e-13,
                    method="DOP853")
    q_ref = sol.y[:4].T
    peak = np.abs(q_ref).max(axis=0)
    err = np.abs(resp.q - q_ref).max(axis=0) / peak
    assert err.max() < FOH_VS_ADAPTIVE_RTOL, err
    # the equation of motion holds at every sample
    lhs = resp.qdd @ mat.M.T + resp.qd @ mat.K.T + resp.q @ mat.S.T
    assert_close("equation of motion", lhs, resp.ud @ mat.G.T + resp.u @ mat.H.T, RESIDUAL)


#: The modal recursion against the plain state loop: the same exact discretisation, round-off
#: cond(V) * eps * steps at most (cond about 1e2 for the zoo, 2000 steps).
MODAL_VS_LOOP = Tolerance("MODAL_VS_LOOP_RTOL", 1e-10,
                          "one exact recursion two ways; round-off cond(V) eps per step")


def test_modal_recursion_equals_the_state_loop(any_model):
    mat = assemble(any_model)
    exc = _sine(mat.inputs)
    transition = Transition.first_order_hold(state_space(mat), 1e-3)
    sample = exc(np.arange(2001) * 1e-3)
    w = np.hstack([sample.u, sample.ud])
    x0 = np.zeros(2 * len(mat.coordinates))
    modal = transition.run(x0, w)
    loop = transition._run_loop(x0, w[:-1] @ transition.Gamma0.T + w[1:] @ transition.Gamma1.T)
    assert_close(f"states of {any_model.name}", modal, loop, MODAL_VS_LOOP)


def test_modal_table_reports_damped_and_undamped_frequencies_apart():
    """|lambda|/2pi of the damped modes is not the undamped S v = w^2 M v frequency (2 % here)."""
    from harness.analysis.linear import modes
    from harness.equations.deformation import assemble
    from harness.model.zoo import load_vehicle

    table = modes(assemble(load_vehicle("half_car")))
    damped = np.array([m.frequency_hz for m in table.modes])
    undamped = np.array(table.undamped_frequencies_hz)
    assert len(undamped) == len(damped)
    assert np.all(np.abs(damped / undamped - 1) > 0.01)  # the control: they are not one number
    assert np.all(np.abs(damped / undamped - 1) < 0.05)
