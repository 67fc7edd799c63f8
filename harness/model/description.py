"""The model description: a pitch-plane lumped model of rigid bodies and point masses.

A model knows its parameters, bodies, free coordinates ``q``, constraint (road) coordinates
``u``, attachment points, spring-damper elements and exciting loads. It knows nothing of the
methods that turn it into equations (``harness.equations``) nor of any engine. Files are read by
``harness.model.toml``, the shipped vehicles by ``harness.model.zoo``; the rules a description
must obey are in ``harness.model.validation``.

Geometry and signs
------------------
All motion is vertical and small. ``x`` is the longitudinal position, positive towards the
*rear* of the vehicle, in metres. A point at offset ``x`` on a rigid body with heave ``z`` and
pitch ``theta`` moves vertically by ``z + x * theta`` (``harness.model.kinematics``); this is the
paper's ``y1 = q3 - b1 q4`` (front attachment, ``x = -b1``) and ``y2 = q3 + b2 q4`` (rear,
``x = +b2``). Heave is positive upwards, pitch positive when the rear rises. An element between
points ``a`` and ``b`` has the deformation ``w_b - w_a`` (positive when it is stretched, ``b``
above ``a``).
"""

from __future__ import annotations

import dataclasses
from collections.abc import Mapping
from functools import cached_property

import sympy

from harness.errors import BadInput
from harness.model.expressions import Expression, parse_expression
from harness.model.kinds import MOTION_UNITS, ROLE_ASSUMPTIONS, ROLE_UNITS, BodyKind, Motion
from harness.model.validation import validate

