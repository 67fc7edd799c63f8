"""The equations of ``equations.derive`` compiled to numpy, with their analytic Jacobians.

``sympy.lambdify`` (with common subexpressions eliminated) turns each symbolic matrix into a
function of plain arrays: coordinates ``q`` [m, rad], rates ``qd`` [m/s, rad/s], inputs
``r = (u, ud, w)`` [m, m/s, -] and constants ``p = (parameters, free lengths, g)`` [SI]. The
Jacobian of the state derivative follows from them without differentiating numerically:
``d(M^-1 F)/dq = M^-1 (dF/dq - d(M a)/dq)`` at ``a = M^-1 F``.
"""

from __future__ import annotations

import dataclasses
from collections.abc import Callable

import numpy as np
import sympy

from harness.nonlinear.cache import CheckedCache
from harness.nonlinear.equations import Equations

__all__ = ["COMPILED_RTOL", "Compiled", "compiled", "evaluation_point"]

#: How far the compiled mass matrix and forcing may be from the symbolic ones evaluated by
#: substitution, relative to their largest entry [-]: the same expressions in double precision,
#: one with common subexpressions eliminated, differ by round-off (measured: 0 .. 2e-15 on
#: the half car and the tractor); a value from other equations differs at order one.
COMPILED_RTOL = 1e-10


@dataclasses.dataclass(frozen=True)
class Compiled:
    """Numeric functions of one description's equations (argument order in the docstring
    of the module); each returns a float array."""

    mass: Callable[..., np.ndarray]
    forcing: Callable[..., np.ndarray]
    forcing_q: Callable[..., np.ndarray]
    forcing_qd: Callable[..., np.ndarray]
    forcing_r: Callable[..., np.ndarray]
    mass_times_q: Callable[..., np.ndarray]
    lengths: Callable[..., np.ndarray]
    lengths_q: Callable[..., np.ndarray]
    lengths_u: Callable[..., np.ndarray]


def _plain(equations: Equations):
    """Plain symbols for the dynamic ones, and the map from the latter (rates first, so that
    ``q'`` is not replaced inside as ``q``)."""
    def make(prefix: str, k: int) -> tuple[sympy.Symbol, ...]:
        return tuple(sympy.Dummy(f"{prefix}{j}") for j in range(k))
    n = len(equations.q)
    q, qd = make("q", n), make("qd", n)
    r = make("r", len(equations.inputs))
    replace = dict(zip(equations.qd, qd, strict=True))
    replace.update(zip(equations.q, q, strict=True))
    replace.update(zip(equations.inputs, r, strict=True))
    return q, qd, r, replace


def compiled(equations: Equations) -> Compiled:
    """``equations`` compiled, once per derivation (``derive`` keeps the same object); on
    the first reuse, checked at one state against the symbolic equations evaluated by
    substitution (``cache.CheckedCache``)."""
    return _COMPILED.get(equations, equations, owner=equations.model)


def _compile(equations: Equations) -> Compiled:
    q, qd, r, replace = _plain(equations)
    p = equations.constants
    mass = equations.mass_matrix.xreplace(replace)
    forcing = equations.forcing.xreplace(replace)
    lengths = sympy.Matrix(equations.lengths).xreplace(replace)
    a = tuple(sympy.Dummy(f"a{j}") for j in range(len(q)))
    n_u = len(equations.u)

    def fn(args, expr) -> Callable[..., np.ndarray]:
        f = sympy.lambdify(args, expr, modules="numpy", cse=True)
        return lambda *values: np.asarray(f(*values), dtype=float)

    qv = sympy.Matrix(q)
    return Compiled(
        mass=fn([q, p], mass),
        forcing=fn([q, qd, r, p], forcing.reshape(len(q), 1)),
        forcing_q=fn([q, qd, r, p], forcing.jacobian(qv)),
        forcing_qd=fn([q, qd, r, p], forcing.jacobian(sympy.Matrix(qd))),
        forcing_r=fn([q, qd, r, p], forcing.jacobian(sympy.Matrix(r))
                     if r else sympy.zeros(len(q), 0)),
        mass_times_q=fn([q, a, p], (mass * sympy.Matrix(a)).jacobian(qv)),
        lengths=fn([q, r[:n_u], p], lengths),
        lengths_q=fn([q, r[:n_u], p], lengths.jacobian(qv)),
        lengths_u=fn([q, r[:n_u], p], lengths.jacobian(sympy.Matrix(r[:n_u]))
                     if n_u else sympy.zeros(len(equations.lengths), 0)),
    )


def evaluation_point(equations: Equations) -> dict:
    """A state away from rest and positive constants (seed fixed): where a compiled function
    of other equations would give other numbers."""
    rng = np.random.default_rng(20261223)
    n, m = len(equations.q), len(equations.inputs)
    return {"q": rng.uniform(-0.05, 0.05, n), "qd": rng.uniform(-0.5, 0.5, n),
            "r": rng.uniform(-0.02, 0.02, m),
            "p": rng.uniform(1.0, 2.0, len(equations.constants))}


def _same_compiled(kept: Compiled, equations: Equations) -> str:
    """"" if ``kept`` gives, at ``evaluation_point``, the mass matrix and forcing that
    substituting the same numbers into ``equations`` gives, else which differs and by how
    much."""
    at = evaluation_point(equations)
    values = dict(zip(equations.qd, at["qd"], strict=True))
    values.update(zip(equations.q, at["q"], strict=True))
    values.update(zip(equations.inputs, at["r"], strict=True))
    values.update(zip(equations.constants, at["p"], strict=True))
    for name, symbolic, numeric in (
            ("mass matrix", equations.mass_matrix, kept.mass(at["q"], at["p"])),
            ("forcing", equations.forcing,
             kept.forcing(at["q"], at["qd"], at["r"], at["p"]))):
        plain = np.array(symbolic.xreplace(values).evalf(), dtype=float).reshape(numeric.shape)
        gap = float(np.max(np.abs(numeric - plain)) / max(np.max(np.abs(plain)), 1e-300))
        if not gap <= COMPILED_RTOL:
            return f"its {name} is {gap:.1e} from the symbolic one's at a test state"
    return ""


#: Each derivation's compiled functions, checked on first reuse at one state.
_COMPILED: CheckedCache[Compiled] = CheckedCache("compiled", _compile, _same_compiled)
