"""The generalised deformation method (Ferenczi 1975, section 3), over any model description.

Every mass is fixed at the origin of its coordinate (the rest state). One coordinate at a time
is released, given a unit state and fixed again; the forces then acting at the fixations are,
with the right sign, one column of a matrix:

=========================================  ==========================
unit state                                  column of
=========================================  ==========================
displacement ``q_j = -1`` (negative sense)  ``S`` (stiffness)
velocity ``q_j' = -1``                      ``K`` (damping)
acceleration ``q_j'' = -1`` (kinetic load)  ``M`` (inertia)
input displacement ``u_k = +1``             ``H`` (right-hand side)
input velocity ``u_k' = +1``                ``G`` (right-hand side)
unit time history ``w_l = +1`` of a load    ``F`` with ``f(t) = F w(t)``
=========================================  ==========================

The negative unit state for the free coordinates is the paper's choice: the forces the elements
then exert on the fixed masses are the matrix entries themselves (``Q = -S q``, so
``Q(-e_j) = S e_j``). For the inputs, which stand on the right-hand side, the unit is positive.

One code path serves two backends: ``Backend.NUMERIC`` evaluates every parameter as a float
(numpy float64 result), ``Backend.SYMBOLIC`` as a sympy symbol (sympy matrices: the paper's
closed form).
"""

from __future__ import annotations

import dataclasses
import enum
from collections.abc import Callable, Mapping

import numpy as np
import sympy

from harness.equations.matrices import (
    LOAD_MATRIX,
    MATRIX_NAMES,
    Matrices,
    SymbolicMatrices,
    singular_inertia,
)
from harness.errors import BadInput
from harness.model.description import BodyKind, Model, Motion
from harness.model.kinematics import body_point_motion

__all__ = [
    "Backend",
    "UnitState",
    "assemble",
    "assemble_symbolic",
    "check_inertia",
    "check_rest_position",
    "fixation_forces",
    "load_matrix",
]

#: Relative size below which a singular value of S counts as zero: S is then singular, and
#: the model has no rest position. Far above float64 round-off (1e-16 * condition of S for
#: the zoo's well-posed models stays below 1e-10), far below any real stiffness ratio.
SINGULAR_STIFFNESS_RTOL = 1e-12


class Backend(enum.Enum):
    """How parameters are represented while assembling."""

    NUMERIC = "numeric"
    SYMBOLIC = "symbolic"


@dataclasses.dataclass(frozen=True)
class UnitState:
    """A state of the fixed system: coordinates, their rates and the inputs [SI].

    Each field maps an index (into the model's coordinates, inputs or loads) to a value; what
    is not named is zero (fixed at its origin).
    """

    q: Mapping[int, float] = dataclasses.field(default_factory=dict)
    qd: Mapping[int, float] = dataclasses.field(default_factory=dict)
    qdd: Mapping[int, float] = dataclasses.field(default_factory=dict)
    u: Mapping[int, float] = dataclasses.field(default_factory=dict)
    ud: Mapping[int, float] = dataclasses.field(default_factory=dict)
    load: Mapping[int, float] = dataclasses.field(default_factory=dict)


Tally = Callable[[object], None]


def _ignore(_expr: object) -> None:
    return None


class _Kinematics:
    """Influence coefficients: how much each point moves per unit of each coordinate/input."""

    def __init__(self, model: Model, values: Mapping[str, object]) -> None:
        self.model = model
        self.values = values
        self.input_index = {i.name: k for k, i in enumerate(model.inputs)}
        self._cache: dict[str, object] = {}

    def offset(self, text: str):
        """An expression of the model evaluated with the backend's values (cached)."""
        if text not in self._cache:
            self._cache[text] = self.model.evaluate(text, self.values)
        return self._cache[text]

    def coordinates_of(self, body_name: str) -> list[int]:
        """Indices of the coordinates that move a body (heave, and pitch if rigid)."""
        return [j for motion in Motion
                if (j := self.model.coordinate_index(body_name, motion)) is not None]

    def point_motion(self, point_name: str, state: UnitState, field: str, input_field: str):
        """Vertical displacement (or its rate or acceleration) of a point in a unit state."""
        point = self.model.point(point_name)
        if point.input is not None:
            return getattr(state, input_field).get(self.input_index[point.input], 0)
        return self.body_motion(point.body, self.offset(point.x), getattr(state, field))

    def body_motion(self, body_name: str, x, coordinates: Mapping[int, float]):
        """Vertical motion of the point at offset ``x`` [m] of a body: heave + x * pitch."""
        return body_point_motion(self.model, body_name, x, lambda j: coordinates.get(j, 0))

    def coordinate_share(self, body_name: str, x, j: int):
        """How much the point at offset ``x`` of a body moves per unit of coordinate ``j``."""
        return self.body_motion(body_name, x, {j: 1})


