"""The MuJoCo vehicle's linearised matrices against the deformation-method assembler.

Tests that compare the engine with the assembler are marked ``crosscheck``.
"""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st
from mujoco_support import MATRIX, assert_matrices
from mujoco_support import reference as reference  # a fixture
from mujoco_support import vehicle as vehicle  # a fixture
from shared_tolerances import EIGENVALUE

from harness.analysis.linear import state_space
from harness.check.compare import Tolerance, compare_matrices, relative_error
from harness.engines import mujoco as mj
from harness.engines.mujoco import diagnostics
from harness.equations.deformation import assemble
from harness.equations.matrices import MATRIX_NAMES
from harness.model.zoo import load_vehicle, vehicle_names
from harness.testing import assert_close

INVERSE_FD = Tolerance("INVERSE_FD_RTOL", 1e-9, "mjd_inverseFD differences the same forces "
                       "with its own (partly one-sided) steps: M by differences of qacc "
                       "(measured 4e-11), the rest 1e-12 or better")
STATE_MATRIX = Tolerance("STATE_MATRIX_RTOL", 1e-10, "A and B from qacc differences against "
                         "M^-1 of the same engine's forces: round-off only (measured 2e-16)")
EQUILIBRIUM_QACC = Tolerance("EQUILIBRIUM_QACC_ATOL", 1e-10, "residual acceleration at the "
                             "reference pose: preloads solved to round-off of weight-sized "
                             "forces over the masses (measured 1e-13 m/s^2)")
GRAVITY_FREE = Tolerance("GRAVITY_FREE_RTOL", 1e-9, "loaded and gravity-free linearisations "
                         "differ only by the truncation of the same differences at slightly "
                         "different tendon lengths (measured 1.4e-11)")


def sorted_eigenvalues(matrices) -> np.ndarray:
    return np.sort_complex(np.linalg.eigvals(state_space(matrices).A))


def assert_eigenvalues(ours: np.ndarray, theirs: np.ndarray) -> None:
    """Complex eigenvalues as (real, imaginary) pairs, relative to the largest."""
    assert_close("eigenvalues", np.column_stack([ours.real, ours.imag]),
                 np.column_stack([theirs.real, theirs.imag]), EIGENVALUE)


# -- matrices ------------------------------------------------------------------------------
@pytest.mark.crosscheck
def test_crosscheck_matrices_default(vehicle, reference):
    ours = mj.ENGINE.matrices(vehicle)
    assert ours.source == "mujoco"
    assert ours.coordinates == reference.coordinates and ours.inputs == reference.inputs
    assert_matrices(ours, reference, "default half_car")


@pytest.mark.crosscheck
def test_crosscheck_matrix_check_catches_a_stiffness_error(vehicle, reference):
    """Negative control: one tyre stiffness x (1 + 1e-6) in the engine's model fails."""
    wrong = mj.matrices(vehicle.with_values({"c1": vehicle.values["c1"] * (1 + 1e-6)}))
    with pytest.raises(AssertionError, match="S"):
        assert_matrices(wrong, reference, "c1 x (1 + 1e-6)")
    assert compare_matrices(wrong, reference).verdict.value == "fail"


_FACTOR = st.floats(min_value=0.5, max_value=2.0, allow_nan=False)


@pytest.mark.crosscheck
@settings(max_examples=6, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(factors=st.lists(_FACTOR, min_size=14, max_size=14))
def test_crosscheck_matrices_randomised(factors):
    base = load_vehicle("half_car")
    names = sorted(base.values)
    model = base.with_values({n: base.values[n] * f for n, f in zip(names, factors, strict=True)})
    reference = assemble(model)
    ours = mj.matrices(model)
    assert_matrices(ours, reference, f"randomised {model.values}")
    assert_eigenvalues(sorted_eigenvalues(ours), sorted_eigenvalues(reference))


@pytest.mark.crosscheck
def test_crosscheck_eigenvalues(vehicle, reference):
    ours, theirs = sorted_eigenvalues(mj.matrices(vehicle)), sorted_eigenvalues(reference)
    assert_eigenvalues(ours, theirs)


@pytest.mark.crosscheck
def test_crosscheck_step_sweep_chooses_the_step(vehicle, reference):
    """Truncation above the chosen step, round-off below it: FD_STEP sits near the bottom."""
    sweep = diagnostics.step_sweep(vehicle)
    worst = {float(h): max(relative_error(mats.matrix(n), reference.matrix(n))
                           for n in ("K", "S", "G", "H"))
             for h, mats in zip(sweep.steps, sweep.matrices, strict=True)}
    best = min(worst.values())
    assert worst[mj.FD_STEP] <= MATRIX.value
    assert worst[mj.FD_STEP] <= 10.0 * best
    assert worst[1e-2] > 100.0 * worst[mj.FD_STEP]  # truncation ~ h^2 is visible
    assert worst[1e-9] > 10.0 * worst[mj.FD_STEP]  # round-off ~ 1/h is visible


@pytest.mark.crosscheck
def test_mjd_inverse_fd_agrees(vehicle):
    ours = mj.matrices(vehicle)
    theirs = diagnostics.inverse_fd_matrices(vehicle)
    for name in MATRIX_NAMES:
        assert_close(f"mjd_inverseFD {name}", theirs.matrix(name), ours.matrix(name), INVERSE_FD)


@pytest.mark.crosscheck
def test_qacc_state_matrix_agrees(vehicle):
    system = state_space(mj.matrices(vehicle))
    fd = diagnostics.qacc_state_matrices(vehicle)
    assert_close("A from qacc", fd.A, system.A, STATE_MATRIX)
    assert_close("B from qacc", fd.B, system.B, STATE_MATRIX)


@pytest.mark.crosscheck
def test_equilibrium_and_gravity_free_linearisation(vehicle):
    eq = diagnostics.equilibrium(vehicle)
    assert_close("qacc at the reference pose", eq.qacc, np.zeros(4), EQUILIBRIUM_QACC)
    loaded = mj.matrices(vehicle)
    free = mj.matrices(vehicle, gravity=mj.Gravity.OFF)
    for name in MATRIX_NAMES:
        assert_close(f"{name} gravity-free vs loaded", free.matrix(name), loaded.matrix(name),
                     GRAVITY_FREE)


# -- every vehicle, generated from its description ----------------------------------------
@pytest.mark.crosscheck
@pytest.mark.parametrize("name", vehicle_names())
def test_crosscheck_every_vehicle_matrices(name):
    model = load_vehicle(name)
    assert_matrices(mj.ENGINE.matrices(model), assemble(model), name)
