"""Free lengths that make the described pose the static equilibrium of the exact equations.

At the reference pose (every coordinate and input 0, at rest) the elements' tensions ``T``
[N] must balance gravity's generalised force ``Q_g``: ``J^T T = Q_g`` with ``J = dL/dq`` the
elements' length Jacobian. A vehicle with more springs than coordinates has many such ``T``;
the one taken is the structure's own, the tensions springs of stiffness ``C`` take when loaded
from unstressed at that pose, ``T = C J (J^T C J)^-1 Q_g`` (the same as Exudyn's static
solve; MuJoCo's compiler takes the least-norm ``T``, equal to it when the vehicle is statically
determinate, as every shipped vehicle but ``three_axle`` is). Each free length is then
``L0 = L - T / c``; dampers carry no static force.
"""

from __future__ import annotations

import dataclasses

import numpy as np

from harness.errors import BadInput
from harness.model.description import Model
from harness.nonlinear.compiled import Compiled
from harness.nonlinear.equations import Equations

__all__ = ["STATICS_RTOL", "Statics", "statics"]

#: The generalised force left at the reference pose, relative to gravity's [-]: the solve is
#: exact up to round-off of weight-sized sums and of ``cond(J^T C J)`` (below 1e4 for the zoo),
#: so 1e-10 leaves two orders of margin and catches a wrong tension at once.
STATICS_RTOL = 1e-10


@dataclasses.dataclass(frozen=True)
class Statics:
    """The reference pose's statics of one parameter set.

    Parameters
    ----------
    lengths : ndarray, shape (n_elements,)
        Each element's length at the reference pose [m].
    tensions : ndarray, shape (n_elements,)
        Its static tension [N] (negative: compressed, as a spring carrying the body).
    free_lengths : ndarray, shape (n_elements,)
        ``L - T / c`` [m] (``L`` for a damper).
    constants : ndarray
        ``p`` for ``Compiled``'s functions: parameter values, free lengths and gravity.
    """

    lengths: np.ndarray
    tensions: np.ndarray
    free_lengths: np.ndarray
    constants: np.ndarray


def _stiffnesses(model: Model) -> np.ndarray:
    values = model.values
    return np.array([float(model.evaluate(e.stiffness, values)) if e.stiffness else 0.0
                     for e in model.elements])


def statics(model: Model, equations: Equations, functions: Compiled,
            gravity: float) -> Statics:
    """The free lengths that hold ``model``'s described pose under ``gravity`` [m/s^2].

    Raises
    ------
    BadInput
        One line if the springs cannot hold the pose (a body resting on dampers alone).
    """
    values = np.array(list(model.values.values()), dtype=float)
    n, n_u = len(equations.q), len(equations.u)
    zero, r = np.zeros(n), np.zeros(len(equations.inputs))
    unloaded = np.concatenate([values, np.zeros(len(model.elements)), [gravity]])
    lengths = functions.lengths(zero, r[:n_u], unloaded).ravel()
    unloaded[len(values):-1] = lengths  # unstretched: only gravity acts
    gravity_force = functions.forcing(zero, zero, r, unloaded).ravel()
    jacobian = functions.lengths_q(zero, r[:n_u], unloaded).reshape(len(lengths), n)
    c = _stiffnesses(model)
    stiffness = jacobian.T @ (c[:, None] * jacobian)
    try:
        displacement = np.linalg.solve(stiffness, gravity_force)
    except np.linalg.LinAlgError:
        displacement = np.full(n, np.nan)
    tensions = c * (jacobian @ displacement)
    scale = max(np.max(np.abs(gravity_force), initial=0.0), 1.0)
    if not np.allclose(jacobian.T @ tensions, gravity_force, rtol=0.0,
                       atol=STATICS_RTOL * scale):
        raise BadInput(f"nonlinear: {model.name}: the springs cannot hold the reference pose "
                       "against gravity (a body resting on dampers only?)")
    free = np.where(c > 0.0, lengths - np.divide(tensions, c, out=np.zeros_like(c),
                                                 where=c > 0.0), lengths)
    constants = np.concatenate([values, free, [gravity]])
    residual = functions.forcing(zero, zero, r, constants).ravel()
    if np.max(np.abs(residual), initial=0.0) > STATICS_RTOL * scale:
        raise AssertionError(f"nonlinear: {model.name}: the free lengths leave "
                             f"{np.max(np.abs(residual)):.3g} of generalised force at rest")
    return Statics(lengths, tensions, free, constants)
