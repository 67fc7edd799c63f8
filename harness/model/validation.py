"""The rules a model description obeys; ``Model`` checks them when it is built.

Each rule raises ``BadInput`` with one line naming the file and the key. Beyond references and
units, the rules keep out descriptions that the physics cannot have: an element with both ends
on one body (it would add stiffness between a body and itself), an offset on a point mass or
an input (they have no extent: the offset would be silently ignored), a parameter whose value
contradicts what its role declares (a negative mass), an expression with no finite real value,
free lengths on some springs but not all (or on a damper, or not finite and > 0).
"""

from __future__ import annotations

import keyword
from typing import TYPE_CHECKING

from harness.errors import BadInput, finite_number, positive_number
from harness.model.expressions import FUNCTIONS
from harness.model.kinds import ROLE_ASSUMPTIONS, ROLE_UNITS, BodyKind, Motion

if TYPE_CHECKING:
    from harness.model.description import Model

__all__ = ["validate"]

#: Names a parameter may not have: they mean something else in an expression.
RESERVED_NAMES = frozenset(FUNCTIONS) | {"t", "pi"}


def validate(model: Model) -> None:
    """Refuse a description that is not a well-posed model, naming the culprit.

    Raises
    ------
    BadInput
        For a bad parameter name or value, duplicate names, dangling references, a body without
        its coordinates, an element with both ends on one body or input, an offset on a point
        mass or input, an expression outside the whitelist or without a finite real value, a
        parameter that plays no role, is in the wrong unit or contradicts its role's sign.
    """
    _check_parameters(model)
    _check_names(model)
    _check_bodies(model)
    _check_coordinates(model)
    _check_points(model)
    _check_elements(model)
    _check_free_lengths(model)
    _check_loads(model)
    for field in model.expression_fields():
        model.parsed(field.text, field.key)
    _check_roles(model)
    _check_values(model)


def _check_parameters(model: Model) -> None:
    for name, p in model.parameters.items():
        where = f"{model.origin}: parameters.{name}"
        if not (isinstance(name, str) and name.isascii() and name.isidentifier()
                and not keyword.iskeyword(name) and name not in RESERVED_NAMES):
            raise BadInput(f"{model.origin}: parameters.{name}: a parameter name is an ASCII "
                           f"identifier other than {' '.join(sorted(RESERVED_NAMES))}, "
                           f"got {name!r}")
        finite_number(f"{where}.value", p.value, p.unit)


def _check_names(model: Model) -> None:
    for kind, items in (("bodies", model.bodies), ("coordinates", model.coordinates),
                        ("inputs", model.inputs), ("points", model.points),
                        ("elements", model.elements), ("loads", model.loads)):
        seen: set[str] = set()
        for item in items:
            if item.name in seen:
                raise BadInput(f"{model.origin}: {kind}: duplicate name {item.name!r}")
            seen.add(item.name)


def _check_bodies(model: Model) -> None:
    for b in model.bodies:
        where = f"{model.origin}: bodies.{b.name}"
        if b.kind is BodyKind.RIGID and b.inertia is None:
            raise BadInput(f"{where}: a rigid body needs 'inertia'")
        if b.kind is BodyKind.POINT_MASS and b.inertia is not None:
            raise BadInput(f"{where}: a point mass has no 'inertia'")
        if b.kind is BodyKind.POINT_MASS and not model.parsed(b.cg, f"bodies.{b.name}.cg").is_zero:
            raise BadInput(f"{where}.cg: a point mass has no centre-of-mass offset, got {b.cg!r}")
        if b.kind is BodyKind.POINT_MASS and not model.parsed(
                b.cg_z, f"bodies.{b.name}.cg_z").is_zero:
            raise BadInput(f"{where}.cg_z: a point mass has no centre-of-mass height, got "
                           f"{b.cg_z!r}")


def _check_coordinates(model: Model) -> None:
    bodies = {b.name: b for b in model.bodies}
    if not model.coordinates:
        raise BadInput(f"{model.origin}: coordinates: the model has no free coordinate")
    seen = set()
    for c in model.coordinates:
        where = f"{model.origin}: coordinates.{c.name}"
        if c.body not in bodies:
            raise BadInput(f"{where}.body: no body named {c.body!r}")
        if c.motion is Motion.PITCH and bodies[c.body].kind is BodyKind.POINT_MASS:
            raise BadInput(f"{where}: a point mass cannot pitch")
        if (c.body, c.motion) in seen:
            raise BadInput(f"{where}: {c.body} {c.motion.value} has two coordinates")
        seen.add((c.body, c.motion))
    for b in model.bodies:
        if (b.name, Motion.HEAVE) not in seen:
            raise BadInput(f"{model.origin}: bodies.{b.name}: has no heave coordinate")
        if b.kind is BodyKind.RIGID and (b.name, Motion.PITCH) not in seen:
            raise BadInput(f"{model.origin}: bodies.{b.name}: a rigid body needs a pitch "
                           f"coordinate")


