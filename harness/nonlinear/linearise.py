"""The nonlinear reference linearised symbolically about the reference pose, by sympy's
``Linearizer``.

``Linearizer`` gives ``M_l x' = A x + B r`` for ``x = (q, q')`` and ``r = (u, ud, w)``; in the
paper's letters the lower rows are ``M q'' = -S q - K q' + H u + G u' + F w``. At the heights
``harness.engines.geometry`` gives (every site at its body's pitch-axis height) this must equal
the deformation method's matrices exactly: the second derivatives of the element lengths and of
the centres of mass' heights vanish there, so neither the preloads nor gravity add a stiffness.
"""

from __future__ import annotations

import numpy as np
import sympy

from harness.equations.deformation import assemble_symbolic
from harness.equations.matrices import LOAD_MATRIX, MATRIX_NAMES, Matrices, SymbolicMatrices
from harness.model.description import Model
from harness.nonlinear.compiled import compiled
from harness.nonlinear.equations import GRAVITY_SYMBOL, derive
from harness.nonlinear.integrate import STANDARD_GRAVITY
from harness.nonlinear.statics import statics

__all__ = ["linearise", "linearise_symbolic", "paper_gap"]


def linearise_symbolic(model: Model) -> SymbolicMatrices:
    """M, K, S, G, H and F at the reference pose, every parameter (free lengths and ``g``
    included) a symbol."""
    equations = derive(model)
    n = len(equations.q)
    linearizer = equations.method.to_linearizer(q_ind=list(equations.q),
                                                qd_ind=list(equations.qd))
    at_rest = dict.fromkeys((*equations.q, *equations.qd, *equations.inputs), 0)
    _, a, b = linearizer.linearize(op_point=at_rest, A_and_B=False, simplify=False)
    column = {symbol: j for j, symbol in enumerate(linearizer.r)}

    def inputs(symbols) -> sympy.Matrix:
        out = sympy.zeros(n, len(symbols))
        for k, symbol in enumerate(symbols):
            if symbol in column:  # an input no force depends on has no column
                out[:, k] = b[n:, column[symbol]]
        return out

    def tidy(matrix: sympy.Matrix) -> sympy.Matrix:
        return matrix.applyfunc(sympy.nsimplify).applyfunc(sympy.simplify)

    return SymbolicMatrices(
        model.coordinate_names, model.input_names,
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
    return {name: (reference.matrix(name) - paper.matrix(name)).applyfunc(sympy.simplify)
            for name in (*MATRIX_NAMES, LOAD_MATRIX)}
