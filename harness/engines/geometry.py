"""Where every part of a vehicle description sits, for the engines that build it in space.

A description gives longitudinal positions only (``x``, positive rearwards) and vertical
elements; an engine needs each body, point and road in the plane. ``layout`` places them once,
for every engine alike, and refuses what no engine here can represent exactly:

- a point sits at its body's reference ``x`` plus its own offset (on a point mass and on a
  road input too: the offset is physical, it moves with the body or the road);
- every element must be vertical (its two ends at one ``x``): an engine's spring-damper acts
  along the line between its ends, so a slanted one would have another stiffness;
- an element cannot join two points of one body (its length could not change the way the
  description's deformation says) nor two roads (it acts on no coordinate);
- heights: roads at z = 0; each body at a level one more than the lowest level it is joined
  to (BFS from the roads), ``FIRST_LEVEL + LEVEL_STEP * (level - 1)``; bodies joined to each
  other on one level are separated by a fraction of a step. All sites of a body are at the
  height of its reference point, so a pitch moves them vertically to first order. Heights do
  not enter the linear matrices (vertical elements), only the drawing and the engine's
  geometric nonlinearity.

The engines never recognise a model by its name: whatever passes ``layout`` they build.
"""

from __future__ import annotations

import collections
import dataclasses
from collections.abc import Mapping

from harness.errors import BadInput
from harness.model.description import BodyKind, Model, Motion

__all__ = ["FIRST_LEVEL", "LEVEL_STEP", "BodyPlace", "ElementPlace", "InputPlace", "Layout",
           "PointPlace", "layout"]

#: Height of the first level of bodies above the road [m] (a tyre radius).
FIRST_LEVEL = 0.3
#: Height between levels [m] (a suspension's length).
LEVEL_STEP = 0.6
#: Two ends count as one x when they differ by less than this [m] (round-off of the sums of
#: lengths that place them).
VERTICAL_ATOL = 1e-12


@dataclasses.dataclass(frozen=True)
class BodyPlace:
    """A body in the plane: its reference point at (``x``, ``z``) [m], paper's x rearwards.

    Parameters
    ----------
    name : str
    kind : BodyKind
    x, z : float
        Reference point [m]: the point whose heave is the body's heave coordinate, and the
        pitch axis of a rigid body.
    mass : float
        [kg].
    inertia : float or None
        Pitch inertia about the centre of mass [kg m^2]; None for a point mass.
    cg : float
        Offset of the centre of mass from the reference point along x [m] (rearwards).
    heave, pitch : str or None
        The names of its coordinates (``pitch`` None for a point mass).
    """

    name: str
    kind: BodyKind
    x: float
    z: float
    mass: float
    inertia: float | None
    cg: float
    heave: str
    pitch: str | None


@dataclasses.dataclass(frozen=True)
class InputPlace:
    """A road input at ``x`` [m], on the road surface z = 0."""

    name: str
    x: float


@dataclasses.dataclass(frozen=True)
class PointPlace:
    """An attachment point: on ``body`` or on road ``input``, at (``x``, ``z``) [m].

    ``offset`` [m] is its x from the body's reference point or from the input's position.
    """

    name: str
    body: str | None
    input: str | None
    x: float
    z: float
    offset: float


@dataclasses.dataclass(frozen=True)
class ElementPlace:
    """A vertical spring-damper from point ``a`` to point ``b``.

    Parameters
    ----------
    stiffness : float
        [N/m]; 0 for a pure damper.
    damping : float
        [N s/m]; 0 for a pure spring.
    length : float
        Distance between the ends at the reference pose [m], > 0.
    """

    name: str
    a: str
    b: str
    stiffness: float
    damping: float
    length: float


@dataclasses.dataclass(frozen=True)
class Layout:
    """Every part of one description, placed."""

    name: str
    bodies: tuple[BodyPlace, ...]
    inputs: tuple[InputPlace, ...]
    points: Mapping[str, PointPlace]
    elements: tuple[ElementPlace, ...]

    def points_on(self, *, body: str | None = None, input: str | None = None):
        """The points on one body or one input, in the description's order."""
        return tuple(p for p in self.points.values()
                     if (body is not None and p.body == body)
                     or (input is not None and p.input == input))


