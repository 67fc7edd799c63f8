"""The model description: a pitch-plane lumped model of rigid bodies and point masses.

A model knows its parameters, bodies, free coordinates ``q``, constraint (road) coordinates
``u``, attachment points, spring-damper elements and exciting loads. It knows nothing of the
methods that turn it into equations (``harness.equations.deformation``, ``harness.equations.classical``) nor of any engine.

Geometry and signs
------------------
All motion is vertical and small. ``x`` is the longitudinal position, positive towards the
*rear* of the vehicle, in metres. A point at offset ``x`` on a rigid body with heave ``z`` and
pitch ``theta`` moves vertically by ``z + x * theta``; this is the paper's ``y1 = q3 - b1 q4``
(front attachment, ``x = -b1``) and ``y2 = q3 + b2 q4`` (rear, ``x = +b2``). Heave is positive
upwards, pitch positive when the rear rises. An element between points ``a`` and ``b`` has the
deformation ``w_b - w_a`` (positive when it is stretched, ``b`` above ``a``).

Parameter files
---------------
A model is a TOML file (see ``harness/model/vehicles/*.toml``): a ``[model]`` table, a
``[parameters.NAME]`` table per parameter with ``value``, ``unit`` and ``description``, and
arrays of tables ``[[bodies]]``, ``[[coordinates]]``, ``[[inputs]]``, ``[[points]]``,
``[[elements]]`` and optionally ``[[loads]]``. Masses, inertias, stiffnesses, dampings and
positions are expressions over parameter names (``"m1"``, ``"-b1"``, ``"b2 + b3"``).
"""

from __future__ import annotations

import dataclasses
import enum
import math
import tomllib
from collections.abc import Mapping
from functools import cached_property
from importlib import resources
from pathlib import Path

import sympy

from harness.errors import BadInput

__all__ = [
    "Body",
    "BodyKind",
    "Coordinate",
    "Element",
    "Input",
    "Load",
    "Model",
    "Motion",
    "Parameter",
    "Point",
    "chain_model",
    "load_model",
    "load_vehicle",
    "parse_overrides",
    "vehicle_names",
]


class BodyKind(enum.Enum):
    """What a body is: a point mass (heave only) or a rigid body (heave and pitch)."""

    POINT_MASS = "point_mass"
    RIGID = "rigid"


class Motion(enum.Enum):
    """The motion a free coordinate measures."""

    HEAVE = "heave"
    PITCH = "pitch"


#: The unit of each role a parameter can play; a parameter file must state exactly these.
ROLE_UNITS = {
    "mass": "kg",
    "inertia": "kg m^2",
    "stiffness": "N/m",
    "damping": "N s/m",
    "length": "m",
}
MOTION_UNITS = {Motion.HEAVE: "m", Motion.PITCH: "rad"}


@dataclasses.dataclass(frozen=True)
class Parameter:
    """A named physical parameter.

    Parameters
    ----------
    name : str
        The symbol, e.g. ``"m1"`` (the paper's names for the 4-DOF vehicle).
    value : float
        Value in SI units [unit].
    unit : str
        The SI unit, one of ``ROLE_UNITS``' values.
    description : str
        What it is, and where the number comes from.
    """

    name: str
    value: float
    unit: str
    description: str


@dataclasses.dataclass(frozen=True)
class Body:
    """A body: a point mass or a rigid body in the pitch plane.

    Parameters
    ----------
    name : str
    kind : BodyKind
    mass : str
        Expression for the mass [kg].
    inertia : str or None
        Expression for the pitch inertia about the centre of mass [kg m^2]; rigid bodies only.
    x : str
        Longitudinal position of the body's reference point [m], positive rearwards.
    cg : str
        Offset of the centre of mass from the reference point [m] (rigid bodies; usually "0").
    """

    name: str
    kind: BodyKind
    mass: str
    inertia: str | None
    x: str
    cg: str = "0"


@dataclasses.dataclass(frozen=True)
class Coordinate:
    """A free coordinate: the heave or pitch of one body, measured from the rest state.

    ``unit`` is ``"m"`` for heave and ``"rad"`` for pitch.
    """

    name: str
    body: str
    motion: Motion
    description: str = ""

    @property
    def unit(self) -> str:
        return MOTION_UNITS[self.motion]


