"""Newton's method on an engine's own holding force: the static equilibrium of given free
lengths, for the adapters that have no static solver of their own (MuJoCo, Drake).

Each adapter supplies ``force(positions)``, the generalized force [N, N m] on the vehicle's
degrees of freedom that holds ``positions`` at rest, from its own inverse dynamics; the
Jacobian is by central differences of the same force, so every number comes from the engine.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence

import numpy as np

from harness.errors import BadInput

__all__ = ["EQUILIBRIUM_ITERATIONS", "EQUILIBRIUM_RTOL", "EQUILIBRIUM_STEP", "equilibrium"]

#: Newton stops when the generalized force left is below this share of gravity's [-]: its
#: round-off is ``eps`` times the largest spring force term ``c L`` (2e5 N/m times 0.3 m on
#: the half car's tyres: 1e-11 N, 2e-15 of its 6.4 kN body weight); 1e-11 leaves a factor
#: 5000 and moves the pose by 1e-11 W / lambda_min(S), 3e-12 m on the half car.
EQUILIBRIUM_RTOL = 1e-11
#: Newton's steps at most: from centimetres of sag, with a Jacobian of relative error ~1e-10,
#: each step gains about ten digits; 4-6 are needed.
EQUILIBRIUM_ITERATIONS = 50
#: Central-difference step of the Jacobian [m, rad], relative to ``max(1, |q|)``: truncation
#: (sin and cos of the pitch, ~h^2) and round-off (~eps / h) balanced near 1e-10 (MuJoCo's
#: ``linearise.FD_STEP`` makes the same choice).
EQUILIBRIUM_STEP = 1e-5


def _jacobian(force: Callable[[np.ndarray], np.ndarray], positions: np.ndarray,
              addresses: Sequence[int]) -> np.ndarray:
    columns = []
    for address in addresses:
        h = (positions[address] + EQUILIBRIUM_STEP * max(1.0, abs(positions[address]))) \
            - positions[address]  # a step the positions can represent
        plus, minus = positions.copy(), positions.copy()
        plus[address] += h
        minus[address] -= h
        columns.append((force(plus) - force(minus)) / (2.0 * h))
    return np.column_stack(columns)


def equilibrium(force: Callable[[np.ndarray], np.ndarray], start: np.ndarray,
                addresses: Sequence[int], weight: float, label: str) -> np.ndarray:
    """The positions [m, rad] where ``force`` vanishes, by Newton from ``start`` moving only
    ``addresses`` (the vehicle's coordinates; the roads stay).

    Parameters
    ----------
    force : callable
        Positions (the engine's whole vector) to the holding force on the moved coordinates.
    start : ndarray
        The described pose, in the engine's positions.
    addresses : sequence of int
        Where the moved coordinates sit in the positions, in the force's order.
    weight : float
        The largest generalized gravity force [N, N m], the scale of ``EQUILIBRIUM_RTOL``.
    label : str
        ``"mujoco: half_car ..."``, the start of each error.

    Raises
    ------
    BadInput
        One line, if Newton does not reach ``EQUILIBRIUM_RTOL`` of the weight, or reaches a
        pose whose stiffness (the holding force's Jacobian, S) is not positive definite.
    """
    positions = np.array(start, dtype=float)
    scale = max(weight, 1.0)
    for _ in range(EQUILIBRIUM_ITERATIONS + 1):
        residual = force(positions)
        if not np.all(np.isfinite(residual)):
            break
        jacobian = _jacobian(force, positions, addresses)
        if np.max(np.abs(residual), initial=0.0) <= EQUILIBRIUM_RTOL * scale:
            lowest = float(np.min(np.linalg.eigvalsh(0.5 * (jacobian + jacobian.T))))
            if not lowest > 0.0:
                raise BadInput(f"{label}: the equilibrium of the given free lengths is not "
                               f"stable (stiffness eigenvalue {lowest:.3g})")
            return positions
        try:
            positions[list(addresses)] -= np.linalg.solve(jacobian, residual)
        except np.linalg.LinAlgError:
            break
    raise BadInput(f"{label}: no static equilibrium from the given free lengths (Newton did "
                   f"not reach {EQUILIBRIUM_RTOL:g} of the weight in {EQUILIBRIUM_ITERATIONS} "
                   "steps)")
