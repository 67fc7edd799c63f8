"""The static equilibrium of the exact equations: the reference pose and its free lengths.

By default (no ``free_length`` in the description) the free lengths are those that make the
described pose the static equilibrium, as follows; with free lengths given, the equilibrium
is solved from them instead (``_given``, at the end).

At the reference pose (every coordinate and input 0, at rest) the elements' tensions ``T`` [N]
must balance gravity's generalised force ``Q_g``: ``J^T T = Q_g`` with ``J = dL/dq`` the
elements' length Jacobian. A vehicle with more springs than coordinates has many such ``T``;
the one taken is the structure's own, the tensions springs of stiffness ``C`` take when loaded
from unstressed at that pose, ``T = C J (J^T C J)^-1 Q_g`` (the same as Exudyn's static solve;
MuJoCo's and Drake's adapters apply the same rule, ``harness.engines.preload``). Each free
length is then ``L0 = L - T / c``; dampers carry no static force.

Given free lengths: the equilibrium ``q0`` solves ``F(q0, 0, r = 0, p) = 0`` by Newton's method
from the described pose, with the compiled analytic Jacobian ``dF/dq`` (``Compiled.forcing_q``;
at rest ``d(M a)/dq`` vanishes with ``a``). It is refused in one line when Newton does not reach
``EQUILIBRIUM_RTOL`` in ``EQUILIBRIUM_ITERATIONS`` steps, or when the point it reaches is not a
strict minimum of the potential (``S = -dF/dq`` there not positive definite: an unstable or
neutral equilibrium, which an engine's own search could leave for another), or when an
element's line has turned over on the way (its length gradient ``dL/dq`` there points against
the described pose's: a body pushed through a spring too short to hold it). Newton started from
the described pose reaches the equilibrium nearest it; a potential with several minima that
close would be a vehicle whose springs buckle, which no shipped one is.
"""

from __future__ import annotations

import dataclasses

import numpy as np

from harness.errors import BadInput
from harness.model.description import Model
from harness.nonlinear.compiled import Compiled
from harness.nonlinear.equations import Equations

__all__ = ["EQUILIBRIUM_ITERATIONS", "EQUILIBRIUM_RTOL", "STATICS_RTOL", "Statics", "statics"]