@dataclasses.dataclass(frozen=True)
class Input:
    """A constraint coordinate: the road displacement [m] under a tyre at position ``x`` [m]."""

    name: str
    x: str
    description: str = ""


@dataclasses.dataclass(frozen=True)
class Point:
    """An attachment point: on a body at offset ``x`` [m] from its reference, or on an input."""

    name: str
    body: str | None
    input: str | None
    x: str = "0"


@dataclasses.dataclass(frozen=True)
class Element:
    """A linear spring and/or damper acting vertically from point ``a`` to point ``b``.

    Parameters
    ----------
    stiffness : str or None
        Expression for the stiffness [N/m] (the paper's ``c``).
    damping : str or None
        Expression for the damping coefficient [N s/m] (the paper's ``k``).
    """

    name: str
    a: str
    b: str
    stiffness: str | None
    damping: str | None


@dataclasses.dataclass(frozen=True)
class Load:
    """An exciting vertical force [N] applied at a point; it enters ``f(t)``."""

    name: str
    point: str


@dataclasses.dataclass(frozen=True)
class Model:
    """A validated pitch-plane lumped model with its parameter set.

    Build one with ``load_vehicle``, ``load_model`` or ``chain_model``; ``with_values`` gives a
    copy with other parameter values (validated again).
    """

    name: str
    description: str
    parameters: Mapping[str, Parameter]
    bodies: tuple[Body, ...]
    coordinates: tuple[Coordinate, ...]
    inputs: tuple[Input, ...]
    points: tuple[Point, ...]
    elements: tuple[Element, ...]
    loads: tuple[Load, ...] = ()
    origin: str = "<memory>"

    def __post_init__(self) -> None:
        _validate(self)

    # -- look-ups -------------------------------------------------------------------------
    @property
    def values(self) -> dict[str, float]:
        """Parameter values by name [SI]."""
        return {name: p.value for name, p in self.parameters.items()}

    @property
    def coordinate_names(self) -> tuple[str, ...]:
        return tuple(c.name for c in self.coordinates)

    @property
    def input_names(self) -> tuple[str, ...]:
        return tuple(i.name for i in self.inputs)

    def body(self, name: str) -> Body:
        return self._bodies[name]

    def point(self, name: str) -> Point:
        return self._points[name]

    @cached_property
    def _bodies(self) -> dict[str, Body]:
        return {b.name: b for b in self.bodies}

    @cached_property
    def _points(self) -> dict[str, Point]:
        return {p.name: p for p in self.points}

    @cached_property
    def symbols(self) -> dict[str, sympy.Symbol]:
        """One positive real sympy symbol per parameter."""
        return {name: sympy.Symbol(name, positive=True) for name in self.parameters}

    def expression(self, text: str) -> sympy.Expr:
        """Parse an expression over parameter names into sympy (validated at load)."""
        return _parse(text, self.symbols, self.origin, "expression")

    def evaluate(self, text: str, values: Mapping[str, object]):
        """Evaluate an expression with ``values`` (floats give a float, symbols an expression)."""
        expr = self.expression(text)
        result = expr.xreplace({self.symbols[k]: v for k, v in values.items()})
        if all(isinstance(v, float | int) for v in values.values()):
            return float(result)
        return result

    def with_values(self, overrides: Mapping[str, float]) -> Model:
        """A copy with some parameter values replaced.

        Raises
        ------
        BadInput
            For an unknown parameter name or an invalid value.
        """
        params = dict(self.parameters)
        for name, value in overrides.items():
            if name not in params:
                known = " ".join(sorted(params))
                raise BadInput(f"--set {name}: unknown parameter of {self.name} (known: {known})")
            params[name] = dataclasses.replace(params[name], value=float(value))
        return dataclasses.replace(self, parameters=params, origin=f"{self.origin} with --set")

    def roles(self) -> dict[str, str]:
        """The role (mass, inertia, stiffness, damping, length) each parameter plays."""
        roles: dict[str, str] = {}

        def claim(text: str | None, role: str) -> None:
            if text is None:
                return
            for sym in self.expression(text).free_symbols:
                roles.setdefault(str(sym), role)

        for b in self.bodies:
            claim(b.mass, "mass")
            claim(b.inertia, "inertia")
            claim(b.x, "length")
            claim(b.cg, "length")
        for i in self.inputs:
            claim(i.x, "length")
        for p in self.points:
            claim(p.x, "length")
        for e in self.elements:
            claim(e.stiffness, "stiffness")
            claim(e.damping, "damping")
        return roles


