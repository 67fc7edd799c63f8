"""The exact equations of motion of a description's planar geometry, by Lagrange's method.

Each body sits where ``harness.engines.geometry.layout`` places it for the engines: its
reference point at the description's ``x`` and at its level's height, a rigid body turning
about it (pitch ``theta`` positive raising points at positive ``x``, the paper's sign) with its
centre of mass at its ``cg`` offset along the body. Each element acts along the straight line
between its two sites, placed by ``geometry.element_lines``: a pitching end at its point, a
translating end (a point mass, a road) on the element's vertical line at the reference pose.
Sites lie at their body's height. The element's tension is ``c (L - L0) + k L'`` with ``L`` the
distance between its sites and ``L0`` its free length (a symbol here, its value from
``statics``); gravity ``g`` acts on every mass, a load ``magnitude * w(t)`` vertically at its
point. The road sites move vertically by the prescribed ``u`` at the rate ``ud``, which are
inputs of their own (``u'`` is not differentiated from ``u``).

``sympy.physics.mechanics.LagrangesMethod`` forms ``M(q) q'' = F(q, q', r)`` with
``r = (u, ud, w)``; every parameter stays a symbol, so one derivation serves every parameter
set of one description (``derive`` keeps it per structure).
"""

from __future__ import annotations

import dataclasses

import sympy
from sympy.physics import mechanics as me

from harness.engines.geometry import element_lines, layout
from harness.model.description import BodyKind, Model, Motion
from harness.nonlinear.cache import CheckedCache

__all__ = ["GRAVITY_SYMBOL", "Equations", "derive"]

#: The symbol of the gravitational acceleration [m/s^2], a parameter of the equations.
GRAVITY_SYMBOL = sympy.Symbol("g", positive=True)
#: How many descriptions' equations ``derive`` keeps (the zoo has six vehicles; a sweep varies
#: values, not structure, and shares one).
_KEPT = 16


@dataclasses.dataclass(frozen=True, eq=False)
class Equations:
    """``M(q) q'' = F(q, q', r)`` of one description, every parameter a symbol.

    Compared by identity: ``derive`` returns one object per structure.

    Parameters
    ----------
    model : str
        The description's name.
    q, qd : tuple of sympy.Function
        The coordinates and their rates, as ``dynamicsymbols`` (the description's order).
    u, ud : tuple of sympy.Function
        Each road input and its rate [m, m/s], prescribed.
    w : tuple of sympy.Function
        Each load's time history [-].
    parameters : tuple of sympy.Symbol
        The description's parameters, in its order.
    free_lengths : tuple of sympy.Symbol
        One per element, in the description's order [m].
    lengths : tuple of sympy.Expr
        Each element's length L(q, u) [m].
    mass_matrix : sympy.Matrix
        M(q), n x n.
    forcing : sympy.Matrix
        F(q, q', r), n x 1.
    method : sympy.physics.mechanics.LagrangesMethod
        The formed method, for the linearisation.
    gravity_potential : sympy.Expr
        ``sum m g z`` of every mass's centre, ``z`` its height above the frame's origin
        [J]: the potential of the gravity forces in ``forcing`` (``harness.check.energy``).
    """

    model: str
    q: tuple
    qd: tuple
    u: tuple
    ud: tuple
    w: tuple
    parameters: tuple
    free_lengths: tuple
    lengths: tuple
    mass_matrix: sympy.Matrix
    forcing: sympy.Matrix
    method: me.LagrangesMethod
    gravity_potential: sympy.Expr

    @property
    def inputs(self) -> tuple:
        """``r``: the road inputs, their rates and the loads' histories, in that order."""
        return (*self.u, *self.ud, *self.w)

    @property
    def constants(self) -> tuple:
        """The symbols a numeric evaluation needs values of: parameters, free lengths, g."""
        return (*self.parameters, *self.free_lengths, GRAVITY_SYMBOL)


