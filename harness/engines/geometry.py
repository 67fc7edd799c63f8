"""Where every part of a vehicle description sits, for the engines that build it in space.

A description gives longitudinal positions only (``x``, positive rearwards) and elements that
act vertically; an engine needs each body, point, road and element in the plane. ``layout``
places them once for MuJoCo and Exudyn, and ``element_lines`` (which ``layout`` uses) gives
every engine, Drake's included, the one rule for where an element acts:

- a point sits at its body's reference ``x`` plus its own offset (a point on a point mass or
  on a road input has none: it sits at its owner's ``x``);
- an element acts along a vertical line, and its engine spring-damper runs between two sites
  on that line, one on each end's body: an engine's spring-damper acts along the line between
  its ends, so they must share an ``x``. A body that only translates (a point mass, a road)
  moves every point of it by the same vertical displacement wherever the point sits, so the
  site of such an end can go anywhere along it without changing the element's deformation.
  Hence the rule: with one end on a pitching (rigid) body, the line is at that end's ``x``;
  with two translating ends, at end ``a``'s; with two pitching ends they must already share
  an ``x`` (a slanted spring would have another stiffness), and are refused otherwise. The
  deformation method moves a translating body's points by its heave alone (and a road's by
  its input alone), so the engines and the description agree on every element's deformation;
- an element cannot join two points of one body (its length could not change the way the
  description's deformation says) nor two roads (it acts on no coordinate);
- sites: each point has one at its own position (named as the point), and an element end
  whose line is elsewhere has its own (``<element>.a`` or ``<element>.b``), on the same body;
- heights: roads at z = 0; each body at a level one more than the lowest level it is joined
  to (BFS from the roads), ``FIRST_LEVEL + LEVEL_STEP * (level - 1)``; bodies joined to each
  other on one level are separated by a fraction of a step. All sites of a body are at the
  height of its reference point plus the point's own height ``z`` above the pitch axis (0 by
  default, the paper's assumption), so a pitch moves them vertically to first order. At the
  default heights they do not enter the linear matrices (vertical lines), only the drawing and
  the engine's geometric nonlinearity; a point off the pitch axis moves horizontally as the
  body pitches, and the tilting element adds a stiffness the deformation method leaves out
  (``harness.nonlinear.linearise.paper_gap``).

The engines never recognise a model by its name: whatever passes ``layout`` they build.
"""

from __future__ import annotations

import collections
import dataclasses
from collections.abc import Callable, Mapping

from harness.errors import BadInput
from harness.model.description import BodyKind, Element, Model, Motion

__all__ = ["FIRST_LEVEL", "LEVEL_STEP", "BodyPlace", "ElementEnd", "ElementLine", "ElementPlace",
           "InputPlace", "Layout", "PointPlace", "SitePlace", "element_lines", "layout"]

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
    cg_z : float
        Height of the centre of mass above the pitch axis [m].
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
    cg_z: float = 0.0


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
class SitePlace:
    """Where an engine attaches something: on ``body`` or road ``input``, at (``x``, ``z``) [m].

    ``offset`` [m] is its x from the body's reference point or from the input's position,
    ``height`` [m] its z above the body's pitch axis (0 on a translating body or a road);
    ``point`` the description point it stands for (its own name for a point's own site).
    """

    name: str
    point: str
    body: str | None
    input: str | None
    x: float
    z: float
    offset: float
    height: float = 0.0


@dataclasses.dataclass(frozen=True)
class ElementEnd:
    """One end of an element as an engine attaches it: on the element's line.

    Parameters
    ----------
    point : str
        The description point of this end.
    body, input : str or None
        The body it is on, or the road input (exactly one is not None).
    pitches : bool
        Whether its body pitches (a rigid body); a point mass and a road only translate.
    offset : float
        The site's x from the body's reference point or from the input's position [m]: the
        line's x minus that reference. The point's own offset for a pitching end.
    site : str
        The site's name: the point's own when the site is at the point, else
        ``<element>.a`` or ``<element>.b``.
    height : float
        The site's height above its body's pitch axis [m]: the point's ``z`` (0 unless it
        pitches).
    """

    point: str
    body: str | None
    input: str | None
    pitches: bool
    offset: float
    site: str
    height: float = 0.0


@dataclasses.dataclass(frozen=True)
class ElementLine:
    """The vertical line an element acts on, at ``x`` [m, paper x], with its two ends."""

    name: str
    x: float
    a: ElementEnd
    b: ElementEnd


@dataclasses.dataclass(frozen=True)
class ElementPlace:
    """A vertical spring-damper from site ``a`` to site ``b`` (both on its line).

    Parameters
    ----------
    a, b : str
        Names of its two sites (``Layout.sites``).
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
    sites: Mapping[str, SitePlace]
    elements: tuple[ElementPlace, ...]

    def points_on(self, *, body: str | None = None, input: str | None = None):
        """The points on one body or one input, in the description's order."""
        return tuple(p for p in self.points.values()
                     if (body is not None and p.body == body)
                     or (input is not None and p.input == input))

    def sites_on(self, *, body: str | None = None, input: str | None = None):
        """The sites on one body or one input: the points' own, then the elements' ends."""
        return tuple(s for s in self.sites.values()
                     if (body is not None and s.body == body)
                     or (input is not None and s.input == input))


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


