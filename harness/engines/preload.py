"""The springs' static forces that hold a described pose: the description's rule for every
engine.

A vehicle whose springs outnumber its degrees of freedom (``three_axle``: three axles under one
body) is held at its pose by many sets of spring forces, each a different vehicle (other free
lengths), which differ at large amplitude. The description's set is the structure's own: the
forces that springs of stiffness ``C``, loaded from unstressed at the pose, take,
``T = C J (J^T C J)^-1 Q`` (``harness.nonlinear.statics`` for the exact reference; Exudyn's
static solve gives the same by itself). MuJoCo and Drake apply it to their own Jacobians and
gravity forces. For a statically determinate vehicle it is the only set.
"""

from __future__ import annotations

import numpy as np

__all__ = ["structure_tensions"]


def structure_tensions(jacobian: np.ndarray, stiffness: np.ndarray,
                       force: np.ndarray) -> np.ndarray:
    """The springs' static forces that hold a pose against ``force`` [N, N m], as springs
    loaded from unstressed there take them: ``C J (J^T C J)^-1 force``, the forces of least
    strain energy ``sum(T^2 / c)`` that balance it.

    Parameters
    ----------
    jacobian : ndarray, shape (n_springs, n_dof)
        Each spring's length by the degrees of freedom [m/m, m/rad].
    stiffness : ndarray, shape (n_springs,)
        [N/m], > 0.
    force : ndarray, shape (n_dof,)
        The generalised force the springs must balance.

    Returns
    -------
    ndarray, shape (n_springs,)
        The least-squares forces where no forces balance ``force`` (a body the springs do
        not hold): the caller's residual check refuses them.
    """
    # the forces of least energy sum(T^2 / c) that balance ``force``: with y = T / sqrt(c),
    # the least-norm y of J^T sqrt(C) y = force, by SVD (forming J^T C J would square the
    # condition: 4e4 on the tractor, whose fifth wheel is 2e7 N/m)
    root = np.sqrt(stiffness)
    weighted = jacobian.T * root[None, :]
    y, *_ = np.linalg.lstsq(weighted, force, rcond=None)
    # one step of iterative refinement: the stiffnesses' spread (1.85e4 to 2e7 N/m on the
    # tractor) leaves 2e-9 N of a 1e5 N balance, above the engines' 1e-9 N check; after it,
    # round-off of the products alone
    step, *_ = np.linalg.lstsq(weighted, force - weighted @ y, rcond=None)
    return root * (y + step)
