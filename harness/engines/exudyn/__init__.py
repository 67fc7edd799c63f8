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

from harness.engines.adapter import EngineAdapter
from harness.engines.exudyn.coordinates import CoordinateMap
from harness.engines.exudyn.integrate import Integrator, simulate
from harness.engines.exudyn.linearise import LinearisationMethod, matrices
from harness.engines.exudyn.system import STANDARD_GRAVITY, VehicleSystem, build

__all__ = ["ENGINE", "STANDARD_GRAVITY", "CoordinateMap", "Integrator",
           "LinearisationMethod", "VehicleSystem", "build", "matrices", "simulate"]


ENGINE = EngineAdapter("exudyn", Integrator, Integrator.GENERALIZED_ALPHA, build, matrices,
                       simulate)
