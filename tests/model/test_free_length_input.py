"""Given free lengths in a model file: on every spring or none, never on a damper, each a
finite number > 0 [m]; bad input is one line naming the element."""

import pytest

from harness.errors import BadInput
from harness.model.toml import load_model
from harness.model.zoo import load_vehicle

HALF_CAR = load_vehicle().origin
#: The half car's elements, in its file's order.
ELEMENTS = ("tyre_front", "tyre_rear", "suspension_front", "suspension_rear")


def _with(tmp_path, lengths: dict[str, str], *, damper_only: str | None = None):
    """The half car's file with ``free_length = <text>`` added to the named elements (and
    the stiffness of ``damper_only`` removed, with its parameter)."""
    text = open(HALF_CAR, encoding="utf-8").read()
    for name, value in lengths.items():
        head = f'name = "{name}"\n'
        start = text.index(head)
        end = text.index("\n", text.index("damping = ", start)) + 1
        text = text[:end] + f"free_length = {value}\n" + text[end:]
    if damper_only is not None:
        start = text.index(f'name = "{damper_only}"\n')
        line = text.index("stiffness = ", start)
        parameter = text[line:text.index("\n", line)].split('"')[1]
        text = text[:line] + text[text.index("\n", line) + 1:]
        block = text.index(f"[parameters.{parameter}]\n")
        text = text[:block] + text[text.index("[", block + 1):]
    path = tmp_path / "variant.toml"
    path.write_text(text, encoding="utf-8")
    return path


def test_free_lengths_on_every_spring_are_read(tmp_path):
    model = load_model(_with(tmp_path, dict(zip(ELEMENTS, ("0.31", "0.31", "0.72", "0.69"),
                                                strict=True))))
    assert model.free_lengths_given
    assert [e.free_length for e in model.elements] == [0.31, 0.31, 0.72, 0.69]
    assert not load_vehicle().free_lengths_given
    assert all(e.free_length is None for e in load_vehicle().elements)


BAD = [
    ({"tyre_front": "0.31"}, "but not on tyre_rear, suspension_front, suspension_rear"),
    ({**dict.fromkeys(ELEMENTS, "0.5"), "tyre_rear": "-0.3"}, "must be > 0 [m]"),
    ({**dict.fromkeys(ELEMENTS, "0.5"), "tyre_rear": "0.0"}, "must be > 0 [m]"),
    ({**dict.fromkeys(ELEMENTS, "0.5"), "tyre_rear": "nan"}, "must be finite [m]"),
    ({**dict.fromkeys(ELEMENTS, "0.5"), "tyre_rear": "inf"}, "must be finite [m]"),
    ({**dict.fromkeys(ELEMENTS, "0.5"), "tyre_rear": '"0.3"'}, "expected a number [m]"),
    ({**dict.fromkeys(ELEMENTS, "0.5"), "tyre_rear": '"c1 / c2"'}, "expected a number [m]"),
]


@pytest.mark.parametrize(("lengths", "message"), BAD)
def test_bad_free_lengths_are_one_line(tmp_path, lengths, message):
    path = _with(tmp_path, lengths)
    with pytest.raises(BadInput) as info:
        load_model(path)
    text = str(info.value)
    assert message in text and "\n" not in text and str(path) in text


def test_a_damper_has_no_free_length(tmp_path):
    path = _with(tmp_path, dict.fromkeys(ELEMENTS, "0.5"), damper_only="suspension_rear")
    with pytest.raises(BadInput) as info:
        load_model(path)
    text = str(info.value)
    assert "elements.suspension_rear.free_length: a damper without stiffness" in text
    assert "\n" not in text


def test_a_damper_needs_none_when_the_springs_have_theirs(tmp_path):
    lengths = dict.fromkeys(ELEMENTS[:3], "0.5")
    path = _with(tmp_path, lengths, damper_only="suspension_rear")
    model = load_model(path)
    assert model.free_lengths_given and model.elements[3].free_length is None
