"""Model files: a TOML parameter file read into a validated ``Model``.

A model is a TOML file (see ``harness/model/vehicles/*.toml``): a ``[model]`` table, a
``[parameters.NAME]`` table per parameter with ``value``, ``unit`` and ``description``, and
arrays of tables ``[[bodies]]``, ``[[coordinates]]``, ``[[inputs]]``, ``[[points]]``,
``[[elements]]`` and optionally ``[[loads]]``. Masses, inertias, stiffnesses, dampings and
positions are expressions over parameter names (``"m1"``, ``"-b1"``, ``"b2 + b3"``), read by the
whitelist of ``harness.model.expressions`` (never executed). A load has a ``point`` on a body,
optionally a ``magnitude`` [N] (an expression over parameters of unit N; default 1 N) and a
``time`` history ``w(t)`` [-] (an expression in ``t`` [s], e.g. ``"sin(2*pi*1.5*t)"``; without
one the load has its column of F but excites nothing). An element may give ``free_length``
[m], a number > 0, on every spring or on none (see ``Element``).
"""

from __future__ import annotations

import tomllib
from collections.abc import Mapping
from pathlib import Path

from harness.errors import BadInput, finite_number, parse_enum, positive_number
from harness.model.description import (
    Body,
    Coordinate,
    Element,
    Input,
    Load,
    Model,
    Parameter,
    Point,
)
from harness.model.kinds import BodyKind, Motion

__all__ = ["load_model", "model_from_dict", "parse_overrides"]


_TOP_KEYS = {"model", "parameters", "bodies", "coordinates", "inputs", "points", "elements",
             "loads"}
_TABLE_KEYS = {
    "model": ({"name"}, {"description"}),
    "parameters": ({"value", "unit", "description"}, set()),
    "bodies": ({"name", "kind", "mass", "x"}, {"inertia", "cg", "cg_z"}),
    "coordinates": ({"name", "body", "motion"}, {"description"}),
    "inputs": ({"name", "x"}, {"description"}),
    "points": ({"name"}, {"body", "input", "x", "z"}),
    "elements": ({"name", "a", "b"}, {"stiffness", "damping", "free_length"}),
    "loads": ({"name", "point"}, {"magnitude", "time"}),
}


def _check_keys(origin: str, where: str, table: object, kind: str) -> dict:
    if not isinstance(table, dict):
        raise BadInput(f"{origin}: {where}: expected a table, got {type(table).__name__}")
    required, optional = _TABLE_KEYS[kind]
    for key in table:
        if key not in required | optional:
            raise BadInput(f"{origin}: {where}: unknown key {key!r}")
    for key in sorted(required):
        if key not in table:
            raise BadInput(f"{origin}: {where}: missing key {key!r}")
    return table


def _string(origin: str, where: str, value, *, expression: bool = False):
    if value is None:
        return None
    if expression and isinstance(value, int | float) and not isinstance(value, bool):
        return repr(finite_number(f"{origin}: {where}", value, "SI"))
    if not isinstance(value, str):
        raise BadInput(f"{origin}: {where}: expected a string, got {value!r}")
    return value


def _free_length(origin: str, row: dict) -> float | None:
    """An element's ``free_length`` [m]: a number, finite and > 0 (data, never an
    expression), or None when not given."""
    if "free_length" not in row:
        return None
    return positive_number(f"{origin}: elements.{row.get('name')}.free_length",
                           row["free_length"], "m")


