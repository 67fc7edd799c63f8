"""The paper's classical derivations, generic over the model description (symbolic).

- ``Method.NEWTON`` (paper's A): d'Alembert's force and moment balance of every body, written
  in all coordinates at once, then *ordered*: the coefficient of each coordinate, rate and
  acceleration is collected into the matrices.
- ``Method.LAGRANGE`` (paper's B): kinetic energy T, dissipation function D and potential U;
  Lagrange's equations of the second kind by differentiation, then ordered the same way.
- ``Method.DEFORMATION`` (paper's C): ``harness.equations.deformation``: the columns one after
  another.

``derive(model, method)`` returns ``SymbolicMatrices`` for any of them, so that tests can prove
the three identical. ``compare_methods`` measures the paper's claim that C is cheapest.
"""

from __future__ import annotations

import dataclasses
import enum
import time
from collections.abc import Callable

import sympy

from harness.equations.deformation import assemble_symbolic
from harness.equations.matrices import SymbolicMatrices
from harness.model.description import BodyKind, Model, Motion
from harness.model.kinematics import body_point_motion
from harness.model.zoo import chain_model

__all__ = ["Method", "MethodCost", "compare_methods", "derive"]


class Method(enum.Enum):
    """The paper's three ways to the matrices."""

    NEWTON = "newton"
    LAGRANGE = "lagrange"
    DEFORMATION = "deformation"


@dataclasses.dataclass(frozen=True)
class _Variables:
    """Symbols for coordinates, rates, accelerations, inputs and loads of one model.

    Each is a ``sympy.Dummy``: unique, so a coordinate, an input, a load and a parameter may
    share a name without their symbols colliding (a coordinate named like a parameter would
    otherwise be that parameter to sympy).
    """

    q: tuple[sympy.Symbol, ...]
    qd: tuple[sympy.Symbol, ...]
    qdd: tuple[sympy.Symbol, ...]
    u: tuple[sympy.Symbol, ...]
    ud: tuple[sympy.Symbol, ...]
    w: tuple[sympy.Symbol, ...]

    @classmethod
    def of(cls, model: Model) -> _Variables:
        def syms(fmt, names):
            return tuple(sympy.Dummy(fmt.format(n), real=True) for n in names)

        cn, un = model.coordinate_names, model.input_names
        return cls(syms("{}", cn), syms("{}_d", cn), syms("{}_dd", cn), syms("{}", un),
                   syms("{}_d", un), syms("{}", [ld.name for ld in model.loads]))


def _point_motion(model: Model, point_name: str, coords, inputs):
    """Vertical displacement of a point as an expression in coordinates and inputs."""
    point = model.point(point_name)
    if point.input is not None:
        return inputs[model.input_names.index(point.input)]
    return _body_motion(model, point.body, model.expression(point.x), coords)


def _body_motion(model: Model, body_name: str, x, coords):
    return body_point_motion(model, body_name, x, coords.__getitem__)


def _order(model: Model, equations: list, v: _Variables, tally) -> SymbolicMatrices:
    """Order the equations ``lhs = 0``: collect the coefficients into the matrices."""
    n, m, nl = len(v.q), len(v.u), len(v.w)
    rows = [sympy.expand(e) for e in equations]
    for r in rows:
        tally(r)

    def coeffs(variables, sign, ncols):
        return sympy.Matrix(n, ncols, lambda i, j: sign * rows[i].coeff(variables[j]))

    return SymbolicMatrices(
        model.coordinate_names, model.input_names,
        M=coeffs(v.qdd, 1, n), K=coeffs(v.qd, 1, n), S=coeffs(v.q, 1, n),
        G=coeffs(v.ud, -1, m), H=coeffs(v.u, -1, m), F=coeffs(v.w, -1, nl))


def _newton(model: Model, tally) -> SymbolicMatrices:
    """Method A: force balance of every body along each of its coordinates (d'Alembert)."""
    v = _Variables.of(model)
    equations = {j: 0 for j in range(len(v.q))}
    index = model.coordinate_index

    def apply(point_name: str, force) -> None:
        point = model.point(point_name)
        if point.body is None:
            return
        equations[index(point.body, Motion.HEAVE)] += force
        if model.body(point.body).kind is BodyKind.RIGID:
            # moment about the body's reference point
            equations[index(point.body, Motion.PITCH)] += force * model.expression(point.x)

    for e in model.elements:
        stretch = _point_motion(model, e.b, v.q, v.u) - _point_motion(model, e.a, v.q, v.u)
        rate = _point_motion(model, e.b, v.qd, v.ud) - _point_motion(model, e.a, v.qd, v.ud)
        tension = 0
        if e.stiffness is not None:
            tension += model.expression(e.stiffness) * stretch
        if e.damping is not None:
            tension += model.expression(e.damping) * rate
        tally(tension)
        apply(e.b, -tension)
        apply(e.a, tension)
    for k, load in enumerate(model.loads):
        apply(load.point, model.expression(load.magnitude) * v.w[k])
    lhs = [0] * len(v.q)
    for body in model.bodies:
        mass, cg = model.expression(body.mass), model.expression(body.cg)
        a_cg = _body_motion(model, body.name, cg, v.qdd)
        jz = index(body.name, Motion.HEAVE)
        lhs[jz] += mass * a_cg
        if body.kind is BodyKind.RIGID:
            jp = index(body.name, Motion.PITCH)
            lhs[jp] += model.expression(body.inertia) * v.qdd[jp] + mass * a_cg * cg
    # m a = sum of forces  ->  m a - sum of forces = 0
    return _order(model, [lhs[j] - equations[j] for j in range(len(v.q))], v, tally)


