"""The rules a model description obeys; ``Model`` checks them when it is built."""

from __future__ import annotations

from typing import TYPE_CHECKING

from harness.errors import BadInput, finite_number
from harness.model.expressions import parse_expression
from harness.model.kinds import ROLE_UNITS, BodyKind, Motion

if TYPE_CHECKING:
    from harness.model.description import Model

__all__ = ["validate"]


def validate(model: Model) -> None:
    """Refuse a description that is not a well-posed model, naming the culprit.

    Raises
    ------
    BadInput
        For duplicate names, dangling references, a body without its coordinates, an element
        with both ends on one point, unparseable expressions, parameters that play no role or
        are in the wrong unit, a mass or inertia that is not positive, a negative stiffness or
        damping.
    """
    origin = model.origin
    for name, p in model.parameters.items():
        where = f"{origin}: parameters.{name}"
        finite_number(f"{where}.value", p.value, p.unit)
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
                parse_expression(getattr(b, field), model.symbols, origin,
                                 f"bodies.{b.name}.{field}")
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
        parse_expression(i.x, model.symbols, origin, f"inputs.{i.name}.x")
    for p in model.points:
        where = f"{origin}: points.{p.name}"
        if (p.body is None) == (p.input is None):
            raise BadInput(f"{where}: give exactly one of 'body' and 'input'")
        if p.body is not None and p.body not in bodies:
            raise BadInput(f"{where}.body: no body named {p.body!r}")
        if p.input is not None and p.input not in inputs:
            raise BadInput(f"{where}.input: no input named {p.input!r}")
        parse_expression(p.x, model.symbols, origin, f"points.{p.name}.x")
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
                parse_expression(getattr(e, field), model.symbols, origin,
                                 f"elements.{e.name}.{field}")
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
