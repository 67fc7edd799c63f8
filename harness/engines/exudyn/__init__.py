"""The vehicle in Exudyn, behind the ``Engine`` interface.

- ``coordinates``: the one mapping between Exudyn's ODE2 coordinates and the paper's;
- ``build``: the Exudyn model of a vehicle description (``exudyn_models``), quiet settings;
- ``linearise``: M, K, S, G, H by ``ComputeLinearizedSystem`` or by residual differences;
- ``integrate``: the response to a road input with one of Exudyn's implicit integrators;
- ``diagnostics``: Exudyn's eigenvalues and the static residual, for the tests.

``ENGINE`` is the object the registry in ``harness.engines`` hands out.
"""

from __future__ import annotations

from harness.analysis.response import Response
from harness.engines.exudyn.build import STANDARD_GRAVITY, build
from harness.engines.exudyn.coordinates import COORDINATE_MAP, CoordinateMap, coordinate_map
from harness.engines.exudyn.integrate import Integrator, simulate
from harness.engines.exudyn.linearise import LinearisationMethod, matrices
from harness.equations.matrices import Matrices
from harness.inputs.excitation import Excitation
from harness.model.description import Model

__all__ = ["COORDINATE_MAP", "ENGINE", "STANDARD_GRAVITY", "CoordinateMap", "ExudynEngine",
           "Integrator", "LinearisationMethod", "build", "coordinate_map", "matrices",
           "simulate"]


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
