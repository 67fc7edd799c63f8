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
import importlib
from collections.abc import Mapping
from functools import cached_property

import sympy

from harness.errors import BadInput
from harness.model.expressions import parse_expression
from harness.model.kinds import MOTION_UNITS, ROLE_UNITS, BodyKind, Motion
from harness.model.validation import validate

__all__ = [
    "MOTION_UNITS",
    "ROLE_UNITS",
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
        validate(self)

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

    def coordinate_index(self, body: str, motion: Motion) -> int | None:
        """Index of the coordinate measuring ``motion`` of ``body``, None if it has none."""
        return self._coordinate_index.get((body, motion))

    @cached_property
    def _coordinate_index(self) -> dict[tuple[str, Motion], int]:
        return {(c.body, c.motion): j for j, c in enumerate(self.coordinates)}

    @cached_property
    def symbols(self) -> dict[str, sympy.Symbol]:
        """One positive real sympy symbol per parameter."""
        return {name: sympy.Symbol(name, positive=True) for name in self.parameters}

    def expression(self, text: str) -> sympy.Expr:
        """Parse an expression over parameter names into sympy (validated at load)."""
        return parse_expression(text, self.symbols, self.origin, "expression")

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


#: Names that moved out of this module when it was split (issue 10), importable here as before.
_MOVED = {
    "model_from_dict": "harness.model.toml",
    "load_model": "harness.model.toml",
    "parse_overrides": "harness.model.toml",
    "DEFAULT_VEHICLE": "harness.model.zoo",
    "chain_model": "harness.model.zoo",
    "load_vehicle": "harness.model.zoo",
    "vehicle_names": "harness.model.zoo",
}


def __getattr__(name: str):
    if name in _MOVED:
        return getattr(importlib.import_module(_MOVED[name]), name)
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")
