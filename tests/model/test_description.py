"""Correct descriptions only: symbols that never collide, true assumptions, physical elements,
no ignored offsets, and loads with a magnitude and a time history that excite the response."""

import json

import numpy as np
import pytest
import sympy

from harness.analysis.linear import exact_response
from harness.check.compare import EXACT_TOLERANCE, Tolerance
from harness.cli import main
from harness.equations.classical import Method, derive
from harness.equations.deformation import assemble
from harness.equations.matrices import MATRIX_NAMES
from harness.errors import BadInput
from harness.inputs.excitation import Excitation
from harness.inputs.profiles import HalfSine
from harness.inputs.road import excitation, load_histories
from harness.model.toml import load_model
from harness.model.zoo import load_vehicle
from harness.testing import assert_close

#: A step load on the damped quarter car after 10 s: the slowest mode (about 1.1 Hz, damping
#: ratio about 0.25) has decayed by exp(-0.25 * 2 pi * 1.1 * 10) ~ 3e-8 of the static value.
STEP_SETTLED = Tolerance("STEP_SETTLED_RTOL", 1e-6,
                         "slowest mode decayed to ~3e-8 after 10 s; 1e-6 leaves a margin")


def _variant(tmp_path, vehicle: str, *changes: tuple[str, str]):
    text = open(load_vehicle(vehicle).origin, encoding="utf-8").read()
    for old, new in changes:
        if old is None:  # append
            text += new
            continue
        assert old in text, old
        text = text.replace(old, new)
    path = tmp_path / f"{vehicle}_variant.toml"
    path.write_text(text, encoding="utf-8")
    return load_model(path)


def _numeric(model, method: Method) -> dict[str, np.ndarray]:
    closed = derive(model, method)
    subs = {model.symbols[k]: v for k, v in model.values.items()}
    return {name: np.array(closed.matrix(name).xreplace(subs), dtype=float)
            for name in (*MATRIX_NAMES, "F")}


@pytest.mark.crosscheck
@pytest.mark.parametrize(("vehicle", "renames"), [
    ("quarter_car", [("q1", "u1"), ("q2", "body_force")]),          # an input's, a load's name
    ("half_car", [("q1", "c1"), ("q2", "u1"), ("q3", "b1"), ("q4", "k3")]),  # parameters' too
])
def test_names_of_different_kinds_never_collide(tmp_path, vehicle, renames):
    reference = assemble(load_vehicle(vehicle))
    model = _variant(tmp_path, vehicle, *((f'name = "{old}"', f'name = "{new}"')
                                          for old, new in renames))
    assert model.coordinate_names == tuple(new for _, new in renames)
    for method in Method:
        got = _numeric(model, method)
        for name in (*MATRIX_NAMES, "F"):
            assert_close(f"{name} by {method.value}", got[name], reference.matrix(name),
                         EXACT_TOLERANCE)


def test_symbols_declare_only_what_is_true(half_car):
    s = half_car.symbols
    assert s["m1"].is_positive and s["J"].is_positive
    assert s["c1"].is_nonnegative and s["k1"].is_nonnegative
    assert s["b1"].is_real and s["b1"].is_positive is None


@pytest.mark.crosscheck
def test_a_negative_length_keeps_its_sign_through_abs(tmp_path, half_car):
    # body_front at x = -abs(b1) with b1 = -1.2 is at -1.2 m: the same car as the shipped one
    model = _variant(tmp_path, "half_car", ('x = "-b1"', 'x = "b1"'),
                     ("value = 1.2\n", "value = -1.2\n"),
                     ('name = "body_front"\nbody = "body"\nx = "b1"',
                      'name = "body_front"\nbody = "body"\nx = "-abs(b1)"'))
    assert model.evaluate(model.point("body_front").x, model.values) == -1.2
    reference = assemble(half_car)
    for method in Method:
        got = _numeric(model, method)
        for name in MATRIX_NAMES:
            assert_close(f"{name} by {method.value}", got[name], reference.matrix(name),
                         EXACT_TOLERANCE)
    # negative control: a positive symbol folds -Abs(b1) into -b1, the sign flip this prevents
    b1 = sympy.Symbol("b1", positive=True)
    assert float((-sympy.Abs(b1)).xreplace({b1: -1.2})) == 1.2


