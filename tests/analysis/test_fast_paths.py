"""The fast paths of the exact response and the random road against the plain ways they replace.

Each fast path gives the same numbers as its plain counterpart within a named round-off bound,
and each has a negative control: the plain way on a perturbed problem differs by far more.
"""

from __future__ import annotations

import numpy as np
import pytest

from harness.analysis.linear import exact_response, state_space
from harness.analysis.transition import Transition, _scan, output_step, phi_functions
from harness.check.compare import Tolerance
from harness.equations.deformation import assemble
from harness.inputs import iso8608
from harness.inputs.iso8608 import GRID_DEVIATION, IsoRandomRoad
from harness.inputs.scenarios import get_scenario
from harness.model.zoo import chain_model, load_vehicle
from harness.testing import assert_close

#: The angle-addition road against one cosine per line and point: phases of up to k s = 1.3e4
#: rad are rounded at 2e-12 rad either way, summed over 256 lines (relative to the peak).
GRID_ROAD = Tolerance("GRID_ROAD_RTOL", 1e-11, "phase round-off 2e-12 rad per line, 256 lines")
#: The blocked doubling scan against the one-step loop: round-off of at most 64 products per
#: block, relative to the largest modal coordinate.
SCAN = Tolerance("SCAN_RTOL", 1e-12, "one exact recursion two ways; round-off per step")
#: The output-step recursion against stepping every sample and keeping every s-th: the same
#: exact discretisation, round-off of s-fold powers and sums.
OUTPUT_STEP = Tolerance("OUTPUT_STEP_RTOL", 4e-10, "one exact recursion two ways: the worst-case "
                        "round-off of the longest (19,200 steps at 64 substeps) is N eps cond(V) "
                        "= 19,200 x 2.2e-16 x 92 (the half car's modal basis) = 3.9e-10; "
                        "measured 1.3e-11 (7e-12 on another machine)")


def _direct(road: IsoRandomRoad, s: np.ndarray):
    return iso8608._anywhere(road.lines, s)


@pytest.mark.parametrize("start, step, count", [(0.0, 1e-2, 20_001), (-3.2, 6.25e-4, 1_000),
                                                 (412.5, 1e-3 / 16 * 20, 513)])
def test_road_on_a_grid_equals_one_cosine_per_point(start, step, count):
    road = IsoRandomRoad("D", seed=3)
    s = start + np.arange(count) * step
    fast = road.evaluate(s)
    for name, plain in zip(("z", "dz", "ddz"), _direct(road, s), strict=True):
        assert_close(f"road {name}", getattr(fast, name), plain, GRID_ROAD)


def test_road_off_a_grid_takes_the_plain_way():
    s = np.arange(5_000) * 1e-2
    assert iso8608._even_step(s) is not None
    jitter = s.copy()
    jitter[2_500] += 100 * GRID_DEVIATION  # no longer a grid: the plain way, exactly
    assert iso8608._even_step(jitter) is None
    road = IsoRandomRoad("C")
    np.testing.assert_array_equal(road.evaluate(jitter).z, _direct(road, jitter)[0])


def test_grid_road_negative_control():
    """The fast path on a grid shifted by one step differs from the plain way by far more."""
    road = IsoRandomRoad("D")
    s = np.arange(2_000) * 1e-2
    shifted = road.evaluate(s + 1e-2).z
    with pytest.raises(AssertionError):
        assert_close("shifted road", shifted, _direct(road, s)[0], GRID_ROAD)


def test_scan_equals_the_step_loop():
    rng = np.random.default_rng(1)
    factor = np.r_[1.0, 0.999 * np.exp(1j * rng.uniform(0, 1, 5))]
    for steps in (1, 63, 64, 65, 3_001):
        drive = rng.normal(size=(steps, 6)) + 1j * rng.normal(size=(steps, 6))
        start = rng.normal(size=6) + 0j
        loop = np.empty((steps + 1, 6), complex)
        loop[0] = start
        for k in range(steps):
            loop[k + 1] = factor * loop[k] + drive[k]
        got = _scan(factor, drive, start)
        assert_close(f"scan of {steps}", got.view(float), loop.view(float), SCAN)
        with pytest.raises(AssertionError):  # negative control: one drive dropped
            wrong = _scan(factor, np.r_[drive[:-1], np.zeros((1, 6))], start)
            assert_close(f"scan of {steps}", wrong.view(float), loop.view(float), SCAN)


