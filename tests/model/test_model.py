"""Model description: the zoo loads, and bad input gets one clear line naming the culprit."""

import math

import pytest

from harness.check.tolerances import Tolerance
from harness.equations.deformation import assemble
from harness.errors import BadInput
from harness.model.toml import load_model, parse_overrides
from harness.model.zoo import load_vehicle, vehicle_names
from harness.testing import assert_close

HALF_CAR = (load_vehicle().origin)


def _variant(tmp_path, old: str, new: str):
    text = open(HALF_CAR, encoding="utf-8").read()
    assert old in text, old
    path = tmp_path / "variant.toml"
    path.write_text(text.replace(old, new, 1), encoding="utf-8")
    return path


def test_zoo_loads_with_units():
    assert set(vehicle_names()) >= {"half_car", "quarter_car", "three_axle"}
    for name in vehicle_names():
        model = load_vehicle(name)
        assert all(p.unit and p.description for p in model.parameters.values())


def test_half_car_uses_the_papers_symbols(half_car):
    assert set(half_car.parameters) == set("m1 m2 m3 J c1 c2 c3 c4 k1 k2 k3 k4 b1 b2".split())
    assert half_car.coordinate_names == ("q1", "q2", "q3", "q4")
    assert half_car.input_names == ("u1", "u2")


def test_set_overrides_a_value(half_car):
    model = load_vehicle("half_car", parse_overrides(["m3=700", "b1=1.1"]))
    assert model.values["m3"] == 700.0 and model.values["b1"] == 1.1
    assert half_car.values["m3"] == 650.0


BAD_FILES = [
    ('[model]\nname = "half_car"', '[model]\nname = "half_car"\ncolour = "red"',
     "unknown key 'colour'"),
    ('value = 40.0\nunit = "kg"', 'unit = "kg"', "missing key 'value'"),
    ('value = 40.0', 'value = "forty"', "expected a number"),
    ('value = 40.0', 'value = nan', "must be finite"),
    ('value = 40.0', 'value = inf', "must be finite"),
    ('value = 40.0', 'value = -40.0', "mass must be positive"),
    ('value = 1100.0', 'value = 0.0', "inertia must be positive"),
    ('value = 22000.0', 'value = -22000.0', "must not be negative"),
    ('value = 1800.0', 'value = -1.0', "must not be negative"),
    ('b = "hub_front"', 'b = "hub_middle"', "no point named 'hub_middle'"),
    ('[model]', '[model', "malformed TOML"),
    ('unit = "N/m"', 'unit = "kN/m"', "stiffness is in 'N/m'"),
    ('motion = "pitch"', 'motion = "roll"', "is not one of"),
]


@pytest.mark.parametrize(("old", "new", "message"), BAD_FILES)
def test_bad_file_is_one_clear_line(tmp_path, old, new, message):
    path = _variant(tmp_path, old, new)
    with pytest.raises(BadInput) as info:
        load_model(path)
    text = str(info.value)
    assert message in text and "\n" not in text and str(path) in text


def test_singular_stiffness_names_the_free_coordinate(tmp_path):
    # no front tyre spring and no front suspension spring: the front axle floats
    model = load_vehicle("half_car", {"c1": 0.0, "c3": 0.0})
    with pytest.raises(BadInput, match=r"singular.*q1 can move"):
        assemble(model)


@pytest.mark.parametrize("item", ["m1", "m1=", "m1=abc", "m1=nan", "m1=inf"])
def test_bad_overrides(item):
    with pytest.raises(BadInput):
        load_vehicle("half_car", parse_overrides([item]))


def test_unknown_override_and_vehicle():
    with pytest.raises(BadInput, match="unknown parameter"):
        load_vehicle("half_car", {"m9": 1.0})
    with pytest.raises(BadInput, match="no such vehicle"):
        load_vehicle("unicycle")
    assert math.isfinite(load_vehicle().values["J"])


# -- with_values: the parsed description reused, every value rule checked again -------------
#: One description with one set of values, assembled twice: the same float operations.
SAME_MATRICES = Tolerance("SAME_DESCRIPTION_SAME_MATRICES", 0.0,
                          "the same expressions evaluated at the same values in the same order")


def test_with_values_is_the_file_with_that_value(tmp_path, half_car):
    """The same matrices as the description written with the value in its file."""
    path = _variant(tmp_path, "value = 650.0", "value = 700.0")  # m3
    from_file, revalued = assemble(load_model(path)), assemble(half_car.with_values({"m3": 700}))
    for name in "MKSGH":
        assert_close(name, getattr(revalued, name), getattr(from_file, name), SAME_MATRICES)
    assert half_car.values["m3"] == 650.0  # the original keeps its value
    # negative control: another value gives other matrices
    with pytest.raises(AssertionError, match="SAME_DESCRIPTION_SAME_MATRICES"):
        assert_close("M", assemble(half_car.with_values({"m3": 701})).M, from_file.M,
                     SAME_MATRICES)


@pytest.mark.parametrize(("item", "message"), [
    ({"m1": -1.0}, "parameters.m1.value: the mass must be positive"),
    ({"c1": -1.0}, "parameters.c1.value: a stiffness must not be negative"),
    ({"J": math.nan}, "parameters.J.value: must be finite"),
    ({"J": 900.0}, "bodies.body.inertia: the inertia must be positive"),
])
def test_with_values_checks_values_again(tmp_path, item, message):
    model = load_model(_variant(tmp_path, 'inertia = "J"', 'inertia = "J - 1000"'))
    model.with_values({"J": 1100.0})  # negative control: a valid value passes
    with pytest.raises(BadInput, match=message) as info:
        model.with_values(item)
    assert "with --set" in str(info.value)


def test_with_values_checks_expressions_again(tmp_path):
    """An expression without a real value at the new values is refused, naming the --set."""
    model = load_model(_variant(tmp_path, 'inertia = "J"', 'inertia = "sqrt(J - 1000)"'))
    assert model.with_values({"J": 1001.0}).evaluate("sqrt(J - 1000)", {"J": 1001.0}) == 1.0
    with pytest.raises(BadInput, match=r"with --set: bodies\.body\.inertia: .*no finite real"):
        model.with_values({"J": 999.0})