def _structure(model: Model) -> tuple:
    """Everything ``derive`` reads of a description, hashable: its structure and texts, not
    its values (heights follow from the structure)."""
    return (model.bodies, model.coordinates, model.inputs, model.points, model.elements,
            model.loads, tuple(model.symbols.items()))


def derive(model: Model) -> Equations:
    """The exact equations of ``model``, derived once per structure (on the first reuse of a
    structure derived again and compared: ``cache.CheckedCache``).

    Raises
    ------
    BadInput
        One line, for an element the planar geometry cannot place (``element_lines``).
    """
    return _DERIVED.get(_structure(model), model, owner=model.name)


def _same_derivation(kept: Equations, model: Model) -> str:
    """"" if deriving ``model`` afresh gives ``kept``'s equations, else what differs (the
    derivation is deterministic: the same structure gives structurally equal expressions)."""
    fresh = _derive(model)
    for name in ("mass_matrix", "forcing", "lengths", "gravity_potential", "q", "u", "w",
                 "parameters", "free_lengths"):
        if getattr(fresh, name) != getattr(kept, name):
            return f"its {name.replace('_', ' ')} differs from a fresh derivation's"
    return ""


class _Placer:
    """Positions and velocities of the description's bodies and sites in the frame ``N``."""

    def __init__(self, model: Model, q: tuple, qd: tuple, u: tuple, ud: tuple) -> None:
        self.model, self.N, self.O = model, me.ReferenceFrame("N"), me.Point("O")
        self.O.set_vel(self.N, 0)
        heights = {b.name: sympy.nsimplify(b.z, rational=True)
                   for b in layout(model, "nonlinear").bodies}
        self.frames, self.refs = {}, {}
        for body in model.bodies:
            heave = q[model.coordinate_index(body.name, Motion.HEAVE)]
            ref = self.O.locatenew(f"{body.name}.ref", model.expression(body.x) * self.N.x
                                   + (heights[body.name] + heave) * self.N.z)
            ref.set_vel(self.N, ref.pos_from(self.O).dt(self.N))
            self.refs[body.name] = ref
            if body.kind is BodyKind.RIGID:
                theta = q[model.coordinate_index(body.name, Motion.PITCH)]
                frame = self.N.orientnew(f"{body.name}.frame", "Axis", [-theta, self.N.y])
                frame.set_ang_vel(self.N, -qd[model.coordinate_index(body.name, Motion.PITCH)]
                                  * self.N.y)
                self.frames[body.name] = frame
        self.inputs = {i.name: (model.expression(i.x), u[j], ud[j])
                       for j, i in enumerate(model.inputs)}

    def on_body(self, name: str, body: str, offset, height=0) -> me.Point:
        """The point at ``offset`` [m] along ``body`` and ``height`` [m] above its pitch axis
        from its reference point."""
        ref = self.refs[body]
        if body not in self.frames:  # a point mass translates: every point moves with it
            point = ref.locatenew(name, offset * self.N.x)
            point.set_vel(self.N, ref.vel(self.N))
            return point
        frame = self.frames[body]
        point = ref.locatenew(name, offset * frame.x + height * frame.z)
        point.v2pt_theory(ref, self.N, self.frames[body])
        return point

    def on_road(self, name: str, input: str, offset) -> me.Point:
        """The road site at ``offset`` [m] from input ``input``'s position."""
        x, u, ud = self.inputs[input]
        point = self.O.locatenew(name, (x + offset) * self.N.x + u * self.N.z)
        point.set_vel(self.N, ud * self.N.z)
        return point

    def origin(self, point) -> sympy.Expr:
        """The x [m] of the body's reference point or of the input a description point is on."""
        if point.body is not None:
            return self.model.expression(self.model.body(point.body).x)
        return self.inputs[point.input][0]