def model_from_dict(data: Mapping, origin: str) -> Model:
    """Build and validate a ``Model`` from the parsed contents of a parameter file."""
    for key in data:
        if key not in _TOP_KEYS:
            raise BadInput(f"{origin}: unknown key {key!r}")
    for key in ("model", "parameters", "bodies", "coordinates", "elements"):
        if key not in data:
            raise BadInput(f"{origin}: missing key {key!r}")
    head = _check_keys(origin, "model", data["model"], "model")
    params = {}
    if not isinstance(data["parameters"], dict):
        raise BadInput(f"{origin}: parameters: expected a table")
    for name, table in data["parameters"].items():
        where = f"parameters.{name}"
        _check_keys(origin, where, table, "parameters")
        value = finite_number(f"{origin}: {where}.value", table["value"], str(table["unit"]))
        params[name] = Parameter(name, value,
                                 _string(origin, f"{where}.unit", table["unit"]),
                                 _string(origin, f"{where}.description", table["description"]))

    def rows(kind: str) -> list[dict]:
        items = data.get(kind, [])
        if not isinstance(items, list):
            raise BadInput(f"{origin}: {kind}: expected an array of tables ([[{kind}]])")
        out = []
        for k, row in enumerate(items):
            label = row.get("name", k) if isinstance(row, dict) else k
            out.append(_check_keys(origin, f"{kind}.{label}", row, kind))
        return out

    def s(row, kind, key, expression=False):
        return _string(origin, f"{kind}.{row.get('name')}.{key}", row.get(key),
                       expression=expression)

    bodies = tuple(
        Body(s(r, "bodies", "name"),
             parse_enum(BodyKind, r["kind"], f"{origin}: bodies.{r['name']}.kind"),
             s(r, "bodies", "mass", True), s(r, "bodies", "inertia", True),
             s(r, "bodies", "x", True), s(r, "bodies", "cg", True) or "0",
             s(r, "bodies", "cg_z", True) or "0")
        for r in rows("bodies"))
    coordinates = tuple(
        Coordinate(s(r, "coordinates", "name"), s(r, "coordinates", "body"),
                   parse_enum(Motion, r["motion"],
                              f"{origin}: coordinates.{r['name']}.motion"),
                   s(r, "coordinates", "description") or "")
        for r in rows("coordinates"))
    inputs = tuple(Input(s(r, "inputs", "name"), s(r, "inputs", "x", True),
                         s(r, "inputs", "description") or "") for r in rows("inputs"))
    points = tuple(Point(s(r, "points", "name"), s(r, "points", "body"),
                         s(r, "points", "input"), s(r, "points", "x", True) or "0",
                         s(r, "points", "z", True) or "0")
                   for r in rows("points"))
    elements = tuple(Element(s(r, "elements", "name"), s(r, "elements", "a"),
                             s(r, "elements", "b"), s(r, "elements", "stiffness", True),
                             s(r, "elements", "damping", True),
                             _free_length(origin, r)) for r in rows("elements"))
    loads = tuple(Load(s(r, "loads", "name"), s(r, "loads", "point"),
                       s(r, "loads", "magnitude", True) or "1", s(r, "loads", "time", True))
                  for r in rows("loads"))
    return Model(name=_string(origin, "model.name", head["name"]),
                 description=_string(origin, "model.description", head.get("description", "")),
                 parameters=params, bodies=bodies, coordinates=coordinates, inputs=inputs,
                 points=points, elements=elements, loads=loads, origin=origin)


def load_model(path: str | Path, overrides: Mapping[str, float] | None = None) -> Model:
    """Load a model from a TOML parameter file.

    Parameters
    ----------
    path : str or Path
        The TOML file.
    overrides : mapping of str to float, optional
        Parameter values replacing the file's (``--set NAME=VALUE``).

    Raises
    ------
    BadInput
        For a missing or malformed file, unknown or missing keys, wrong types, non-finite or
        unphysical values, dangling references.
    """
    path = Path(path)
    try:
        text = path.read_text(encoding="utf-8")
    except OSError as exc:
        raise BadInput(f"{path}: cannot read ({exc.strerror})") from None
    except UnicodeDecodeError as exc:
        raise BadInput(f"{path}: not a UTF-8 text file (byte {exc.start}: "
                       f"{exc.object[exc.start:exc.start + 1]!r})") from None
    try:
        data = tomllib.loads(text)
    except tomllib.TOMLDecodeError as exc:
        raise BadInput(f"{path}: malformed TOML ({exc})") from None
    model = model_from_dict(data, str(path))
    return model.with_values(overrides) if overrides else model


def parse_overrides(items: list[str] | None) -> dict[str, float]:
    """Parse ``NAME=VALUE`` strings from ``--set`` into a mapping, rejecting NaN and infinity."""
    out: dict[str, float] = {}
    for item in items or ():
        name, sep, text = item.partition("=")
        if not sep or not name:
            raise BadInput(f"--set {item}: expected NAME=VALUE")
        try:
            value = float(text)
        except ValueError:
            raise BadInput(f"--set {item}: {text!r} is not a number") from None
        out[name.strip()] = finite_number(f"--set {item}", value, "SI")
    return out
