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
from functools import lru_cache

import numpy as np
import sympy

from harness.nonlinear.equations import Equations

__all__ = ["Compiled", "compiled"]


@dataclasses.dataclass(frozen=True)
class Compiled:
    """Numeric functions of one description's equations (argument order in the docstring
    of the module); each returns a float array."""

    mass: Callable[..., np.ndarray]
    forcing: Callable[..., np.ndarray]
    forcing_q: Callable[..., np.ndarray]
    forcing_qd: Callable[..., np.ndarray]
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


@lru_cache(maxsize=16)  # as many as derive keeps
def compiled(equations: Equations) -> Compiled:
    """Compile ``equations`` (once per derivation: ``derive`` keeps the same object)."""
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
        mass_times_q=fn([q, a, p], (mass * sympy.Matrix(a)).jacobian(qv)),
        lengths=fn([q, r[:n_u], p], lengths),
        lengths_q=fn([q, r[:n_u], p], lengths.jacobian(qv)),
        lengths_u=fn([q, r[:n_u], p], lengths.jacobian(sympy.Matrix(r[:n_u]))
                     if n_u else sympy.zeros(len(equations.lengths), 0)),
    )
