"""The paper's three derivations agree, and the two backends of the assembler agree."""

import numpy as np
import pytest
import sympy
from hypothesis import given, settings
from hypothesis import strategies as st

from harness.analysis.linear import undamped_frequencies_hz
from harness.check.compare import Tolerance
from harness.equations.classical import Method, compare_methods, derive
from harness.equations.deformation import assemble, assemble_symbolic
from harness.equations.matrices import MATRIX_NAMES
from harness.errors import BadInput
from harness.model.zoo import chain_model, load_vehicle
from harness.testing import assert_close

#: Numeric backend vs closed form evaluated in float64: both round each product once or twice,
#: so they agree to a few ulps of the largest entry.
BACKEND = Tolerance("BACKEND_RTOL", 1e-12, "each entry rounded once or twice either way")
#: Closed-form quarter-car frequencies vs a generalised eigenvalue solver: round-off only.
FREQUENCY = Tolerance("FREQUENCY_RTOL", 1e-10, "a closed-form quartic root against LAPACK's "
                      "generalised eigenvalues: round-off of both")


@pytest.mark.crosscheck
def test_three_methods_identical(any_model):
    closed = {method: derive(any_model, method) for method in Method}
    reference = closed[Method.DEFORMATION]
    for method in (Method.NEWTON, Method.LAGRANGE):
        for name in (*MATRIX_NAMES, "F"):
            difference = (closed[method].matrix(name) - reference.matrix(name))
            assert difference.applyfunc(sympy.expand).is_zero_matrix, (method, name)


@pytest.mark.crosscheck
def test_symbolic_half_car_is_the_closed_form(half_car):
    s = half_car.symbols
    closed = assemble_symbolic(half_car)
    assert closed.S[2, 3] == s["c4"] * s["b2"] - s["c3"] * s["b1"]
    assert closed.K[3, 3] == s["k3"] * s["b1"] ** 2 + s["k4"] * s["b2"] ** 2
    assert closed.H == sympy.Matrix([[s["c1"], 0], [0, s["c2"]], [0, 0], [0, 0]])


def test_physical_symmetry(any_model):
    mat = assemble(any_model)
    for name in "MKS":
        np.testing.assert_array_equal(mat.matrix(name), mat.matrix(name).T, err_msg=name)
    assert np.all(np.linalg.eigvalsh(mat.M) > 0)
    assert np.all(np.linalg.eigvalsh(mat.S) > 0)


positive = st.floats(min_value=0.2, max_value=5.0)


@pytest.mark.crosscheck
@settings(max_examples=25, deadline=None)
@given(st.sampled_from(["half_car", "three_axle", "quarter_car"]),
       st.lists(positive, min_size=20, max_size=20))
def test_numeric_backend_equals_symbolic(name, factors):
    base = load_vehicle(name)
    scaled = {k: v * f for (k, v), f in zip(base.values.items(), factors, strict=False)
              if v != 0.0}
    model = base.with_values(scaled)
    numeric = assemble(model)
    closed = assemble_symbolic(model)
    subs = {model.symbols[k]: v for k, v in model.values.items()}
    for name_ in MATRIX_NAMES:
        exact = np.array(closed.matrix(name_).xreplace(subs), dtype=float)
        assert_close(f"{name_} numeric against closed form", numeric.matrix(name_), exact,
                     BACKEND)


def test_quarter_car_frequencies_match_closed_form():
    model = load_vehicle("quarter_car")
    v = model.values
    mw, mb, ct, cs = v["mw"], v["mb"], v["ct"], v["cs"]
    # m_w m_b w^4 - (m_w c_s + m_b (c_s + c_t)) w^2 + c_s c_t = 0
    b = mw * cs + mb * (cs + ct)
    disc = np.sqrt(b**2 - 4 * mw * mb * cs * ct)
    omega2 = np.array([(b - disc), (b + disc)]) / (2 * mw * mb)
    expected = np.sqrt(omega2) / (2 * np.pi)
    assert_close("quarter-car frequencies", undamped_frequencies_hz(assemble(model)), expected,
                 FREQUENCY)


def test_single_mass_frequency():
    model = chain_model(1, damping=False)
    f = undamped_frequencies_hz(assemble(model))
    expected = np.sqrt(model.values["c1"] / model.values["m1"]) / (2 * np.pi)
    assert_close("single-mass frequency", f, [expected], FREQUENCY)


def test_compare_methods_reports_every_method():
    costs = compare_methods([chain_model(2), chain_model(4)], repeat=1)
    assert {c.method for c in costs} == set(Method)
    assert all(c.seconds > 0 and c.operations > 0 for c in costs)


def test_loads_enter_f():
    closed = derive(load_vehicle("quarter_car"), Method.DEFORMATION)
    assert closed.F == sympy.Matrix([[0], [1]])


@pytest.mark.crosscheck
@pytest.mark.parametrize("method", list(Method))
def test_methods_on_chain_with_no_damping(method):
    closed = derive(chain_model(2, damping=False), method)
    assert closed.K.is_zero_matrix and closed.G.is_zero_matrix


def test_a_unit_state_visits_only_the_attached_elements():
    from harness.equations.deformation import UnitState, _Kinematics

    model = chain_model(10)
    kin = _Kinematics(model, model.values)
    assert kin.elements_moved_by(UnitState(q={5: -1})) == [5, 6]  # e6 below, e7 above mass6
    assert kin.elements_moved_by(UnitState(u={0: 1})) == [0]
    assert kin.elements_moved_by(UnitState(qdd={5: -1})) == []


def test_near_singular_stiffness_is_refused_though_cholesky_succeeds():
    # c2 = 1e-13 c1: S is positive definite, its eigenvalue ratio about c2 / c1 < 1e-12
    model = chain_model(2, damping=False)
    c1 = model.values["c1"]
    with pytest.raises(BadInput, match="singular"):
        assemble(model.with_values({"c2": 1e-13 * c1}))
    assert assemble(model.with_values({"c2": 1e-10 * c1})).S[1, 1] > 0


def test_the_scaling_baseline_gives_the_same_matrices():
    from harness.equations import scaling

    cost = scaling.chain_cost(8, repeat=1)
    assert cost.n == 8 and cost.seconds > 0 and cost.baseline_seconds > 0
    assert_close("exponent of n^2", scaling.growth_exponent([1, 2, 4], [1.0, 4.0, 16.0]), 2.0,
                 Tolerance("FIT_RTOL", 1e-12, "a least-squares line through exact points"))


def test_the_scaling_check_fails_on_a_wrong_baseline(monkeypatch):
    from harness.equations import scaling

    right = scaling.incidence_matrices
    monkeypatch.setattr(scaling, "incidence_matrices",
                        lambda arrays: {**right(arrays), "S": 2 * right(arrays)["S"]})
    with pytest.raises(AssertionError, match="S of the baseline differs"):
        scaling.chain_cost(8, repeat=1)