def _lagrange(model: Model, tally) -> SymbolicMatrices:
    """Method B: Lagrange's equations of the second kind from T, D and U."""
    t = sympy.Dummy("t", real=True)
    v = _Variables.of(model)
    # functions of time by kind and index: no name of the model can collide with them
    q = [sympy.Function(f"q_{j}")(t) for j in range(len(model.coordinates))]
    u = [sympy.Function(f"u_{k}")(t) for k in range(len(model.inputs))]
    qd = [qi.diff(t) for qi in q]
    ud = [ui.diff(t) for ui in u]
    kinetic = sympy.Integer(0)
    for body in model.bodies:
        cg = model.expression(body.cg)
        kinetic += model.expression(body.mass) * _body_motion(model, body.name, cg, qd) ** 2 / 2
        if body.kind is BodyKind.RIGID:
            jp = model.coordinate_index(body.name, Motion.PITCH)
            kinetic += model.expression(body.inertia) * qd[jp] ** 2 / 2
    dissipation, potential = sympy.Integer(0), sympy.Integer(0)
    for e in model.elements:
        stretch = _point_motion(model, e.b, q, u) - _point_motion(model, e.a, q, u)
        rate = _point_motion(model, e.b, qd, ud) - _point_motion(model, e.a, qd, ud)
        if e.stiffness is not None:
            potential += model.expression(e.stiffness) * stretch ** 2 / 2
        if e.damping is not None:
            dissipation += model.expression(e.damping) * rate ** 2 / 2
    for expr in (kinetic, dissipation, potential):
        tally(expr)
    generalised_loads = [0] * len(q)
    for k, load in enumerate(model.loads):
        w = _point_motion(model, load.point, q, u)
        for j, qj in enumerate(q):
            generalised_loads[j] += w.diff(qj) * model.expression(load.magnitude) * v.w[k]
    plain = {}
    for j in range(len(q)):
        plain[qd[j].diff(t)] = v.qdd[j]
        plain[qd[j]] = v.qd[j]
        plain[q[j]] = v.q[j]
    for k in range(len(u)):
        plain[ud[k]] = v.ud[k]
        plain[u[k]] = v.u[k]
    equations = []
    for j, qj in enumerate(q):
        expr = (kinetic.diff(qd[j]).diff(t) - kinetic.diff(qj) + dissipation.diff(qd[j])
                + potential.diff(qj) - generalised_loads[j])
        tally(expr)
        equations.append(expr.subs(plain))
    return _order(model, equations, v, tally)


_METHODS: dict[Method, Callable] = {
    Method.NEWTON: _newton,
    Method.LAGRANGE: _lagrange,
    Method.DEFORMATION: lambda model, tally: assemble_symbolic(model, tally),
}


def derive(model: Model, method: Method, tally=None) -> SymbolicMatrices:
    """The closed-form matrices of a model by one of the paper's three methods.

    Parameters
    ----------
    model : Model
    method : Method
    tally : callable, optional
        Called with every intermediate expression the method builds.
    """
    return _METHODS[method](model, tally or (lambda _e: None))


@dataclasses.dataclass(frozen=True)
class MethodCost:
    """What one method cost on one model.

    Parameters
    ----------
    method : Method
    model : str
    dof : int
        Number of free coordinates.
    seconds : float
        Wall time of the derivation [s] (best of the repetitions).
    operations : int
        Sum of ``sympy.count_ops`` over every intermediate expression the method built.
    """

    method: Method
    model: str
    dof: int
    seconds: float
    operations: int


def _cost(model: Model, method: Method, repeat: int) -> MethodCost:
    ops = [0]

    def tally(expr) -> None:
        ops[0] += int(sympy.count_ops(expr)) if isinstance(expr, sympy.Basic) else 0

    derive(model, method, tally)
    best = float("inf")
    for _ in range(repeat):
        start = time.perf_counter()
        derive(model, method)
        best = min(best, time.perf_counter() - start)
    return MethodCost(method, model.name, len(model.coordinates), best, ops[0])


def compare_methods(models: list[Model] | None = None, *, repeat: int = 3) -> list[MethodCost]:
    """Time and operation count of each method on each model (default: the chain ladder)."""
    if models is None:
        models = [chain_model(n) for n in (1, 2, 4, 8, 16, 32)]
    return [_cost(model, method, repeat) for model in models for method in Method]