def _numbers(model: Model) -> Callable[[str | None], float]:
    """The value of an expression [its unit]: a literal or a bare parameter directly."""
    values = model.values
    known: dict[str, float] = {}

    def number(text: str | None) -> float:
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
    return number


def _same_x(x: float, y: float) -> bool:
    return abs(x - y) <= VERTICAL_ATOL * max(1.0, abs(x), abs(y))


def element_lines(model: Model, engine: str) -> tuple[ElementLine, ...]:
    """The vertical line of every element of ``model`` and its two ends on it.

    An end on a pitching body sits at its point; the line is at a pitching end's x, or at end
    ``a``'s when neither pitches; an end on a body that only translates (a point mass, a
    road) has its site on the line, wherever its point is.

    Parameters
    ----------
    model : Model
    engine : str
        The engine asking, for the message.

    Raises
    ------
    BadInput
        One line naming the element whose two ends pitch at different x, that joins two points
        of one body, or that joins two roads.
    """
    number = _numbers(model)
    bodies = {b.name: b for b in model.bodies}
    inputs = {i.name: i for i in model.inputs}
    return tuple(_line(model, engine, e, bodies, inputs, number) for e in model.elements)


def _line(model: Model, engine: str, e: Element, bodies, inputs, number) -> ElementLine:
    where = f"--source {engine}: {model.name}: elements.{e.name}"
    a, b = model.point(e.a), model.point(e.b)
    if a.body is None and b.body is None:
        raise BadInput(f"{where}: joins two road points ({a.name}, {b.name}) and acts on no "
                       "coordinate; it cannot be represented")
    if a.body is not None and a.body == b.body:
        raise BadInput(f"{where}: both ends ({a.name}, {b.name}) are on body {a.body}; a "
                       "spring-damper inside one body cannot be represented")

    def origin(point) -> float:  # x of the body's reference point or of the input [m]
        return number(bodies[point.body].x if point.body is not None
                      else inputs[point.input].x)

    def pitches(point) -> bool:
        return point.body is not None and bodies[point.body].kind is BodyKind.RIGID

    xa, xb = origin(a) + number(a.x), origin(b) + number(b.x)
    if pitches(a) and pitches(b) and not _same_x(xa, xb):
        raise BadInput(f"{where}: its ends are on two pitching bodies at x = {xa:.6g} m "
                       f"({a.name}) and x = {xb:.6g} m ({b.name}); the engine's spring-damper "
                       "acts along the line between them and would not be vertical")
    line = xb if pitches(b) and not pitches(a) else xa

    def end(point, label: str) -> ElementEnd:
        offset = number(point.x) if pitches(point) else line - origin(point)
        at_point = _same_x(offset, number(point.x))
        return ElementEnd(point.name, point.body, point.input, pitches(point),
                          number(point.x) if at_point else offset,
                          point.name if at_point else f"{e.name}.{label}",
                          number(point.z) if pitches(point) else 0.0)
    return ElementLine(e.name, line, end(a, "a"), end(b, "b"))


def layout(model: Model, engine: str) -> Layout:
    """Place every body, input, point, site and element of ``model`` for ``engine``.

    Raises
    ------
    BadInput
        As ``element_lines``.
    """
    number = _numbers(model)
    lines = element_lines(model, engine)
    heights = _levels(model)
    motions = {(c.body, c.motion): c.name for c in model.coordinates}
    bodies = tuple(BodyPlace(
        name=b.name, kind=b.kind, x=number(b.x), z=heights[b.name], mass=number(b.mass),
        inertia=None if b.inertia is None else number(b.inertia), cg=number(b.cg),
        heave=motions[(b.name, Motion.HEAVE)], pitch=motions.get((b.name, Motion.PITCH)),
        cg_z=number(b.cg_z))
        for b in model.bodies)
    places = {b.name: b for b in bodies}
    inputs = tuple(InputPlace(i.name, number(i.x)) for i in model.inputs)
    at_input = {i.name: i for i in inputs}

    def site(name: str, point: str, body: str | None, input: str | None,
             offset: float, height: float = 0.0) -> SitePlace:
        if body is not None:
            return SitePlace(name, point, body, None, places[body].x + offset,
                             places[body].z + height, offset, height)
        return SitePlace(name, point, None, input, at_input[input].x + offset, 0.0, offset)

    points, sites = {}, {}
    for p in model.points:
        s = site(p.name, p.name, p.body, p.input, number(p.x), number(p.z))
        points[p.name] = PointPlace(p.name, p.body, p.input, s.x, s.z, s.offset)
        sites[p.name] = s
    for line in lines:
        for end in (line.a, line.b):
            if end.site not in sites:
                sites[end.site] = site(end.site, end.point, end.body, end.input, end.offset,
                                       end.height)
    elements = tuple(ElementPlace(e.name, ln.a.site, ln.b.site, number(e.stiffness),
                                  number(e.damping),
                                  abs(sites[ln.b.site].z - sites[ln.a.site].z))
                     for e, ln in zip(model.elements, lines, strict=True))
    for element in elements:
        if element.length <= VERTICAL_ATOL:
            raise BadInput(f"--source {engine}: {model.name}: elements.{element.name}: its "
                           "ends are at one height at the reference pose (the points' z put "
                           "them there); an element needs a length")
    return Layout(model.name, bodies, inputs, points, sites, elements)