# -- validation ---------------------------------------------------------------------------
def _parse(text: str, symbols: Mapping[str, sympy.Symbol], origin: str, where: str):
    if isinstance(text, int | float) and not isinstance(text, bool):
        text = repr(float(text))
    if not isinstance(text, str):
        raise BadInput(f"{origin}: {where}: expected an expression string, got {text!r}")
    try:
        expr = sympy.sympify(text, locals=dict(symbols), rational=False)
    except (sympy.SympifyError, SyntaxError, TypeError) as exc:
        raise BadInput(f"{origin}: {where}: cannot parse expression {text!r} ({exc})") from None
    unknown = {str(s) for s in expr.free_symbols} - set(symbols)
    if unknown:
        raise BadInput(f"{origin}: {where}: unknown parameter {sorted(unknown)[0]!r} in {text!r}")
    return expr


def _validate(model: Model) -> None:
    origin = model.origin
    for name, p in model.parameters.items():
        where = f"{origin}: parameters.{name}"
        if isinstance(p.value, bool) or not isinstance(p.value, int | float):
            raise BadInput(f"{where}.value: expected a number, got {p.value!r}")
        if not math.isfinite(p.value):
            raise BadInput(f"{where}.value: must be finite, got {p.value!r}")
    names = {}
    for kind, items in (("bodies", model.bodies), ("coordinates", model.coordinates),
                        ("inputs", model.inputs), ("points", model.points),
                        ("elements", model.elements), ("loads", model.loads)):
        for item in items:
            if item.name in names.get(kind, set()):
                raise BadInput(f"{origin}: {kind}: duplicate name {item.name!r}")
            names.setdefault(kind, set()).add(item.name)
    if not model.coordinates:
        raise BadInput(f"{origin}: coordinates: the model has no free coordinate")
    bodies = {b.name: b for b in model.bodies}
    for b in model.bodies:
        where = f"{origin}: bodies.{b.name}"
        if b.kind is BodyKind.RIGID and b.inertia is None:
            raise BadInput(f"{where}: a rigid body needs 'inertia'")
        if b.kind is BodyKind.POINT_MASS and b.inertia is not None:
            raise BadInput(f"{where}: a point mass has no 'inertia'")
        for field in ("mass", "inertia", "x", "cg"):
            if getattr(b, field) is not None:
                _parse(getattr(b, field), model.symbols, origin, f"bodies.{b.name}.{field}")
    seen = set()
    for c in model.coordinates:
        where = f"{origin}: coordinates.{c.name}"
        if c.body not in bodies:
            raise BadInput(f"{where}.body: no body named {c.body!r}")
        if c.motion is Motion.PITCH and bodies[c.body].kind is BodyKind.POINT_MASS:
            raise BadInput(f"{where}: a point mass cannot pitch")
        if (c.body, c.motion) in seen:
            raise BadInput(f"{where}: {c.body} {c.motion.value} has two coordinates")
        seen.add((c.body, c.motion))
    for b in model.bodies:
        if (b.name, Motion.HEAVE) not in seen:
            raise BadInput(f"{origin}: bodies.{b.name}: has no heave coordinate")
        if b.kind is BodyKind.RIGID and (b.name, Motion.PITCH) not in seen:
            raise BadInput(f"{origin}: bodies.{b.name}: a rigid body needs a pitch coordinate")
    inputs = {i.name for i in model.inputs}
    for i in model.inputs:
        _parse(i.x, model.symbols, origin, f"inputs.{i.name}.x")
    for p in model.points:
        where = f"{origin}: points.{p.name}"
        if (p.body is None) == (p.input is None):
            raise BadInput(f"{where}: give exactly one of 'body' and 'input'")
        if p.body is not None and p.body not in bodies:
            raise BadInput(f"{where}.body: no body named {p.body!r}")
        if p.input is not None and p.input not in inputs:
            raise BadInput(f"{where}.input: no input named {p.input!r}")
        _parse(p.x, model.symbols, origin, f"points.{p.name}.x")
    points = {p.name for p in model.points}
    for e in model.elements:
        where = f"{origin}: elements.{e.name}"
        for end in ("a", "b"):
            if getattr(e, end) not in points:
                raise BadInput(f"{where}.{end}: no point named {getattr(e, end)!r}")
        if e.a == e.b:
            raise BadInput(f"{where}: both ends on point {e.a!r}")
        if e.stiffness is None and e.damping is None:
            raise BadInput(f"{where}: needs 'stiffness', 'damping' or both")
        for field in ("stiffness", "damping"):
            if getattr(e, field) is not None:
                _parse(getattr(e, field), model.symbols, origin, f"elements.{e.name}.{field}")
    for ld in model.loads:
        if ld.point not in points:
            raise BadInput(f"{origin}: loads.{ld.name}.point: no point named {ld.point!r}")
    roles = model.roles()
    for name, p in model.parameters.items():
        role = roles.get(name)
        where = f"{origin}: parameters.{name}"
        if role is None:
            raise BadInput(f"{where}: not used by any body, input, point or element")
        if p.unit != ROLE_UNITS[role]:
            raise BadInput(f"{where}.unit: a {role} is in {ROLE_UNITS[role]!r}, got {p.unit!r}")
    for b in model.bodies:
        for field, label in (("mass", "mass"), ("inertia", "inertia")):
            text = getattr(b, field)
            if text is not None and model.evaluate(text, model.values) <= 0.0:
                raise BadInput(f"{origin}: bodies.{b.name}.{field}: the {label} must be positive, "
                               f"got {model.evaluate(text, model.values)!r} ({text})")
    for e in model.elements:
        for field in ("stiffness", "damping"):
            text = getattr(e, field)
            if text is not None and model.evaluate(text, model.values) < 0.0:
                raise BadInput(f"{origin}: elements.{e.name}.{field}: must not be negative, "
                               f"got {model.evaluate(text, model.values)!r} ({text})")


