"""The nonlinear reference linearised symbolically about the reference pose, by sympy's
``Linearizer``; or, when the description gives its free lengths, numerically at the static
equilibrium they reach (``linearise_at``: the compiled analytic Jacobians there).

``Linearizer`` gives ``M_l x' = A x + B r`` for ``x = (q, q')`` and ``r = (u, ud, w)``; in the
paper's letters the lower rows are ``M q'' = -S q - K q' + H u + G u' + F w``. At the heights
``harness.engines.geometry`` gives (every site at its body's pitch-axis height) this must equal
the deformation method's matrices exactly: the second derivatives of the element lengths and of
the centres of mass' heights vanish there, so neither the preloads nor gravity add a stiffness.
"""

from __future__ import annotations

import dataclasses

import numpy as np
import sympy
from sympy.physics import mechanics as me

from harness.equations.deformation import assemble_symbolic
from harness.equations.matrices import LOAD_MATRIX, MATRIX_NAMES, Matrices, SymbolicMatrices
from harness.model.description import Model
from harness.nonlinear.cache import CheckedCache
from harness.nonlinear.compiled import compiled, evaluation_point
from harness.nonlinear.equations import GRAVITY_SYMBOL, derive
from harness.nonlinear.integrate import STANDARD_GRAVITY
from harness.nonlinear.statics import Statics, statics

__all__ = ["GapEntry", "linearise", "linearise_at", "linearise_symbolic", "paper_gap",
           "paper_gap_entries"]


def linearise_symbolic(model: Model) -> SymbolicMatrices:
    """M, K, S, G, H and F at the reference pose, every parameter (free lengths and ``g``
    included) a symbol."""
    equations = derive(model)
    return _LINEARISED.get((equations, model.coordinate_names, model.input_names), equations,
                           model.coordinate_names, model.input_names, owner=model.name)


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


#: How far the kept symbolic linearisation, evaluated at test constants, may be from the compiled
#: equations' own derivatives at rest, relative to each matrix's largest entry [-]. M, K and S
#: come from the analytic Jacobians (measured 1e-16 .. 7e-14, half car and tractor); G, H and F
#: from central differences in the inputs with step ``_INPUT_STEP``, whose error is the
#: round-off ``eps |F| / step`` (measured 3e-11 .. 2e-10; the truncation, ``step^2`` times the
#: forcing's third derivative in a road, is below it); other equations differ at order one.
LINEARISED_RTOL = 1e-7
#: The central differences' step in each input [m, m/s, -].
_INPUT_STEP = 1e-6


def _same_linearisation(kept: SymbolicMatrices, equations, coordinates, inputs) -> str:
    """"" if ``kept`` is, at test constants, the compiled equations' linearisation at rest:
    ``M(0)``, ``K = -dF/dq'``, ``S = -dF/dq`` (``d(M q'')/dq`` vanishes at ``q'' = 0``) and
    ``G, H, F = dF/d(u', u, w)``; else which letter differs and by how much."""
    functions, p = compiled(equations), evaluation_point(equations)["p"]
    n, m, k = len(equations.q), len(equations.u), len(equations.w)
    zero_q, zero_r = np.zeros(n), np.zeros(len(equations.inputs))

    def d_input(j: int) -> np.ndarray:
        step = np.zeros_like(zero_r)
        step[j] = _INPUT_STEP
        return ((functions.forcing(zero_q, zero_q, step, p)
                 - functions.forcing(zero_q, zero_q, -step, p)).ravel() / (2 * _INPUT_STEP))

    columns = np.column_stack([d_input(j) for j in range(len(zero_r))]) if m + k else None
    plain = {"M": functions.mass(zero_q, p),
             "K": -functions.forcing_qd(zero_q, zero_q, zero_r, p),
             "S": -functions.forcing_q(zero_q, zero_q, zero_r, p),
             "H": columns[:, :m] if m else np.zeros((n, 0)),
             "G": columns[:, m:2 * m] if m else np.zeros((n, 0)),
             "F": columns[:, 2 * m:] if k else np.zeros((n, 0))}
    values = dict(zip(equations.constants, p, strict=True))
    for letter, expected in plain.items():
        matrix = kept.matrix(letter)
        if matrix.shape != expected.shape:
            return f"its {letter} is {matrix.shape}, the equations' {expected.shape}"
        try:
            got = np.array(matrix.xreplace(values).evalf(), dtype=float).reshape(matrix.shape)
        except TypeError:
            return f"its {letter} has symbols the equations do not"
        scale = max(float(np.max(np.abs(expected), initial=0.0)), 1e-300)
        gap = float(np.max(np.abs(got - expected), initial=0.0)) / scale
        if not gap <= LINEARISED_RTOL:
            return f"its {letter} is {gap:.1e} from the compiled equations' derivative at rest"
    return ""