#: The generalised force left at the reference pose, relative to gravity's [-]: the solve is
#: exact up to round-off of weight-sized sums and of ``cond(J^T C J)`` (below 1e4 for the zoo),
#: so 1e-10 leaves two orders of margin and catches a wrong tension at once.
STATICS_RTOL = 1e-10
#: Newton's stopping rule for the equilibrium from given free lengths: the generalised force
#: left at ``q0``, relative to gravity's [-]. Its round-off is ``eps`` times the largest spring
#: force term ``c L`` (2e5 N/m times 0.3 m on the half car's tyres: 1e-11 N, 2e-15 of its
#: weight); 1e-12 leaves a factor 500 and moves ``q0`` by 1e-12 W / lambda_min(S) (2e-13 m).
EQUILIBRIUM_RTOL = 1e-12
#: Newton's steps at most: quadratic convergence from a sag of centimetres takes 4-6.
EQUILIBRIUM_ITERATIONS = 50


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
        ``L - T / c`` [m] (``L`` for a damper), or the description's own when it gives them.
    constants : ndarray
        ``p`` for ``Compiled``'s functions: parameter values, free lengths and gravity.
    pose : ndarray, shape (n,)
        The reference pose, the static equilibrium, in the description's coordinates measured
        from the described pose [m, rad]: zero unless the free lengths are given. Lengths and
        tensions are those there; every response is measured from it.
    iterations : int
        Newton's steps to reach ``pose`` (0: the described pose, nothing solved).
    """

    lengths: np.ndarray
    tensions: np.ndarray
    free_lengths: np.ndarray
    constants: np.ndarray
    pose: np.ndarray
    iterations: int = 0


def _stiffnesses(model: Model) -> np.ndarray:
    values = model.values
    return np.array([float(model.evaluate(e.stiffness, values)) if e.stiffness else 0.0
                     for e in model.elements])


def statics(model: Model, equations: Equations, functions: Compiled,
            gravity: float) -> Statics:
    """The free lengths that hold ``model``'s described pose under ``gravity`` [m/s^2].

    With free lengths given, the static equilibrium those free lengths reach instead
    (``Statics.pose``).

    Raises
    ------
    BadInput
        One line if the springs cannot hold the pose (a body resting on dampers alone), or,
        with given free lengths, if Newton does not converge or reaches no stable equilibrium.
    """
    if model.free_lengths_given:
        return _given(model, equations, functions, gravity)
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
    return Statics(lengths, tensions, free, constants, zero)


def _given(model: Model, equations: Equations, functions: Compiled,
           gravity: float) -> Statics:
    """The static equilibrium reached from the description's own free lengths (see the
    module docstring)."""
    values = np.array(list(model.values.values()), dtype=float)
    free = np.array([e.free_length if e.free_length is not None else 0.0
                     for e in model.elements])
    n = len(equations.q)
    zero, r = np.zeros(n), np.zeros(len(equations.inputs))
    # a damper's entry is a placeholder: with no stiffness its free length acts on nothing
    constants = np.concatenate([values, free, [gravity]])
    # the stopping rule's scale: gravity's generalised force alone (every spring unstretched)
    weight = functions.forcing(zero, zero, r, np.concatenate(
        [values, functions.lengths(zero, r[:len(equations.u)], constants).ravel(),
         [gravity]])).ravel()
    scale = max(float(np.max(np.abs(weight), initial=0.0)), 1.0)
    q = zero.copy()
    for step in range(EQUILIBRIUM_ITERATIONS + 1):
        residual = functions.forcing(q, zero, r, constants).ravel()
        if not np.all(np.isfinite(residual)):
            break
        if np.max(np.abs(residual), initial=0.0) <= EQUILIBRIUM_RTOL * scale:
            return _at(model, equations, functions, constants, q, step)
        jacobian = functions.forcing_q(q, zero, r, constants).reshape(n, n)
        try:
            q = q - np.linalg.solve(jacobian, residual)
        except np.linalg.LinAlgError:
            break
    raise BadInput(f"nonlinear: {model.name}: no static equilibrium from the given free "
                   f"lengths (Newton did not reach {EQUILIBRIUM_RTOL:g} of the weight in "
                   f"{EQUILIBRIUM_ITERATIONS} steps)")


def _at(model: Model, equations: Equations, functions: Compiled, constants: np.ndarray,
        pose: np.ndarray, iterations: int) -> Statics:
    """The statics at the equilibrium ``pose`` [m, rad], refused unless it is stable."""
    n, n_u = len(equations.q), len(equations.u)
    zero, r = np.zeros(n), np.zeros(len(equations.inputs))
    stiffness = -functions.forcing_q(pose, zero, r, constants).reshape(n, n)
    lowest = float(np.min(np.linalg.eigvalsh(0.5 * (stiffness + stiffness.T))))
    if not lowest > 0.0:
        raise BadInput(f"nonlinear: {model.name}: the equilibrium of the given free lengths "
                       f"is not stable (its stiffness S has the eigenvalue {lowest:.3g})")
    turned = [e.name for e, before, after in zip(
        model.elements, functions.lengths_q(zero, r[:n_u], constants).reshape(-1, n),
        functions.lengths_q(pose, r[:n_u], constants).reshape(-1, n), strict=True)
        if not before @ after > 0.0]
    if turned:
        raise BadInput(f"nonlinear: {model.name}: at the equilibrium of the given free lengths "
                       f"{', '.join(turned)} turned over (a body pushed through a spring: "
                       "free length too short to hold it)")
    lengths = functions.lengths(pose, r[:n_u], constants).ravel()
    c = _stiffnesses(model)
    free = constants[len(model.values):-1].copy()
    free[c == 0.0] = lengths[c == 0.0]
    constants = constants.copy()
    constants[len(model.values):-1] = free
    return Statics(lengths, c * (lengths - free), free, constants, pose.copy(), iterations)
