"""The vehicle in Exudyn, behind the ``Engine`` interface.

- ``coordinates``: the one linear map between Exudyn's ODE2 coordinates and the paper's;
- ``system``: the Exudyn model of any vehicle description from ``exudyn_models``' parts,
  preloaded by Exudyn's static solver;
- ``linearise``: M, K, S, G, H by ``ComputeLinearizedSystem`` or by residual differences;
- ``integrate``: the response to a road input with one of Exudyn's implicit integrators;
- ``diagnostics``: Exudyn's eigenvalues and the static residual, for the tests.

``ENGINE`` is the object the registry in ``harness.engines`` hands out.
"""

from __future__ import annotations

from harness.analysis.response import Response
from harness.engines.exudyn.coordinates import CoordinateMap
from harness.engines.exudyn.integrate import Integrator, simulate
from harness.engines.exudyn.linearise import LinearisationMethod, matrices
from harness.engines.exudyn.system import STANDARD_GRAVITY, VehicleSystem, build
from harness.equations.matrices import Matrices
from harness.inputs.excitation import Excitation
from harness.model.description import Model

__all__ = ["ENGINE", "STANDARD_GRAVITY", "CoordinateMap", "ExudynEngine", "Integrator",
           "LinearisationMethod", "VehicleSystem", "build", "matrices", "simulate"]


class ExudynEngine:
    """Exudyn as an ``Engine``: build, matrices and simulate of this package."""

    name = "exudyn"
    Integrator = Integrator
    default_integrator = Integrator.GENERALIZED_ALPHA

    def build(self, model: Model):
        """The assembled Exudyn system of ``model`` at its static equilibrium."""
        return build(model)

    def matrices(self, model: Model) -> Matrices:
        """M, K, S, G, H in the paper's coordinates from Exudyn's own linearisation."""
        return matrices(model)

    def simulate(self, model: Model, excitation: Excitation, *, t_end: float, dt: float,
                 integrator: Integrator | str | None = None) -> Response:
        """The response on the grid ``t = k dt`` [s] up to ``t_end`` [s]."""
        return simulate(model, excitation, t_end=t_end, dt=dt,
                        integrator=self.default_integrator if integrator is None else integrator)


ENGINE = ExudynEngine()
