"""The nonlinear reference linearised symbolically about the reference pose, by sympy's
``Linearizer``.

``Linearizer`` gives ``M_l x' = A x + B r`` for ``x = (q, q')`` and ``r = (u, ud, w)``; in the
paper's letters the lower rows are ``M q'' = -S q - K q' + H u + G u' + F w``. At the heights
``harness.engines.geometry`` gives (every site at its body's pitch-axis height) this must equal
the deformation method's matrices exactly: the second derivatives of the element lengths and of
the centres of mass' heights vanish there, so neither the preloads nor gravity add a stiffness.
"""

from __future__ import annotations

import dataclasses
from functools import lru_cache

import numpy as np
import sympy
from sympy.physics import mechanics as me

from harness.equations.deformation import assemble_symbolic
from harness.equations.matrices import LOAD_MATRIX, MATRIX_NAMES, Matrices, SymbolicMatrices
from harness.model.description import Model
from harness.nonlinear.compiled import compiled
from harness.nonlinear.equations import GRAVITY_SYMBOL, derive
from harness.nonlinear.integrate import STANDARD_GRAVITY
from harness.nonlinear.statics import statics

__all__ = ["GapEntry", "linearise", "linearise_symbolic", "paper_gap", "paper_gap_entries"]


def linearise_symbolic(model: Model) -> SymbolicMatrices:
    """M, K, S, G, H and F at the reference pose, every parameter (free lengths and ``g``
    included) a symbol."""
    return _linearised(derive(model), model.coordinate_names, model.input_names)


@lru_cache(maxsize=16)  # as many as derive keeps: one per derivation, which is immutable
def _linearised(equations, coordinates: tuple[str, ...],
                inputs: tuple[str, ...]) -> SymbolicMatrices:
    n = len(equations.q)
    linearizer = equations.method.to_linearizer(q_ind=list(equations.q),
                                                qd_ind=list(equations.qd))
    # at rest: the accelerations too, for M(q) q'' linearised leaves dM/dq q'' (a centre of
    # mass off the pitch axis couples heave and pitch through sin(theta))
    accelerations = tuple(q.diff(me.dynamicsymbols._t, 2) for q in equations.q)
    at_rest = dict.fromkeys((*equations.q, *equations.qd, *accelerations, *equations.inputs), 0)
    _, a, b = linearizer.linearize(op_point=at_rest, A_and_B=False, simplify=False)
    column = {symbol: j for j, symbol in enumerate(linearizer.r)}

    def inputs(symbols) -> sympy.Matrix:
        out = sympy.zeros(n, len(symbols))
        for k, symbol in enumerate(symbols):
            if symbol in column:  # an input no force depends on has no column
                out[:, k] = b[n:, column[symbol]]
        return out

    def tidy(matrix: sympy.Matrix) -> sympy.Matrix:
        # at rest every entry is a polynomial in the parameters (lengths numbers, no angles
        # left), so expanding its rationalised form is its canonical form
        return matrix.applyfunc(lambda e: sympy.expand(sympy.nsimplify(e)))

    return SymbolicMatrices(
        coordinates, inputs,
        M=tidy(equations.mass_matrix.xreplace(at_rest)), K=tidy(-a[n:, n:]),
        S=tidy(-a[n:, :n]), G=tidy(inputs(equations.ud)), H=tidy(inputs(equations.u)),
        F=tidy(inputs(equations.w)))


def linearise(model: Model, *, gravity: float = STANDARD_GRAVITY) -> Matrices:
    """The numeric matrices of ``model``'s parameter set, its free lengths holding the
    reference pose against ``gravity`` [m/s^2] (source ``"nonlinear"``)."""
    equations = derive(model)
    held = statics(model, equations, compiled(equations), gravity)
    values = dict(zip(equations.constants, held.constants, strict=True))
    values[GRAVITY_SYMBOL] = gravity
    closed = linearise_symbolic(model)

    def numeric(matrix: sympy.Matrix) -> np.ndarray:
        return np.array(matrix.xreplace(values).evalf(), dtype=float).reshape(matrix.shape)

    return Matrices("nonlinear", model.coordinate_names, model.input_names,
                    parameters=model.values, loads=tuple(ld.name for ld in model.loads),
                    **{name: numeric(closed.matrix(name))
                       for name in (*MATRIX_NAMES, LOAD_MATRIX)})


def paper_gap(model: Model) -> dict[str, sympy.Matrix]:
    """How far the deformation method is from the reference's linearisation, term by term:
    ``reference - deformation`` per letter, simplified (all zero at the paper's heights)."""
    reference, paper = linearise_symbolic(model), assemble_symbolic(model)
    return {name: (reference.matrix(name) - paper.matrix(name)).applyfunc(sympy.expand)
            for name in (*MATRIX_NAMES, LOAD_MATRIX)}


@dataclasses.dataclass(frozen=True)
class GapEntry:
    """One entry where the deformation method differs from the exact linearisation.

    Parameters
    ----------
    matrix : str
        The letter.
    row, column : str
        The coordinate (and input, for G and H) names.
    value : float
        ``reference - deformation`` [the matrix's unit].
    relative : float
        ``|value|`` over the largest entry of the reference's matrix [-].
    term : str
        The symbolic difference (free lengths ``L0_<element>`` and ``g`` as symbols).
    """

    matrix: str
    row: str
    column: str
    value: float
    relative: float
    term: str

    def to_json(self) -> dict:
        return dataclasses.asdict(self)


#: An entry counts as a gap above this share of its matrix's largest entry [-]: the exact
#: linearisation is symbolic, evaluated in float, so an equal entry differs by round-off only.
GAP_RTOL = 1e-12


def paper_gap_entries(model: Model, reference: Matrices) -> tuple[GapEntry, ...]:
    """The entries of ``paper_gap`` that are not zero at ``reference``'s values, term by term
    (``reference`` the exact linearisation, ``linearise(model)``)."""
    from harness.equations.deformation import assemble

    paper, symbolic = assemble(model), paper_gap(model)
    out = []
    for name in MATRIX_NAMES:
        diff = reference.matrix(name) - paper.matrix(name)
        scale = float(np.max(np.abs(reference.matrix(name)), initial=0.0))
        columns = reference.coordinates if name in "MKS" else reference.inputs
        for i, j in zip(*np.nonzero(np.abs(diff) > GAP_RTOL * max(scale, 1e-300)),
                        strict=True):
            out.append(GapEntry(name, reference.coordinates[i], columns[j], float(diff[i, j]),
                                abs(float(diff[i, j])) / scale,
                                str(symbolic[name][i, j])))
    return tuple(out)