def fixation_forces(model: Model, state: UnitState, values: Mapping[str, object],
                    tally: Tally = _ignore, kinematics: _Kinematics | None = None) -> list:
    """The generalised forces at the fixations of every free coordinate in a unit state.

    Element deformations, element forces, then the forces on the fixed masses: from the
    springs and dampers, from the inertia of accelerated masses (the kinetic load,
    d'Alembert's ``-m a``) and from applied loads.

    Parameters
    ----------
    model : Model
    state : UnitState
    values : mapping of str to float or sympy.Symbol
        Parameter values (numeric backend) or symbols (symbolic backend).
    tally : callable, optional
        Called with every intermediate quantity (for the method-cost comparison).

    Returns
    -------
    list, length n
        Force [N] or moment [N m] at the fixation of each coordinate, in coordinate order.
    """
    kin = kinematics or _Kinematics(model, values)
    n = len(model.coordinates)
    forces = [0] * n
    for element in model.elements:
        deformation = (kin.point_motion(element.b, state, "q", "u")
                       - kin.point_motion(element.a, state, "q", "u"))
        rate = (kin.point_motion(element.b, state, "qd", "ud")
                - kin.point_motion(element.a, state, "qd", "ud"))
        if deformation == 0 and rate == 0:
            continue  # only the elements attached to the released mass deform
        tension = 0
        if element.stiffness is not None:
            tension += kin.offset(element.stiffness) * deformation
        if element.damping is not None:
            tension += kin.offset(element.damping) * rate
        tally(deformation)
        tally(rate)
        tally(tension)
        # A stretched element pulls its end b down and its end a up.
        for end, sign in ((element.b, -1), (element.a, +1)):
            _distribute(kin, end, sign * tension, forces, tally)
    for body in model.bodies:
        _kinetic_load(kin, body, state, values, forces, tally)
    for l_index, load in enumerate(model.loads):
        w = state.load.get(l_index, 0)
        if w:
            _distribute(kin, load.point, kin.offset(load.magnitude) * w, forces, tally)
    return forces


def _distribute(kin: _Kinematics, point_name: str, force, forces: list, tally: Tally) -> None:
    """Add a vertical force at a point to the fixation force of every coordinate it moves."""
    point = kin.model.point(point_name)
    if point.body is None:
        return  # an input point is held by the road, not by a fixation of ours
    _distribute_body(kin, point.body, kin.offset(point.x), force, forces, tally)


def _kinetic_load(kin: _Kinematics, body, state: UnitState, values, forces: list,
                  tally: Tally) -> None:
    """Add the d'Alembert inertia force (and moment) of an accelerated body."""
    if not state.qdd:
        return
    mass = kin.offset(body.mass)
    cg = kin.offset(body.cg)
    acceleration = kin.body_motion(body.name, cg, state.qdd)
    if acceleration != 0:
        _distribute_body(kin, body.name, cg, -mass * acceleration, forces, tally)
    if body.kind is BodyKind.RIGID:
        j_pitch = kin.model.coordinate_index(body.name, Motion.PITCH)
        alpha = state.qdd.get(j_pitch, 0)
        if alpha != 0:
            moment = -kin.offset(body.inertia) * alpha
            forces[j_pitch] += moment
            tally(moment)


def _distribute_body(kin: _Kinematics, body_name: str, x, force, forces, tally) -> None:
    """Add a vertical force at offset ``x`` [m] of a body to its coordinates' fixations."""
    for j in kin.coordinates_of(body_name):
        share = kin.coordinate_share(body_name, x, j)
        if share != 0:
            forces[j] += share * force
            tally(share * force)