# -- loading ------------------------------------------------------------------------------
_TOP_KEYS = {"model", "parameters", "bodies", "coordinates", "inputs", "points", "elements",
             "loads"}
_TABLE_KEYS = {
    "model": ({"name"}, {"description"}),
    "parameters": ({"value", "unit", "description"}, set()),
    "bodies": ({"name", "kind", "mass", "x"}, {"inertia", "cg"}),
    "coordinates": ({"name", "body", "motion"}, {"description"}),
    "inputs": ({"name", "x"}, {"description"}),
    "points": ({"name"}, {"body", "input", "x"}),
    "elements": ({"name", "a", "b"}, {"stiffness", "damping"}),
    "loads": ({"name", "point"}, set()),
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


def _enum(origin: str, where: str, cls, text):
    try:
        return cls(text)
    except ValueError:
        allowed = ", ".join(m.value for m in cls)
        raise BadInput(f"{origin}: {where}: {text!r} is not one of {allowed}") from None


def _string(origin: str, where: str, value, *, expression: bool = False):
    if value is None:
        return None
    if expression and isinstance(value, int | float) and not isinstance(value, bool):
        return repr(float(value))
    if not isinstance(value, str):
        raise BadInput(f"{origin}: {where}: expected a string, got {value!r}")
    return value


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
        value = table["value"]
        if isinstance(value, bool) or not isinstance(value, int | float):
            raise BadInput(f"{origin}: {where}.value: expected a number, got {value!r}")
        params[name] = Parameter(name, float(value),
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
        Body(s(r, "bodies", "name"), _enum(origin, f"bodies.{r['name']}.kind", BodyKind, r["kind"]),
             s(r, "bodies", "mass", True), s(r, "bodies", "inertia", True),
             s(r, "bodies", "x", True), s(r, "bodies", "cg", True) or "0")
        for r in rows("bodies"))
    coordinates = tuple(
        Coordinate(s(r, "coordinates", "name"), s(r, "coordinates", "body"),
                   _enum(origin, f"coordinates.{r['name']}.motion", Motion, r["motion"]),
                   s(r, "coordinates", "description") or "")
        for r in rows("coordinates"))
    inputs = tuple(Input(s(r, "inputs", "name"), s(r, "inputs", "x", True),
                         s(r, "inputs", "description") or "") for r in rows("inputs"))
    points = tuple(Point(s(r, "points", "name"), s(r, "points", "body"),
                         s(r, "points", "input"), s(r, "points", "x", True) or "0")
                   for r in rows("points"))
    elements = tuple(Element(s(r, "elements", "name"), s(r, "elements", "a"),
                             s(r, "elements", "b"), s(r, "elements", "stiffness", True),
                             s(r, "elements", "damping", True)) for r in rows("elements"))
    loads = tuple(Load(s(r, "loads", "name"), s(r, "loads", "point")) for r in rows("loads"))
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
    try:
        data = tomllib.loads(text)
    except tomllib.TOMLDecodeError as exc:
        raise BadInput(f"{path}: malformed TOML ({exc})") from None
    model = model_from_dict(data, str(path))
    return model.with_values(overrides) if overrides else model


def vehicle_names() -> tuple[str, ...]:
    """Names of the shipped vehicles (``harness/model/vehicles/*.toml``)."""
    folder = resources.files("harness.model") / "vehicles"
    return tuple(sorted(p.name.removesuffix(".toml") for p in folder.iterdir()
                        if p.name.endswith(".toml")))


DEFAULT_VEHICLE = "half_car"


def load_vehicle(name: str = DEFAULT_VEHICLE,
                 overrides: Mapping[str, float] | None = None) -> Model:
    """Load a shipped vehicle by name (default: the seed's 4-DOF two-axle vehicle)."""
    if name not in vehicle_names():
        raise BadInput(f"--vehicle {name}: no such vehicle (known: {' '.join(vehicle_names())})")
    with resources.as_file(resources.files("harness.model") / "vehicles" / f"{name}.toml") as path:
        return load_model(path, overrides)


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
        if not math.isfinite(value):
            raise BadInput(f"--set {item}: the value must be finite")
        out[name.strip()] = value
    return out


def chain_model(n: int, *, damping: bool = True) -> Model:
    """A chain of ``n`` point masses on springs (and dampers) above one road input.

    The model zoo's scalable member, used for the method-cost comparison and as a degenerate
    case (``n = 1``; ``damping=False``). Mass ``m{i}`` [kg], stiffness ``c{i}`` [N/m] and
    damping ``k{i}`` [N s/m] connect mass ``i`` to mass ``i - 1`` (mass 0 is the road).
    """
    if n < 1:
        raise BadInput(f"chain_model: n must be at least 1, got {n}")
    params = {}
    for i in range(1, n + 1):
        params[f"m{i}"] = Parameter(f"m{i}", 100.0 / i, "kg", "chain mass")
        params[f"c{i}"] = Parameter(f"c{i}", 1.0e4 * (1 + 0.1 * i), "N/m", "chain stiffness")
        if damping:
            params[f"k{i}"] = Parameter(f"k{i}", 50.0 * (1 + 0.05 * i), "N s/m", "chain damping")
    params["a"] = Parameter("a", 0.0, "m", "longitudinal position of the chain")
    bodies = tuple(Body(f"mass{i}", BodyKind.POINT_MASS, f"m{i}", None, "a")
                   for i in range(1, n + 1))
    coordinates = tuple(Coordinate(f"q{i}", f"mass{i}", Motion.HEAVE) for i in range(1, n + 1))
    points = (Point("road", None, "u1", "a"),) + tuple(
        Point(f"p{i}", f"mass{i}", None) for i in range(1, n + 1))
    elements = tuple(
        Element(f"e{i}", "road" if i == 1 else f"p{i - 1}", f"p{i}", f"c{i}",
                f"k{i}" if damping else None)
        for i in range(1, n + 1))
    return Model(f"chain{n}", f"chain of {n} masses", params, bodies, coordinates,
                 (Input("u1", "a"),), points, elements, origin=f"chain_model({n})")
