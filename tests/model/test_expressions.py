"""Model files are data: expressions parsed by a whitelist, never executed; bad values refused."""

import math

import pytest
import sympy

from harness.check.compare import Tolerance
from harness.cli import main
from harness.errors import BadInput
from harness.model.expressions import parse_expression
from harness.model.toml import load_model
from harness.model.zoo import load_vehicle
from harness.testing import assert_close

QUARTER_CAR = load_vehicle("quarter_car").origin
#: Float evaluation of a whitelisted expression against the same formula in Python: the same
#: IEEE operations in the same order, so they agree to the last bit.
FLOAT_PATH = Tolerance("FLOAT_PATH_RTOL", 0.0, "the same float operations in the same order")

EVIL = "cs + 0*(__import__('pathlib').Path('x').touch() or 0)"


def _variant(tmp_path, old: str, new: str, name: str = "variant.toml"):
    text = open(QUARTER_CAR, encoding="utf-8").read()
    assert old in text, old
    path = tmp_path / name
    path.write_text(text.replace(old, new, 1), encoding="utf-8")
    return path


def test_code_in_an_expression_is_refused_and_never_run(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    path = _variant(tmp_path, 'stiffness = "cs"', f'stiffness = "{EVIL}"')
    with pytest.raises(BadInput) as info:
        load_model(path)
    text = str(info.value)
    assert str(path) in text and "elements.suspension.stiffness" in text and "column 9" in text
    assert not (tmp_path / "x").exists()


def test_negative_control_the_same_text_runs_code_through_sympify(tmp_path, monkeypatch):
    # what the whitelist protects against: sympify evaluates the text as Python
    monkeypatch.chdir(tmp_path)
    sympy.sympify(EVIL, locals={"cs": sympy.Symbol("cs")})
    assert (tmp_path / "x").exists()


BAD_EXPRESSIONS = [
    ("oo", "unknown parameter 'oo'"),
    ("nan", "unknown parameter 'nan'"),
    ("zoo", "unknown parameter 'zoo'"),
    ("cs*I", "unknown parameter 'I'"),
    ("cs*1j", "constant 1j"),
    ("\uff43s", "character"),                 # fullwidth c: Python would fold it into 'cs'
    ("cs*(2", "cannot parse"),
    ("cs.real", "Attribute"),
    ("cs[0]", "Subscript"),
    ("cs if cs else 0", "IfExp"),
    ("'cs'", "constant 'cs'"),
    ("cs < 1", "Compare"),
    ("exp(cs)", "calling 'exp'"),
    ("sqrt(cs, 2)", "other than one argument"),
    ("cs**cs", "exponent"),
    ("2**10**10*cs", "exponent"),
    ("lambda: cs", "Lambda"),
    ("1e999*cs", "non-finite"),
]


@pytest.mark.parametrize(("text", "message"), BAD_EXPRESSIONS)
def test_every_token_outside_the_whitelist_is_one_line_naming_file_key_column(
        tmp_path, text, message):
    path = _variant(tmp_path, 'stiffness = "cs"', f'stiffness = "{text}"')
    with pytest.raises(BadInput) as info:
        load_model(path)
    line = str(info.value)
    assert message in line and "\n" not in line
    assert str(path) in line and "elements.suspension.stiffness" in line and "column" in line


@pytest.mark.parametrize(("text", "value"), [
    ("sqrt(cs*cs)", 22000.0), ("abs(-cs)", 22000.0), ("-(-cs)", 22000.0),
    ("cs/2*2", 22000.0), ("cs*cos(0)**2 + 0*sin(1)", 22000.0), ("cs*0 + 2.2e4", 22000.0),
])
def test_whitelisted_expressions_have_their_value(tmp_path, text, value):
    model = load_model(_variant(tmp_path, 'stiffness = "cs"', f'stiffness = "{text}"'))
    got = model.evaluate(model.elements[1].stiffness, model.values)
    assert_close(f"value of {text}", got, value, FLOAT_PATH)


def test_sympy_and_float_paths_agree():
    expr = parse_expression("sqrt(b1**2 + 2*b2) - abs(b1)/3", ("b1", "b2"), "<test>", "x")
    values = {"b1": -0.3, "b2": 1.7}
    symbols = {"b1": sympy.Symbol("b1", real=True), "b2": sympy.Symbol("b2", real=True)}
    want = math.sqrt(0.09 + 3.4) - 0.3 / 3
    assert_close("float path", expr.value(values), want, FLOAT_PATH)
    exact = float(expr.sympy(symbols).xreplace({symbols[k]: v for k, v in values.items()}))
    assert_close("sympy path", exact, want, Tolerance("SYMPY_FLOAT_RTOL", 1e-15,
                                                      "sympy Floats of 15 digits, one rounding"))


@pytest.mark.parametrize(("old", "new", "message"), [
    ('value = 22000.0', 'value = inf', "must be finite"),
    ('value = 22000.0', 'value = nan', "must be finite"),
    ('mass = "mb"', 'mass = inf', "must be finite"),
    ('[parameters.cs]', '[parameters."\uff43s"]', "ASCII identifier"),
    ('[parameters.cs]', '[parameters.sqrt]', "ASCII identifier"),
])
def test_values_must_be_finite_reals(tmp_path, old, new, message):
    with pytest.raises(BadInput) as info:
        load_model(_variant(tmp_path, old, new))
    assert message in str(info.value) and "\n" not in str(info.value)


def test_a_finite_value_whose_expression_overflows_is_refused(tmp_path):
    path = _variant(tmp_path, 'mass = "mb"', 'mass = "2*mb"')
    path.write_text(path.read_text(encoding="utf-8").replace("value = 325.0", "value = 1e308"),
                    encoding="utf-8")
    with pytest.raises(BadInput, match=r"bodies\.body\.mass: '2\*mb' is not finite"):
        load_model(path)


def test_binary_file_is_one_line(tmp_path):
    path = tmp_path / "binary.toml"
    path.write_bytes(bytes(range(256)))
    with pytest.raises(BadInput, match="not a UTF-8 text file"):
        load_model(path)


@pytest.mark.parametrize("argv", [
    ["matrices", "--set", "m1=1e-300"],
    ["modes", "--set", "m1=1e-300"],
    ["modes", "--source", "newton", "--set", "m1=1e-300"],
])
def test_tiny_mass_is_refused_in_one_line(capsys, argv):
    assert main(argv) == 2
    err = capsys.readouterr().err
    assert err.startswith("crosscheck: error:") and err.count("\n") == 1
    assert "inertia matrix M is singular" in err and "q1" in err


@pytest.mark.parametrize("kind", ["evil", "oo", "nan", "zoo", "complex", "fullwidth", "binary",
                                  "unparseable"])
def test_cli_exits_2_with_one_line_for_bad_model_files(tmp_path, capsys, monkeypatch, kind):
    monkeypatch.chdir(tmp_path)
    texts = {"evil": EVIL, "oo": "oo", "nan": "nan", "zoo": "zoo", "complex": "cs*I",
             "fullwidth": "\uff43s", "unparseable": "cs*(2"}
    if kind == "binary":
        path = tmp_path / "binary.toml"
        path.write_bytes(b"\x00\xff\xfe" * 50)
    else:
        path = _variant(tmp_path, 'stiffness = "cs"', f'stiffness = "{texts[kind]}"')
    for command in ("matrices", "modes"):
        assert main([command, "--model", str(path)]) == 2
        err = capsys.readouterr().err
        assert err.startswith("crosscheck: error:") and err.count("\n") == 1, err
    assert not (tmp_path / "x").exists()