def _columns(model: Model, values, tally: Tally) -> dict[str, list[list]]:
    """All columns of M, K, S, G, H, F, one unit state after another."""
    n, m, nl = len(model.coordinates), len(model.inputs), len(model.loads)
    unit_states = {
        "S": [UnitState(q={j: -1}) for j in range(n)],
        "K": [UnitState(qd={j: -1}) for j in range(n)],
        "M": [UnitState(qdd={j: -1}) for j in range(n)],
        "H": [UnitState(u={k: +1}) for k in range(m)],
        "G": [UnitState(ud={k: +1}) for k in range(m)],
        "F": [UnitState(load={k: +1}) for k in range(nl)],
    }
    kin = _Kinematics(model, values)
    return {name: [fixation_forces(model, s, values, tally, kin) for s in states]
            for name, states in unit_states.items()}


def assemble(model: Model) -> Matrices:
    """Assemble M, K, S, G, H numerically (float64) by the deformation method.

    F, the load matrix, comes with them (``Matrices.loads``, ``Matrices.F``).

    Raises
    ------
    BadInput
        If M is singular to working precision, or S is singular: the model has no rest
        position (the message names the free coordinates).
    """
    columns = _columns(model, model.values, _ignore)
    n, m = len(model.coordinates), len(model.inputs)
    arrays = {name: _from_columns(columns[name], n, m if name in "GH" else n)
              for name in MATRIX_NAMES}
    check_inertia(model, arrays["M"])
    check_rest_position(model, arrays["S"])
    return Matrices("deformation", model.coordinate_names, model.input_names,
                    parameters=model.values, loads=tuple(ld.name for ld in model.loads),
                    F=_from_columns(columns[LOAD_MATRIX], n, len(model.loads)), **arrays)


def load_matrix(model: Model) -> np.ndarray:
    """F, shape (n, n_loads): generalised forces [N, N m] of each load's magnitude, ``f = F w``."""
    columns = _columns(model, model.values, _ignore)["F"]
    return _from_columns(columns, len(model.coordinates), len(model.loads))


def assemble_symbolic(model: Model, tally: Tally = _ignore) -> SymbolicMatrices:
    """Assemble the matrices in closed form: every parameter a sympy symbol."""
    columns = _columns(model, model.symbols, tally)
    n, m, nl = len(model.coordinates), len(model.inputs), len(model.loads)

    def matrix(cols, ncols):
        return sympy.Matrix(n, ncols, lambda i, j: sympy.expand(cols[j][i]))

    return SymbolicMatrices(
        model.coordinate_names, model.input_names,
        M=matrix(columns["M"], n), K=matrix(columns["K"], n), S=matrix(columns["S"], n),
        G=matrix(columns["G"], m), H=matrix(columns["H"], m), F=matrix(columns["F"], nl))


def _from_columns(columns: list[list], nrows: int, ncols: int) -> np.ndarray:
    out = np.zeros((nrows, ncols))
    for j, column in enumerate(columns):
        out[:, j] = [float(v) for v in column]
    return out


def check_rest_position(model: Model, stiffness: np.ndarray) -> None:
    """Raise ``BadInput`` naming the free coordinates if the stiffness matrix is singular."""
    _, sigma, vt = np.linalg.svd(stiffness)
    if sigma[-1] > SINGULAR_STIFFNESS_RTOL * max(sigma[0], np.finfo(float).tiny):
        return
    mode = vt[-1]
    free = [c.name for c, v in zip(model.coordinates, mode, strict=True)
            if abs(v) > 0.1 * np.abs(mode).max()]
    raise BadInput(f"{model.origin}: the stiffness matrix S is singular, so there is no rest "
                   f"position: {', '.join(free)} can move without deforming any spring")


def check_inertia(model: Model, inertia: np.ndarray) -> None:
    """Raise ``BadInput`` naming the coordinate if the inertia matrix is near singular."""
    problem = singular_inertia(model.coordinate_names, inertia)
    if problem:
        raise BadInput(f"{model.origin}: {problem}")