@pytest.mark.parametrize("substeps", [1, 4, 64])
def test_output_step_equals_every_sample_kept_every_sth(substeps):
    model = load_vehicle()
    mat = assemble(model)
    scenario = get_scenario("pothole-15")
    h = 1e-3 / substeps
    t = np.arange(300 * substeps + 1) * h
    sample = scenario.excitation(model)(t)
    w = np.hstack([sample.u, sample.ud])
    transition = Transition.first_order_hold(state_space(mat), h)
    plain = transition._run_loop(np.zeros(8), w[:-1] @ transition.Gamma0.T
                                 + w[1:] @ transition.Gamma1.T)[::substeps]
    step = transition.output_step(substeps)
    assert_close(f"modal output step /{substeps}", step.states(np.zeros(8), step.drive(w)),
                 plain, OUTPUT_STEP)
    with pytest.raises(AssertionError):  # negative control: the later input 1e-6 too large
        wrong = w.copy()
        wrong[len(w) // 2:] *= 1 + 1e-6
        assert_close("perturbed", step.states(np.zeros(8), step.drive(wrong)), plain,
                     OUTPUT_STEP)


def test_exact_response_in_chunks_equals_one_piece(monkeypatch):
    """The input sampled in chunks of output steps gives the response of one piece."""
    from harness.analysis import linear

    model = load_vehicle()
    mat = assemble(model)
    scenario = get_scenario("iso-d-10")
    exc = scenario.excitation(model)
    whole = exact_response(mat, exc, t_end=0.5, dt=1e-3, substeps=8)
    monkeypatch.setattr(linear, "_CHUNK_SAMPLES", 8 * 37)
    pieces = exact_response(mat, exc, t_end=0.5, dt=1e-3, substeps=8)
    np.testing.assert_array_equal(pieces.t, whole.t)
    assert_close("chunked u", pieces.u, whole.u, GRID_ROAD)
    assert_close("chunked q", pieces.q, whole.q, GRID_ROAD)
    assert_close("chunked qdd", pieces.qdd, whole.qdd, GRID_ROAD)


def _states_of(step, w, nx):
    return step.states(np.zeros(nx), step.drive(w))


@pytest.mark.parametrize("name", ["half_car", "chain64"])
@pytest.mark.parametrize("substeps", [1, 8])
def test_output_step_from_the_modes_of_a_equals_the_hold_transition(name, substeps):
    """The hold's input matrices from A's modes (phi functions) give the states of the
    augmented matrix exponential's Gamma0, Gamma1."""
    model = load_vehicle() if name == "half_car" else chain_model(64)
    mat = assemble(model)
    system = state_space(mat)
    h = 1e-3 / substeps
    sample = get_scenario("pothole-15").excitation(model)(np.arange(300 * substeps + 1) * h)
    w = np.hstack([sample.u, sample.ud])
    nx = len(system.A)
    want = _states_of(Transition.first_order_hold(system, h).output_step(substeps), w, nx)
    assert_close(f"{name} states /{substeps}", _states_of(output_step(system, h, substeps), w,
                                                          nx), want, _modal_tolerance(system,
                                                                                      substeps))


def _modal_tolerance(system, substeps: int) -> Tolerance:
    """Two modal recursions in one eigenvector basis V, their hold matrices computed two ways.

    The worst-case rounding of an inner product of length n is n eps (Higham, gamma_n); each
    substep applies a few (4: the transition, the two hold matrices and the basis change)
    products of length nx, each carrying V's conditioning, and the errors add over the
    substeps. A fitted 2 nx was exceeded by a factor 1.6 on another CPU (the BLAS kernels
    round differently), so the bound is the worst case, not a fit. Measured 8e-14 to 2.5e-11
    (half car to chain256)."""
    lam, vec = np.linalg.eig(system.A)
    cond = float(np.linalg.norm(vec, 1) * np.linalg.norm(np.linalg.inv(vec), 1))
    nx = len(system.A)
    return Tolerance("MODAL_HOLD_RTOL", 4 * nx * cond * np.finfo(float).eps * substeps,
                     f"4 nx cond(V) eps per substep, nx = {nx}, cond(V) = {cond:.1e}")


def test_output_step_check_catches_the_hold_matrices_swapped():
    """Negative control: the same comparison with Gamma0 and Gamma1 exchanged (the input's
    start and end of each interval mixed up) fails."""
    mat = assemble(load_vehicle())
    system = state_space(mat)
    sample = get_scenario("pothole-15").excitation(load_vehicle())(np.arange(301) * 1e-3)
    w = np.hstack([sample.u, sample.ud])
    hold = Transition.first_order_hold(system, 1e-3)
    swapped = Transition(hold.dt, hold.Phi, hold.Gamma1, hold.Gamma0)
    with pytest.raises(AssertionError):
        assert_close("states, hold swapped", _states_of(output_step(system, 1e-3, 1), w, 8),
                     _states_of(swapped.output_step(1), w, 8), _modal_tolerance(system, 1))


#: phi1, phi2 against 60-digit references: a few roundings of exp and one division, relative
#: (the closed forms above |mu| = 0.5 lose at most eps / |mu|^2 <= 4 eps to cancellation);
#: measured at most 4.4e-16.
PHI = Tolerance("PHI_RTOL", 32 * np.finfo(float).eps, "a few roundings and one division; "
                "cancellation above |mu| = 0.5 at most 4 eps (measured 4.4e-16)")


def _phi_reference(mu: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    import mpmath

    with mpmath.workdps(60):
        zs = [mpmath.mpc(z.real, z.imag) for z in mu]
        return (np.array([complex(mpmath.expm1(z) / z) for z in zs]),
                np.array([complex((mpmath.expm1(z) - z) / z**2) for z in zs]))


def _relative(got, want):
    return float(np.max(np.abs(got - want) / np.abs(want)))


def test_phi_functions_against_sixty_digits():
    rng = np.random.default_rng(3)
    size = 10.0 ** rng.uniform(-10, 2.7, 300)
    angle = rng.uniform(0, 2 * np.pi, 300)
    mu = np.r_[size * np.exp(1j * angle), 0.5, -0.5, 0.4999999, -700 + 3j]
    _e, phi1, phi2 = phi_functions(mu)
    want1, want2 = _phi_reference(mu)
    for name, got, want in (("phi1", phi1, want1), ("phi2", phi2, want2)):
        error = _relative(got, want)
        assert error <= PHI.value, f"{name}: {error:.2e} > {PHI.name} {PHI.value:.1e}"
    _e, phi1, phi2 = phi_functions(np.zeros(1))
    assert phi1[0] == 1.0 and phi2[0] == 0.5


def test_phi_check_catches_the_closed_form_at_small_mu():
    """Negative control: phi2's closed form at |mu| = 1e-6 (what the series avoids) loses
    its digits to cancellation, and the comparison sees it."""
    mu = np.array([1e-6 + 1e-6j])
    naive = (np.exp(mu) - 1.0 - mu) / mu**2
    assert _relative(naive, _phi_reference(mu)[1]) > PHI.value


def test_output_step_keeps_the_states_recursion_where_v_is_ill_conditioned(monkeypatch):
    """Above the condition limit ``output_step`` gives the augmented exponential's states
    recursion (no modal basis), and its states are the modal ones."""
    from harness.analysis import transition

    system = state_space(assemble(load_vehicle()))
    sample = get_scenario("pothole-15").excitation(load_vehicle())(np.arange(301) * 1e-3)
    w = np.hstack([sample.u, sample.ud])
    modal = output_step(system, 1e-3, 4)
    monkeypatch.setattr(transition, "MODAL_RECURSION_MAX_COND", 1.0)
    states = output_step(system, 1e-3, 4)
    assert modal.back is not None and states.back is None
    assert_close("states recursion", _states_of(states, w[:301], 8),
                 _states_of(modal, w[:301], 8), _modal_tolerance(system, 4))