def _sites(placer: _Placer, model: Model, element, line) -> tuple[me.Point, me.Point]:
    """The element's two sites: a pitching end at its point, a translating one on the line."""
    a, b = model.point(element.a), model.point(element.b)
    anchor = b if line.b.pitches and not line.a.pitches else a
    line_x = placer.origin(anchor) + model.expression(anchor.x)

    def site(point, end, label: str) -> me.Point:
        name = f"{element.name}.{label}"
        offset = model.expression(point.x) if end.pitches else line_x - placer.origin(point)
        if point.body is not None:
            height = model.expression(point.z) if end.pitches else 0
            return placer.on_body(name, point.body, offset, height)
        return placer.on_road(name, point.input, offset)
    return site(a, line.a, "a"), site(b, line.b, "b")


def _element_force(placer: _Placer, model: Model, element, sites, free_length):
    """The length of an element and its forces on its two sites (tension positive)."""
    start, end = sites
    r = end.pos_from(start)
    length = sympy.sqrt(r.dot(r))
    rate = r.dot(end.vel(placer.N) - start.vel(placer.N)) / length
    stiffness = model.expression(element.stiffness) if element.stiffness else 0
    damping = model.expression(element.damping) if element.damping else 0
    tension = stiffness * (length - free_length) + damping * rate
    return length, [(end, -tension * r / length), (start, tension * r / length)]


def _derive(model: Model) -> Equations:
    n = len(model.coordinates)
    q = tuple(me.dynamicsymbols(c.name) for c in model.coordinates)
    qd = tuple(me.dynamicsymbols(c.name, 1) for c in model.coordinates)
    u = tuple(me.dynamicsymbols(i.name) for i in model.inputs)
    ud = tuple(me.dynamicsymbols(f"{i.name}_rate") for i in model.inputs)
    w = tuple(me.dynamicsymbols(f"{ld.name}_history") for ld in model.loads)
    placer = _Placer(model, q, qd, u, ud)
    masses, forces, potential = [], [], sympy.S.Zero
    for body in model.bodies:
        mass = model.expression(body.mass)
        if body.kind is BodyKind.RIGID:
            centre = placer.on_body(f"{body.name}.cg", body.name, model.expression(body.cg),
                                    model.expression(body.cg_z))
            inertia = me.inertia(placer.frames[body.name], 0, model.expression(body.inertia), 0)
            masses.append(me.RigidBody(body.name, centre, placer.frames[body.name], mass,
                                       (inertia, centre)))
        else:
            centre = placer.refs[body.name]
            masses.append(me.Particle(body.name, centre, mass))
        forces.append((centre, -mass * GRAVITY_SYMBOL * placer.N.z))
        potential += mass * GRAVITY_SYMBOL * centre.pos_from(placer.O).dot(placer.N.z)
    free = tuple(sympy.Symbol(f"L0_{e.name}", positive=True) for e in model.elements)
    lengths = []
    for element, line, l0 in zip(model.elements, element_lines(model, "nonlinear"), free,
                                 strict=True):
        length, pair = _element_force(placer, model, element,
                                      _sites(placer, model, element, line), l0)
        lengths.append(length)
        forces.extend(pair)
    for ld, history in zip(model.loads, w, strict=True):
        point = model.point(ld.point)
        at = placer.on_body(f"{ld.name}.at", point.body, model.expression(point.x),
                            model.expression(point.z))
        forces.append((at, model.expression(ld.magnitude) * history * placer.N.z))
    method = me.LagrangesMethod(me.Lagrangian(placer.N, *masses), list(q), forcelist=forces,
                                frame=placer.N)
    method.form_lagranges_equations()
    mass_matrix = method.mass_matrix
    if mass_matrix.shape != (n, n):
        raise AssertionError(f"{model.name}: mass matrix {mass_matrix.shape}, expected {(n, n)}")
    return Equations(model.name, q, qd, u, ud, w, tuple(model.symbols.values()), free,
                     tuple(lengths), mass_matrix, method.forcing, method, potential)


#: Each structure's equations, checked on first reuse by a fresh derivation.
_DERIVED: CheckedCache[Equations] = CheckedCache("derive", _derive, _same_derivation,
                                                 kept=_KEPT)