@pytest.mark.parametrize(("changes", "message"), [
    ([(None, '\n[[elements]]\nname = "strut"\na = "body_front"\nb = "body_rear"\n'
                'stiffness = "c3"\n')], "both ends on body body"),
    ([('[[points]]\nname = "hub_front"', '[[points]]\nname = "hub_front_2"\nbody = '
       '"front_axle"\n[[points]]\nname = "hub_front"'),
      (None, '\n[[elements]]\nname = "inner"\na = "hub_front"\nb = "hub_front_2"\n'
               'stiffness = "c1"\n')], "both ends on body front_axle"),
    ([('name = "hub_front"\nbody = "front_axle"',
       'name = "hub_front"\nbody = "front_axle"\nx = "-b1"')], "a point on point mass"),
    ([('name = "road_front"\ninput = "u1"', 'name = "road_front"\ninput = "u1"\nx = "0.1"')],
     "a point on input u1"),
    ([('name = "front_axle"\nkind = "point_mass"', 'name = "front_axle"\nkind = "point_mass"\n'
                                                 'cg = "b1"')], "no centre-of-mass offset"),
])
def test_unphysical_descriptions_are_refused_in_one_line(tmp_path, changes, message):
    with pytest.raises(BadInput) as info:
        _variant(tmp_path, "half_car", *changes)
    assert message in str(info.value) and "\n" not in str(info.value)


def _loaded_quarter_car(tmp_path, time: str | None):
    changes = [('[parameters.x0]', '[parameters.F0]\nvalue = 500.0\nunit = "N"\n'
                                   'description = "seat force"\n[parameters.x0]'),
               ('point = "seat"', 'point = "seat"\nmagnitude = "F0"'
                + (f'\ntime = "{time}"' if time else ""))]
    return _variant(tmp_path, "quarter_car", *changes)


def test_a_load_on_a_road_input_is_refused(tmp_path):
    with pytest.raises(BadInput, match="on a road input"):
        _variant(tmp_path, "quarter_car", ('point = "seat"', 'point = "road"'))


def test_load_magnitude_is_the_column_of_f_in_every_method(tmp_path):
    model = _loaded_quarter_car(tmp_path, "1")
    want = np.array([[0.0], [500.0]])
    assert_close("F by deformation", assemble(model).F, want, EXACT_TOLERANCE)
    for method in Method:
        assert_close(f"F by {method.value}", _numeric(model, method)["F"], want, EXACT_TOLERANCE)


def test_a_step_load_settles_at_the_static_deflection(tmp_path):
    model = _loaded_quarter_car(tmp_path, "1")
    mat = assemble(model)
    road = excitation(HalfSine(0.0, 1.0, 1000.0), model, 10.0)  # flat for the whole run
    response = exact_response(mat, road, t_end=10.0, dt=1e-3)
    static = np.linalg.solve(mat.S, mat.F[:, 0])
    assert_close("q after 10 s of a 500 N step", response.q[-1], static, STEP_SETTLED)
    # negative control: without a time history the same load excites nothing
    unloaded = _loaded_quarter_car(tmp_path, None)
    idle = exact_response(assemble(unloaded), excitation(HalfSine(0.0, 1.0, 1000.0), unloaded,
                                                         10.0), t_end=1.0, dt=1e-3)
    assert not idle.q.any()


def test_a_harmonic_load_gives_the_frequency_response_amplitude(tmp_path):
    model = _loaded_quarter_car(tmp_path, "sin(2*pi*1.5*t)")
    mat = assemble(model)
    road = excitation(HalfSine(0.0, 1.0, 1000.0), model, 10.0)
    response = exact_response(mat, road, t_end=20.0, dt=1e-3)
    omega = 2 * np.pi * 1.5
    amplitude = np.abs(np.linalg.solve(-omega**2 * mat.M + 1j * omega * mat.K + mat.S, mat.F))
    settled = response.t > 15.0
    assert_close("steady amplitude of q", np.abs(response.q[settled]).max(axis=0),
                 amplitude[:, 0], Tolerance("HARMONIC_PEAK_RTOL", 1e-4,
                                            "peak of a 1 ms sampled sine: 1 - cos(pi * 1.5e-3)"
                                            " ~ 1e-5; transient decayed to ~1e-11"))


def test_load_histories_are_sampled_and_checked(tmp_path):
    model = _loaded_quarter_car(tmp_path, "1/t")
    with pytest.raises(BadInput, match=r"loads\.body_force\.time: '1/t' is not finite at t = 0"):
        load_histories(model)(np.array([0.0, 1.0]))
    assert Excitation.zero(("u1",)).loads == ()


@pytest.mark.parametrize("argv", [
    ["--format", "text"], ["--format", "json"], ["--format", "latex"],
    ["--symbolic"], ["--symbolic", "--format", "json"], ["--source", "newton"],
    ["--source", "lagrange", "--format", "json"],
])
def test_matrices_prints_f_with_the_load_names(tmp_path, capsys, argv):
    model = _loaded_quarter_car(tmp_path, "1")
    assert main(["matrices", "--model", model.origin, *argv]) == 0
    out = capsys.readouterr().out
    assert "body_force" in out and "F" in out
    closed = "--symbolic" in argv or "latex" in argv
    if "json" in argv:
        data = json.loads(out)
        assert data["loads"] == ["body_force"]
        column = [v[0] for v in data["matrices"]["F"]]
        assert column == (["0", "F0"] if closed else [0.0, 500.0])
    else:
        assert ("F_{0}" if "latex" in argv else "F0" if closed else "500.") in out
