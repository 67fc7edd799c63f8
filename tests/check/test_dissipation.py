"""The integrator-identity check: the harness's own schemes, the true engine against its
declared scheme at a large step (PASS), another scheme than declared (FAIL), the floors the
tolerance is built from, and the check inside the detection study."""

import dataclasses
import math

import numpy as np
import pytest

from harness.analysis.linear import exact_response, modes
from harness.check import dissipation
from harness.check.compare import Verdict
from harness.check.detection import evaluate, prepare
from harness.check.dissipation import (
    SCHEME_INPUT,
    Scheme,
    check_scheme,
    declared_scheme,
    scheme_response,
    spectral_radius,
)
from harness.check.faults import FaultyEngine, catalogue, find_fault
from harness.check.tolerances import (
    EXACT_TOLERANCE,
    SCHEME_ABSOLUTE_FLOOR,
    SCHEME_GEOMETRIC_COEFFICIENT,
)
from harness.engines import engine
from harness.engines.exudyn.integrate import SPECTRAL_RADIUS
from harness.equations.deformation import assemble
from harness.inputs.road import excitation as road_excitation
from harness.testing import assert_close

INTEGRATORS = ("generalized-alpha", "trapezoidal")
#: Error ratio per halving of the step of a second-order scheme: 4, within +-0.07 in log2
#: (the step is small against every mode and the C2 cleat: omega_max h <= 0.15).
ORDER_TWO_RATIO = (3.6, 4.4)
#: How far above its tolerance the other scheme must fall: the schemes differ by 4.6e-3 of
#: the peak at the large step, the tolerance is 3.9e-10, so 1e6 still leaves a decade.
FAULT_MARGIN = 1e6


def _chung_hulbert_radius(rho_inf: float, omega_h: float) -> float:
    """Chung and Hulbert's own form (equation at the alpha-weighted times), independently of
    the Arnold-Bruels form the module integrates: the spectral radius on x'' + w^2 x = 0."""
    am, af = (2 * rho_inf - 1) / (rho_inf + 1), rho_inf / (rho_inf + 1)
    g = 0.5 + af - am
    b = 0.25 * (g + 0.5) ** 2
    w2 = omega_h ** 2
    columns = []
    for d0, v0, a0 in np.eye(3):
        a1 = (-am * a0 - w2 * d0 - w2 * (1 - af) * (v0 + (0.5 - b) * a0)) / (
            (1 - am) + w2 * (1 - af) * b)
        columns.append([d0 + v0 + (0.5 - b) * a0 + b * a1, v0 + (1 - g) * a0 + g * a1, a1])
    return float(max(abs(np.linalg.eigvals(np.array(columns).T))))


@pytest.fixture
def reference(half_car):
    return assemble(half_car)


@pytest.fixture
def omega_max(reference):
    return 2 * math.pi * max(m.frequency_hz for m in modes(reference).modes)


# -- the schemes themselves (no engine) --------------------------------------------------------
@pytest.mark.parametrize("omega_h", [0.073, 0.5, 1.46, 3.0, 10.0])
def test_spectral_radius_is_chung_hulberts(omega_h):
    """The Arnold-Bruels amplification matrix has Chung-Hulbert's spectral radius; the
    trapezoidal rule is not dissipative (|amplification| = 1) at any step."""
    assert_close(f"generalized-alpha radius at {omega_h}",
                 spectral_radius(Scheme.generalized_alpha(SPECTRAL_RADIUS), omega_h),
                 _chung_hulbert_radius(SPECTRAL_RADIUS, omega_h), EXACT_TOLERANCE)
    assert_close(f"trapezoidal radius at {omega_h}",
                 spectral_radius(Scheme.newmark(0.25, 0.5), omega_h), 1.0, EXACT_TOLERANCE)


def test_generalized_alpha_dissipates_towards_rho_inf():
    """Negative control of the radius: rho_inf 0.9 damps, more at larger steps, toward 0.9."""
    scheme = Scheme.generalized_alpha(SPECTRAL_RADIUS)
    radii = [spectral_radius(scheme, w) for w in (0.073, 1.0, 10.0, 1e2, 1e4, 1e6)]
    assert all(a > b for a, b in zip(radii, radii[1:], strict=False)), radii
    assert radii[0] < 1.0 and radii[-1] > SPECTRAL_RADIUS, radii


@pytest.mark.crosscheck
@pytest.mark.parametrize("scheme", [Scheme.generalized_alpha(SPECTRAL_RADIUS),
                                    Scheme.newmark(0.25, 0.5)], ids=INTEGRATORS)