def _levels(model: Model) -> dict[str, float]:
    """Height [m] of each body: BFS levels from the roads, bodies on one level separated."""
    order = [b.name for b in model.bodies]
    owner = {p.name: p.body for p in model.points}  # None: on a road
    links: dict[str | None, set[str | None]] = {}
    for e in model.elements:
        a, b = owner[e.a], owner[e.b]
        links.setdefault(a, set()).add(b)
        links.setdefault(b, set()).add(a)
    level: dict[str | None, int] = {None: 0}
    queue = collections.deque([None])
    while True:
        while queue:
            node = queue.popleft()
            for other in (name for name in order if name in links.get(node, ())):
                if other not in level:
                    level[other] = level[node] + 1
                    queue.append(other)
        free = [name for name in order if name not in level]
        if not free:
            break
        level[free[0]] = 1 + max(level.values())  # joined to no road: stacked above
        queue.append(free[0])
    colour: dict[str, int] = {}
    for name in order:
        taken = {colour[o] for o in links.get(name, ()) if o in colour and level[o] == level[name]}
        colour[name] = min(c for c in range(len(order) + 1) if c not in taken)
    spread = 1 + max(colour.values(), default=0)
    # rounded to a nanometre so that 0.3 + 0.6 is written (and compiled) as 0.9
    return {name: round(FIRST_LEVEL + LEVEL_STEP * (level[name] - 1 + colour[name]
                                                    / (spread + 1)), 9)
            for name in order}


def layout(model: Model, engine: str) -> Layout:
    """Place every body, input, point and element of ``model`` for ``engine``.

    Raises
    ------
    BadInput
        Naming the element that is not vertical, joins two points of one body, or joins two
        roads.
    """
    values = model.values
    known: dict[str, float] = {}

    def number(text: str | None) -> float:
        """The value of an expression [its unit]: a literal or a bare parameter directly."""
        if text is None:
            return 0.0
        text = str(text).strip()
        if text not in known:
            try:
                known[text] = float(text)
            except ValueError:
                known[text] = (float(values[text]) if text in values
                               else float(model.evaluate(text, values)))
        return known[text]

    heights = _levels(model)
    motions = {(c.body, c.motion): c.name for c in model.coordinates}
    bodies = tuple(BodyPlace(
        name=b.name, kind=b.kind, x=number(b.x), z=heights[b.name], mass=number(b.mass),
        inertia=None if b.inertia is None else number(b.inertia), cg=number(b.cg),
        heave=motions[(b.name, Motion.HEAVE)], pitch=motions.get((b.name, Motion.PITCH)))
        for b in model.bodies)
    places = {b.name: b for b in bodies}
    inputs = tuple(InputPlace(i.name, number(i.x)) for i in model.inputs)
    at_input = {i.name: i for i in inputs}
    points = {}
    for p in model.points:
        offset = number(p.x)
        if p.body is not None:
            base = places[p.body]
            points[p.name] = PointPlace(p.name, p.body, None, base.x + offset, base.z, offset)
        else:
            points[p.name] = PointPlace(p.name, None, p.input, at_input[p.input].x + offset,
                                        0.0, offset)
    elements = tuple(_element(model, engine, e, points, number) for e in model.elements)
    return Layout(model.name, bodies, inputs, points, elements)


def _element(model: Model, engine: str, e, points: Mapping[str, PointPlace],
             number) -> ElementPlace:
    a, b = points[e.a], points[e.b]
    where = f"--source {engine}: {model.name}: elements.{e.name}"
    if a.body is None and b.body is None:
        raise BadInput(f"{where}: joins two road points ({a.name}, {b.name}) and acts on no "
                       "coordinate; it cannot be represented")
    if a.body is not None and a.body == b.body:
        raise BadInput(f"{where}: both ends ({a.name}, {b.name}) are on body {a.body}; a "
                       "spring-damper inside one body cannot be represented")
    if abs(a.x - b.x) > VERTICAL_ATOL * max(1.0, abs(a.x), abs(b.x)):
        raise BadInput(f"{where}: its ends are at x = {a.x:.6g} m ({a.name}) and "
                       f"x = {b.x:.6g} m ({b.name}); the engine's spring-damper acts along "
                       "the line between them and would not be vertical")
    return ElementPlace(e.name, e.a, e.b, number(e.stiffness), number(e.damping),
                        abs(b.z - a.z))
