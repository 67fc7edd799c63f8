"""The exact mechanical energy of a description's nonlinear equations.

``E(q, q', u) = 1/2 q'^T M(q) q' + V_g(q) + sum 1/2 c (L(q, u) - L0)^2`` [J], from the
reference's own objects: the compiled mass matrix and element lengths (``compiled``), gravity's
potential as the derivation keeps it (``Equations.gravity_potential``), the free lengths of
``statics``. With the dampers off and the road still the exact motion keeps it
(``harness.check.energy`` judges the engines by it).
"""

from __future__ import annotations

import numpy as np
import sympy

from harness.analysis.response import Response
from harness.model.description import Model
from harness.nonlinear.compiled import compiled
from harness.nonlinear.equations import derive
from harness.nonlinear.integrate import STANDARD_GRAVITY
from harness.nonlinear.statics import statics

__all__ = ["MechanicalEnergy"]


class MechanicalEnergy:
    """``E(q, q', u)`` [J] of a description's exact equations at one parameter set.

    Kinetic ``1/2 q'^T M(q) q'`` from the compiled mass matrix, gravity's potential from
    ``Equations.gravity_potential``, each spring's ``1/2 c (L - L0)^2`` from the compiled
    lengths and the free lengths of ``statics``. A load adds no potential (it is a force of
    time); a description with loads is judged with them at rest.

    Parameters
    ----------
    model : Model
    gravity : float
        [m/s^2]; the free lengths hold the described pose against it.
    free_lengths : ndarray, optional
        [m], one per element; default those of ``statics`` (a test passes wrong ones).
    """

    def __init__(self, model: Model, *, gravity: float = STANDARD_GRAVITY,
                 free_lengths: np.ndarray | None = None) -> None:
        equations = derive(model)
        self.functions = compiled(equations)
        self.statics = statics(model, equations, self.functions, gravity)
        self.constants = self.statics.constants.copy()
        n_values = len(model.values)
        if free_lengths is not None:
            self.constants[n_values:n_values + len(model.elements)] = free_lengths
        self.free_lengths = self.constants[n_values:n_values + len(model.elements)]
        self.stiffness = np.array([float(model.evaluate(e.stiffness, model.values))
                                   if e.stiffness else 0.0 for e in model.elements])
        plain = [sympy.Dummy(f"q{j}") for j in range(len(equations.q))]
        potential = equations.gravity_potential.xreplace(dict(zip(equations.q, plain,
                                                                  strict=True)))
        self._gravity = sympy.lambdify([plain, equations.constants], potential,
                                       modules="numpy")
        self.n = len(equations.q)

    def __call__(self, q: np.ndarray, qd: np.ndarray, u: np.ndarray) -> np.ndarray:
        """The energy of each row [J].

        Parameters
        ----------
        q, qd : ndarray, shape (nt, n)
            Coordinates from the reference pose [m, rad] and their rates [m/s, rad/s].
        u : ndarray, shape (nt, m)
            The road inputs [m].
        """
        p, f = self.constants, self.functions
        out = np.empty(len(q))
        for j, (qj, qdj, uj) in enumerate(zip(q, qd, u, strict=True)):
            qj = qj + self.statics.pose  # from the reference pose to the equations' q
            stretch = f.lengths(qj, uj, p).ravel() - self.free_lengths
            out[j] = (0.5 * qdj @ f.mass(qj, p) @ qdj + self.gravity(qj)
                      + 0.5 * float(np.sum(self.stiffness * stretch ** 2)))
        return out

    def gravity(self, q: np.ndarray) -> float:
        """Gravity's potential at ``q``, shape (n,) [m, rad], measured from the described
        pose (``Statics.pose`` added) [J]."""
        return float(self._gravity(q, self.constants))

    def of(self, response: Response) -> np.ndarray:
        """The energy along ``response`` [J], shape (nt,)."""
        return self(response.q, response.qd, response.u)

    def rest(self, u: np.ndarray) -> float:
        """At rest in the reference pose on the road ``u`` [m], shape (m,) [J]."""
        zero = np.zeros((1, self.n))
        return float(self(zero, zero, np.asarray(u, dtype=float)[None, :])[0])
