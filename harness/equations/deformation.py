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
import scipy.linalg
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
#: Safety factor on LAPACK's condition estimate before the SVD is skipped (see
#: ``_clearly_regular``): the estimate is within a factor 3 in practice, 10 leaves a margin.
CONDITION_ESTIMATE_MARGIN = 10.0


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
    """Influence coefficients: how much each point moves per unit of each coordinate/input.

    It also knows which elements each coordinate and input moves (the incidence), so that a
    unit state visits only the elements attached to what it releases: the paper's argument for
    the method, and what keeps the assembly linear in the number of elements.
    """

    def __init__(self, model: Model, values: Mapping[str, object]) -> None:
        self.model = model
        self.values = values
        self.input_index = {i.name: k for k, i in enumerate(model.inputs)}
        self.body_index = {b.name: i for i, b in enumerate(model.bodies)}
        self._cache: dict[str, object] = {}
        self._numeric = all(isinstance(v, float | int) for v in values.values())
        self.attached = self._incidence()

    def _incidence(self) -> dict[tuple[str, int], tuple[int, ...]]:
        """Element indices attached to each coordinate (``("q", j)``) and input (``("u", k)``)."""
        out: dict[tuple[str, int], set[int]] = {}
        for index, element in enumerate(self.model.elements):
            for end in (element.a, element.b):
                point = self.model.point(end)
                keys = ([("u", self.input_index[point.input])] if point.input is not None
                        else [("q", j) for j in self.coordinates_of(point.body)])
                for key in keys:
                    out.setdefault(key, set()).add(index)
        return {key: tuple(sorted(v)) for key, v in out.items()}

    def elements_moved_by(self, state: UnitState) -> list[int]:
        """Indices of the elements a unit state can deform, in model order."""
        keys = [("q", j) for j in (*state.q, *state.qd)] + [("u", k)
                                                             for k in (*state.u, *state.ud)]
        return sorted(set().union(*(self.attached.get(key, ()) for key in keys)))

    def bodies_accelerated(self, state: UnitState) -> list:
        """The bodies a unit state accelerates, in model order."""
        names = {self.model.coordinates[j].body for j in state.qdd}
        return sorted((self.model.body(name) for name in names),
                      key=lambda body: self.body_index[body.name])

    def offset(self, text: str):
        """An expression of the model evaluated with the backend's values (cached)."""
        if text not in self._cache:
            parsed = self.model.parsed(text)
            self._cache[text] = (parsed.value(self.values) if self._numeric
                                 else parsed.sympy(self.values))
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
    d'Alembert's ``-m a``) and from applied loads. Only the elements attached to what the
    state releases are visited: the others do not deform.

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
    forces = _fixation_forces(kinematics or _Kinematics(model, values), state, tally)
    return [forces.get(j, 0) for j in range(len(model.coordinates))]


def _fixation_forces(kin: _Kinematics, state: UnitState, tally: Tally) -> dict[int, object]:
    """``fixation_forces`` as a sparse column: coordinate index -> force."""
    forces: dict[int, object] = {}
    for index in kin.elements_moved_by(state):
        element = kin.model.elements[index]
        deformation = (kin.point_motion(element.b, state, "q", "u")
                       - kin.point_motion(element.a, state, "q", "u"))
        rate = (kin.point_motion(element.b, state, "qd", "ud")
                - kin.point_motion(element.a, state, "qd", "ud"))
        if deformation == 0 and rate == 0:
            continue  # attached where the released coordinate does not move it (x = 0)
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
    for body in kin.bodies_accelerated(state):
        _kinetic_load(kin, body, state, forces, tally)
    for l_index, w in state.load.items():
        if w:
            load = kin.model.loads[l_index]
            _distribute(kin, load.point, kin.offset(load.magnitude) * w, forces, tally)
    return forces


def _add(forces: dict[int, object], j: int, value) -> None:
    forces[j] = forces.get(j, 0) + value


def _distribute(kin: _Kinematics, point_name: str, force, forces: dict, tally: Tally) -> None:
    """Add a vertical force at a point to the fixation force of every coordinate it moves."""
    point = kin.model.point(point_name)
    if point.body is None:
        return  # an input point is held by the road, not by a fixation of ours
    _distribute_body(kin, point.body, kin.offset(point.x), force, forces, tally)