def _check_points(model: Model) -> None:
    bodies = {b.name: b for b in model.bodies}
    inputs = {i.name for i in model.inputs}
    for p in model.points:
        where = f"{model.origin}: points.{p.name}"
        if (p.body is None) == (p.input is None):
            raise BadInput(f"{where}: give exactly one of 'body' and 'input'")
        if p.body is not None and p.body not in bodies:
            raise BadInput(f"{where}.body: no body named {p.body!r}")
        if p.input is not None and p.input not in inputs:
            raise BadInput(f"{where}.input: no input named {p.input!r}")
        on_rigid = p.body is not None and bodies[p.body].kind is BodyKind.RIGID
        if not on_rigid and not model.parsed(p.x, f"points.{p.name}.x").is_zero:
            owner = f"input {p.input}" if p.input else f"point mass {p.body}"
            raise BadInput(f"{where}.x: a point on {owner} has no offset (it moves with its "
                           f"owner's x), got {p.x!r}")
        if not on_rigid and not model.parsed(p.z, f"points.{p.name}.z").is_zero:
            owner = f"input {p.input}" if p.input else f"point mass {p.body}"
            raise BadInput(f"{where}.z: a point on {owner} has no height above a pitch axis "
                           f"(it only translates), got {p.z!r}")


def _owner(model: Model, point_name: str) -> str:
    point = model.point(point_name)
    return f"body {point.body}" if point.body is not None else f"input {point.input}"


def _check_elements(model: Model) -> None:
    points = {p.name for p in model.points}
    for e in model.elements:
        where = f"{model.origin}: elements.{e.name}"
        for end in ("a", "b"):
            if getattr(e, end) not in points:
                raise BadInput(f"{where}.{end}: no point named {getattr(e, end)!r}")
        if e.a == e.b:
            raise BadInput(f"{where}: both ends on point {e.a!r}")
        if _owner(model, e.a) == _owner(model, e.b):
            raise BadInput(f"{where}: both ends on {_owner(model, e.a)} (points {e.a!r} and "
                           f"{e.b!r}): an element within one body cannot deform")
        if e.stiffness is None and e.damping is None:
            raise BadInput(f"{where}: needs 'stiffness', 'damping' or both")


def _check_free_lengths(model: Model) -> None:
    """Free lengths on every spring or on none, never on a damper alone, each > 0 [m]."""
    given = [e for e in model.elements if e.free_length is not None]
    if not given:
        return
    for e in given:
        where = f"{model.origin}: elements.{e.name}.free_length"
        if e.stiffness is None:
            raise BadInput(f"{where}: a damper without stiffness has no free length")
        positive_number(where, e.free_length, "m")
    missing = [e.name for e in model.elements if e.stiffness is not None
               and e.free_length is None]
    if missing:
        raise BadInput(f"{model.origin}: elements: free_length is given on "
                       f"{', '.join(e.name for e in given)} but not on {', '.join(missing)}: "
                       "give it on every spring or on none")


def _check_loads(model: Model) -> None:
    points = {p.name for p in model.points}
    for ld in model.loads:
        where = f"{model.origin}: loads.{ld.name}"
        if ld.point not in points:
            raise BadInput(f"{where}.point: no point named {ld.point!r}")
        if model.point(ld.point).body is None:
            raise BadInput(f"{where}.point: {ld.point!r} is on a road input, which the road "
                           f"holds: a load there moves nothing")
        model.time_function(ld)


def _check_roles(model: Model) -> None:
    roles = model.roles()
    for name, p in model.parameters.items():
        role = roles.get(name)
        where = f"{model.origin}: parameters.{name}"
        if role is None:
            raise BadInput(f"{where}: not used by any body, input, point, element or load")
        if p.unit != ROLE_UNITS[role]:
            raise BadInput(f"{where}.unit: a {role} is in {ROLE_UNITS[role]!r}, got {p.unit!r}")
        assumption = ROLE_ASSUMPTIONS[role]
        if assumption.get("positive") and not p.value > 0.0:
            raise BadInput(f"{where}.value: the {role} must be positive, got {p.value!r}")
        if assumption.get("nonnegative") and not p.value >= 0.0:
            raise BadInput(f"{where}.value: a {role} must not be negative, got {p.value!r}")


def _check_values(model: Model) -> None:
    values = model.values
    for field in model.expression_fields():
        value = model.parsed(field.text, field.key).value(values)
        where = f"{model.origin}: {field.key}"
        assumption = ROLE_ASSUMPTIONS[field.role]
        if assumption.get("positive") and not value > 0.0:
            raise BadInput(f"{where}: the {field.role} must be positive, got {value!r} "
                           f"({field.text})")
        if assumption.get("nonnegative") and not value >= 0.0:
            raise BadInput(f"{where}: must not be negative, got {value!r} ({field.text})")