#: Each derivation's symbolic linearisation, checked on first reuse at test constants.
_LINEARISED: CheckedCache[SymbolicMatrices] = CheckedCache(
    "linearised", _linearised, _same_linearisation)


def linearise_at(model: Model, held: Statics) -> Matrices:
    """The exact equations' linearisation at rest in the pose ``held.pose`` [m, rad], from the
    compiled analytic Jacobians: ``M(q0)``, ``K = -dF/dq'``, ``S = -dF/dq`` (``d(M q'')/dq``
    vanishes at rest) and ``H, G, F = dF/d(u, u', w)``, all at ``q0``, roads and loads at 0.

    At a static equilibrium this is the linearisation as exactly as the symbolic one, up to
    round-off (at the described pose of a description without free lengths the two agree to
    1e-15, ``tests/nonlinear/test_free_length_statics.py``).
    """
    equations = derive(model)
    functions = compiled(equations)
    n, m = len(equations.q), len(equations.u)
    q0, zero, r = np.asarray(held.pose, dtype=float), np.zeros(len(equations.q)), \
        np.zeros(len(equations.inputs))
    p = held.constants
    columns = functions.forcing_r(q0, zero, r, p).reshape(n, len(r))
    return Matrices("nonlinear", model.coordinate_names, model.input_names,
                    parameters=model.values, loads=tuple(ld.name for ld in model.loads),
                    M=functions.mass(q0, p).reshape(n, n),
                    K=-functions.forcing_qd(q0, zero, r, p).reshape(n, n),
                    S=-functions.forcing_q(q0, zero, r, p).reshape(n, n),
                    H=columns[:, :m], G=columns[:, m:2 * m], F=columns[:, 2 * m:],
                    pose=q0)


def linearise(model: Model, *, gravity: float = STANDARD_GRAVITY) -> Matrices:
    """The numeric matrices of ``model``'s parameter set, its free lengths holding the
    reference pose against ``gravity`` [m/s^2] (source ``"nonlinear"``); with the free lengths
    given, at the equilibrium they reach (``linearise_at``, ``Matrices.pose`` set)."""
    equations = derive(model)
    held = statics(model, equations, compiled(equations), gravity)
    if model.free_lengths_given:
        return linearise_at(model, held)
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

    paper = assemble(model)
    # the symbolic gap is the one at the described pose; at the equilibrium of given free
    # lengths the reference is numeric, and so is its gap
    symbolic = None if model.free_lengths_given else paper_gap(model)
    out = []
    for name in MATRIX_NAMES:
        diff = reference.matrix(name) - paper.matrix(name)
        scale = float(np.max(np.abs(reference.matrix(name)), initial=0.0))
        columns = reference.coordinates if name in "MKS" else reference.inputs
        for i, j in zip(*np.nonzero(np.abs(diff) > GAP_RTOL * max(scale, 1e-300)),
                        strict=True):
            out.append(GapEntry(name, reference.coordinates[i], columns[j], float(diff[i, j]),
                                abs(float(diff[i, j])) / scale,
                                str(symbolic[name][i, j]) if symbolic is not None
                                else "(numeric: at the equilibrium of the given free lengths)"))
    return tuple(out)