def test_scheme_converges_at_order_two(half_car, reference, scheme):
    """The harness's scheme is a second-order integrator of the linear system: its error
    against the exact linear response falls by 4 per halving of the step."""
    road = road_excitation(SCHEME_INPUT, half_car, 10.0)
    errors = []
    for h in (2e-3, 1e-3):
        t = np.arange(int(round(0.6 / h)) + 1) * h
        got = scheme_response(reference, scheme, t, road(t).u)
        want = exact_response(reference, road, t_end=0.6, dt=h, substeps=64)
        errors.append(float(np.abs(got.q - want.q).max() / np.abs(want.q).max()))
    assert ORDER_TWO_RATIO[0] < errors[0] / errors[1] < ORDER_TWO_RATIO[1], errors


def test_no_scheme_for_engines_it_does_not_cover():
    assert declared_scheme("mujoco", "rk4") is None
    assert declared_scheme("drake", "rk3-fixed") is None
    assert declared_scheme("exudyn", "trapezoidal-index2") is None
    assert declared_scheme("exudyn", "generalized-alpha") == Scheme.generalized_alpha(
        SPECTRAL_RADIUS)


# -- the engine against its declared scheme ----------------------------------------------------
@pytest.mark.crosscheck
@pytest.mark.parametrize("integrator", INTEGRATORS)
def test_exudyn_runs_its_declared_scheme(half_car, reference, omega_max, integrator):
    result = check_scheme(engine("exudyn"), half_car, reference, omega_max=omega_max,
                          integrator=integrator)
    assert result.verdict is Verdict.PASS, (result.difference, result.tolerance)
    assert 1.0 < result.omega_h < 3.0


@pytest.mark.crosscheck
@pytest.mark.parametrize("integrator", INTEGRATORS)
def test_another_scheme_than_declared_fails(half_car, reference, omega_max, integrator):
    """Negative control: the fault catalogue's integrator fault (the other scheme, labelled
    with the declared one) FAILS, by far more than the tolerance."""
    faulty = FaultyEngine(engine("exudyn"), find_fault(catalogue(half_car), "integrator"))
    result = check_scheme(faulty, half_car, reference, omega_max=omega_max,
                          integrator=integrator)
    assert result.verdict is Verdict.FAIL
    assert result.difference > FAULT_MARGIN * result.tolerance.value, result.difference


@pytest.mark.crosscheck
def test_floors_are_the_measured_ones(half_car, reference, omega_max):
    """The tolerance's constants hold for the engine where each floor dominates, and are not
    inflated: the largest measured is within a factor 2 below each constant."""
    geometric, absolute = [], []
    for integrator in INTEGRATORS:
        for height in (1e-3, 1e-2, 1e-6, 1e-5):
            profile = dataclasses.replace(SCHEME_INPUT, height=height)
            r = check_scheme(engine("exudyn"), half_car, reference, omega_max=omega_max,
                             integrator=integrator, profile=profile)
            if height >= 1e-3:
                geometric.append(r.difference / r.pitch ** 2)
            else:
                absolute.append(r.difference * r.height)
    for constant, measured in ((SCHEME_GEOMETRIC_COEFFICIENT, max(geometric)),
                               (SCHEME_ABSOLUTE_FLOOR, max(absolute))):
        assert constant.value / 2 < measured <= constant.value, (constant.name, measured)


# -- inside the detection study ----------------------------------------------------------------
@pytest.mark.crosscheck
def test_detection_study_runs_the_scheme_check(half_car):
    exudyn = prepare(engine("exudyn"), half_car, ())
    assert "scheme generalized-alpha" in exudyn.checks
    assert evaluate(exudyn, exudyn.engine, "scheme generalized-alpha").verdict is Verdict.PASS
    faulty = FaultyEngine(exudyn.engine, find_fault(catalogue(half_car), "integrator"))
    assert evaluate(exudyn, faulty, "scheme generalized-alpha").verdict is Verdict.FAIL
    assert not any(c.startswith("scheme") for c in prepare(engine("mujoco"), half_car,
                                                           ()).checks)


def test_module_constants_make_a_large_step(omega_max):
    assert 1.0 < omega_max * dissipation.SCHEME_STEP < 3.0


@pytest.mark.crosscheck
def test_sensitivity_study_catches_exudyn_integrator_fault():
    """What ``crosscheck sensitivity --engines exudyn --faults integrator --no-bisection``
    reports, on one scenario: caught by the scheme check only, no blind spot, no false alarm."""
    from harness.check.sensitivity import SensitivityConfig, run

    report = run(SensitivityConfig(engines=("exudyn",), faults=("integrator",),
                                   scenarios=("cleat-10",), seeds=(), bisection=False))
    (outcome,) = report.outcomes
    assert outcome.caught_by == ("scheme generalized-alpha",)
    assert report.targets.met and not report.targets.blind_spots