def _kinetic_load(kin: _Kinematics, body, state: UnitState, forces: dict,
                  tally: Tally) -> None:
    """Add the d'Alembert inertia force (and moment) of an accelerated body."""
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
            _add(forces, j_pitch, moment)
            tally(moment)


def _distribute_body(kin: _Kinematics, body_name: str, x, force, forces: dict, tally) -> None:
    """Add a vertical force at offset ``x`` [m] of a body to its coordinates' fixations."""
    for j in kin.coordinates_of(body_name):
        share = kin.coordinate_share(body_name, x, j)
        if share != 0:
            _add(forces, j, share * force)
            tally(share * force)


def _columns(model: Model, values, tally: Tally) -> dict[str, list[dict[int, object]]]:
    """All columns of M, K, S, G, H, F (sparse), one unit state after another."""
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
    return {name: [_fixation_forces(kin, s, tally) for s in states]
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
        return sympy.Matrix(n, ncols, lambda i, j: sympy.expand(cols[j].get(i, 0)))

    return SymbolicMatrices(
        model.coordinate_names, model.input_names,
        M=matrix(columns["M"], n), K=matrix(columns["K"], n), S=matrix(columns["S"], n),
        G=matrix(columns["G"], m), H=matrix(columns["H"], m), F=matrix(columns["F"], nl))


def _from_columns(columns: list[dict[int, object]], nrows: int, ncols: int) -> np.ndarray:
    out = np.zeros((nrows, ncols))
    for j, column in enumerate(columns):
        for i, value in column.items():
            out[i, j] = float(value)
    return out


def check_rest_position(model: Model, stiffness: np.ndarray) -> None:
    """Raise ``BadInput`` naming the free coordinates if the stiffness matrix is singular.

    Singular means ``sigma_min <= SINGULAR_STIFFNESS_RTOL * sigma_max``. A Cholesky factor and
    LAPACK's condition estimate settle the clear cases in a sixth of a matrix product; only a
    matrix that is not clearly regular pays for the singular value decomposition, which decides
    and names the coordinates that move freely.
    """
    if _clearly_regular(stiffness):
        return
    _, sigma, vt = np.linalg.svd(stiffness)
    if sigma[-1] > SINGULAR_STIFFNESS_RTOL * max(sigma[0], np.finfo(float).tiny):
        return
    mode = vt[-1]
    free = [c.name for c, v in zip(model.coordinates, mode, strict=True)
            if abs(v) > 0.1 * np.abs(mode).max()]
    raise BadInput(f"{model.origin}: the stiffness matrix S is singular, so there is no rest "
                   f"position: {', '.join(free)} can move without deforming any spring")


def _clearly_regular(stiffness: np.ndarray) -> bool:
    """Whether S is positive definite with its condition clearly below the singular bound.

    For a symmetric matrix ``||A||_2 <= sqrt(||A||_1 ||A||_inf) = ||A||_1``, for S and its
    inverse alike, so ``cond_2 <= cond_1``; LAPACK's 1-norm estimate (``dpocon``) is within a
    factor 3 of the truth in practice (Higham, Accuracy and Stability of Numerical Algorithms,
    2002, sec. 15.3): ``CONDITION_ESTIMATE_MARGIN`` covers it. A stiffness matrix that is not
    symmetric (or not positive definite) is never clearly regular.
    """
    if (not stiffness.size or not np.isfinite(stiffness).all()
            or not np.array_equal(stiffness, stiffness.T)):
        return False
    factor, info = scipy.linalg.lapack.dpotrf(stiffness)
    if info != 0:
        return False
    rcond, info = scipy.linalg.lapack.dpocon(factor, float(np.abs(stiffness).sum(axis=0).max()))
    return info == 0 and rcond > CONDITION_ESTIMATE_MARGIN * SINGULAR_STIFFNESS_RTOL


def check_inertia(model: Model, inertia: np.ndarray) -> None:
    """Raise ``BadInput`` naming the coordinate if the inertia matrix is near singular.

    The kinetic load of a body acts on its own coordinates only, so M is block diagonal by
    body and its eigenvalues are those of the blocks (at most 2 x 2): O(n), exact.
    """
    blocks = [[j for motion in Motion if (j := model.coordinate_index(body.name, motion))
               is not None] for body in model.bodies]
    problem = singular_inertia(model.coordinate_names, inertia, blocks=blocks)
    if problem:
        raise BadInput(f"{model.origin}: {problem}")