__all__ = [
    "MOTION_UNITS",
    "ROLE_UNITS",
    "ROLE_ASSUMPTIONS",
    "TIME_NAMES",
    "Body",
    "BodyKind",
    "Coordinate",
    "Element",
    "ExpressionField",
    "Input",
    "Load",
    "Model",
    "Motion",
    "Parameter",
    "Point",
]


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
    cg_z : str
        Height of the centre of mass above the pitch axis [m] (rigid bodies; default "0", the
        paper's assumption): off the axis gravity and the pitch's horizontal motion of the
        mass add a stiffness and an inertia the deformation method leaves out.
    """

    name: str
    kind: BodyKind
    mass: str
    inertia: str | None
    x: str
    cg: str = "0"
    cg_z: str = "0"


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
    """An attachment point: on a body at offset ``x`` [m] from its reference, or on an input.

    ``z`` [m] is its height above its body's pitch axis (rigid bodies only). The default 0 is
    the paper's assumption, under which neither preloads nor gravity add a stiffness; a point
    above or below the axis moves horizontally as the body pitches, which the exact
    equations (``harness.nonlinear``) and the engines see and the deformation method leaves
    out.
    """

    name: str
    body: str | None
    input: str | None
    x: str = "0"
    z: str = "0"


@dataclasses.dataclass(frozen=True)
class Element:
    """A linear spring and/or damper acting vertically from point ``a`` to point ``b``.

    Parameters
    ----------
    stiffness : str or None
        Expression for the stiffness [N/m] (the paper's ``c``).
    damping : str or None
        Expression for the damping coefficient [N s/m] (the paper's ``k``).
    free_length : float or None
        The spring's length without force [m], finite and > 0 (a number, not an
        expression). None, the default: the free length is whatever makes the described pose
        the static equilibrium. A description gives it on every spring (an element with a
        stiffness) or on none, never on a damper alone; given, the reference pose is the
        static equilibrium solved from the free lengths (``harness.nonlinear.statics``) and
        every engine finds its own.
    """

    name: str
    a: str
    b: str
    stiffness: str | None
    damping: str | None
    free_length: float | None = None


@dataclasses.dataclass(frozen=True)
class Load:
    """An exciting vertical force ``magnitude * w(t)`` [N] at a point; it enters ``f(t) = F w(t)``.

    Parameters
    ----------
    name : str
    point : str
        The point on a body it acts at (upwards positive).
    magnitude : str
        Expression for its size [N] over parameters of unit N; the column of ``F``.
    time : str or None
        Its time history ``w(t)`` [-], an expression in the time ``t`` [s] (numbers, ``pi`` and
        the functions of ``harness.model.expressions``), for example ``"sin(2*pi*1.5*t)"``;
        None: no time history (the load has its column in ``F`` but excites nothing).
    """

    name: str
    point: str
    magnitude: str = "1"
    time: str | None = None


@dataclasses.dataclass(frozen=True)
class ExpressionField:
    """One expression of a description: where it is, what it says, which role it gives.

    ``role`` is a key of ``ROLE_UNITS``: every parameter in the expression plays that role.
    """

    key: str
    text: str
    role: str


#: The names a load's time function may use besides the functions: time [s] and pi.
TIME_NAMES = ("t", "pi")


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
        validate(self)

    # -- look-ups -------------------------------------------------------------------------
    @property
    def values(self) -> dict[str, float]:
        """Parameter values by name [SI]."""
        return {name: p.value for name, p in self.parameters.items()}

    @property
    def free_lengths_given(self) -> bool:
        """Whether the description gives its springs' free lengths (on all of them: the
        validation refuses some), so that its reference pose is the equilibrium they reach,
        not the described pose."""
        return any(e.free_length is not None for e in self.elements)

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

    def coordinate_index(self, body: str, motion: Motion) -> int | None:
        """Index of the coordinate measuring ``motion`` of ``body``, None if it has none."""
        return self._coordinate_index.get((body, motion))

    @cached_property
    def _coordinate_index(self) -> dict[tuple[str, Motion], int]:
        return {(c.body, c.motion): j for j, c in enumerate(self.coordinates)}

    @cached_property
    def symbols(self) -> dict[str, sympy.Symbol]:
        """One sympy symbol per parameter, declaring only what its role makes true.

        Masses and inertias are positive, stiffnesses and dampings non-negative (a spring or
        damper may be absent, ``--set c1=0``), lengths and forces real (a point may lie ahead
        of its body's reference, so ``Abs(x)`` stays ``Abs(x)``).
        """
        roles = self.roles()
        return {name: sympy.Symbol(name, **ROLE_ASSUMPTIONS.get(roles.get(name), {"real": True}))
                for name in self.parameters}

    def parsed(self, text: str, key: str = "expression") -> Expression:
        """The checked expression ``text`` over the parameters (cached per text).

        Raises
        ------
        BadInput
            For text outside the whitelist, naming ``key`` and the column.
        """
        if text not in self._parsed:
            self._parsed[text] = parse_expression(text, self.parameters, self.origin, key)
        return self._parsed[text]

    @cached_property
    def _parsed(self) -> dict[str, Expression]:
        return {}

    def expression(self, text: str) -> sympy.Expr:
        """An expression over parameter names as sympy, in ``symbols``."""
        return self.parsed(text).sympy(self.symbols)

    def evaluate(self, text: str, values: Mapping[str, object]):
        """Evaluate an expression with ``values`` (floats give a float, symbols an expression).

        Numbers go through float arithmetic only (no sympy); a value that is not finite and
        real raises ``BadInput``.
        """
        expression = self.parsed(text)
        if all(isinstance(v, float | int) for v in values.values()):
            return expression.value(values)
        return expression.sympy(values)

    def time_function(self, load: Load) -> Expression | None:
        """A load's time history ``w(t)``, checked, or None if it has none."""
        if load.time is None:
            return None
        return parse_expression(load.time, TIME_NAMES, self.origin, f"loads.{load.name}.time")

    def expression_fields(self) -> tuple[ExpressionField, ...]:
        """Every expression over parameters in the description, with its key and role."""
        out = []

        def add(kind: str, item, field: str, role: str) -> None:
            text = getattr(item, field)
            if text is not None:
                out.append(ExpressionField(f"{kind}.{item.name}.{field}", text, role))

        for b in self.bodies:
            for field, role in (("mass", "mass"), ("inertia", "inertia"), ("x", "length"),
                                ("cg", "length"), ("cg_z", "length")):
                add("bodies", b, field, role)
        for i in self.inputs:
            add("inputs", i, "x", "length")
        for p in self.points:
            add("points", p, "x", "length")
            add("points", p, "z", "length")
        for e in self.elements:
            add("elements", e, "stiffness", "stiffness")
            add("elements", e, "damping", "damping")
        for ld in self.loads:
            add("loads", ld, "magnitude", "force")
        return tuple(out)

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
        return self._revalued(params, f"{self.origin} with --set")

    def _revalued(self, parameters: dict[str, Parameter], origin: str) -> Model:
        """This description with other parameter values, validated again in full.

        The parsed expressions are carried over rather than parsed again: an ``Expression``
        depends on its text and the parameter names (the same here), never on the values, and
        every value-dependent rule (finite values, signs of roles and of every expression) is
        checked again by ``validate``.
        """
        model = object.__new__(type(self))
        for field in dataclasses.fields(self):
            object.__setattr__(model, field.name, getattr(self, field.name))
        object.__setattr__(model, "parameters", parameters)
        object.__setattr__(model, "origin", origin)
        model.__dict__["_parsed"] = {text: _relocated(parsed, self.origin, origin)
                                     for text, parsed in self._parsed.items()}
        validate(model)
        return model

    def roles(self) -> dict[str, str]:
        """The role (a key of ``ROLE_UNITS``) each parameter plays, from its first use."""
        roles: dict[str, str] = {}
        for field in self.expression_fields():
            for name in sorted(self.parsed(field.text, field.key).names):
                roles.setdefault(name, field.role)
        return roles


def _relocated(expression: Expression, old: str, new: str) -> Expression:
    """``expression`` naming the origin ``new`` instead of ``old`` in its messages; what it
    knows whatever the values (``is_zero``) is kept."""
    where = expression.where
    if where.startswith(f"{old}: "):
        where = new + where[len(old):]
    moved = dataclasses.replace(expression, where=where)
    if "is_zero" in expression.__dict__:
        moved.__dict__["is_zero"] = expression.is_zero
    return moved
