"""The vehicle in Drake: a ``MultibodyPlant`` of any description, linearised by autodiff.

A third engine, independent of MuJoCo, Exudyn and the assembler: the plant is built from the
description's geometry (``build``: prismatic joints for heave, a revolute joint for pitch on a
massless carrier, ``LinearSpringDamper`` elements between the points, heavy road bodies on
prismatic joints), one explicit coordinate map (``coordinates``), the matrices from Drake's
``FirstOrderTaylorApproximation`` and ``CalcMassMatrix`` or from central differences of
``CalcTimeDerivatives`` (``linearise``), time responses from Drake's own integrators with the
road prescribed at their stage times (``integrate``), and the ``drake-step`` benchmark
(``bench``).

``ENGINE`` satisfies ``harness.engines.Engine``; use it as::

    from harness.engines import engine
    drake = engine("drake")
    drake.matrices(model)                      # Matrices, source "drake"
    drake.simulate(model, excitation, t_end=3.0, dt=1e-3, integrator="rk3-fixed")
"""

from __future__ import annotations

import dataclasses
import enum

from harness.analysis.response import Response
from harness.equations.matrices import Matrices
from harness.inputs.excitation import Excitation
from harness.model.description import Model

from .build import DrakeVehicle, Gravity, build
from .coordinates import Axis, CoordinateMap
from .integrate import ACCURACY, Integrator, RoadPrescription, simulate
from .linearise import Equilibrium, Modes, Route, equilibrium, matrices, modes

__all__ = [
    "ACCURACY",
    "ENGINE",
    "Axis",
    "CoordinateMap",
    "DrakeEngine",
    "DrakeVehicle",
    "Equilibrium",
    "Gravity",
    "Integrator",
    "Modes",
    "RoadPrescription",
    "Route",
    "build",
    "equilibrium",
    "matrices",
    "modes",
    "simulate",
]


@dataclasses.dataclass(frozen=True)
class DrakeEngine:
    """Drake behind the ``Engine`` protocol (see ``harness.engines``)."""

    name: str = "drake"
    Integrator: type[enum.Enum] = Integrator
    default_integrator: enum.Enum = Integrator.RK3_FIXED

    def build(self, model: Model) -> DrakeVehicle:
        """The plant of ``model`` at its static equilibrium, gravity on."""
        return build(model)

    def matrices(self, model: Model) -> Matrices:
        """M, K, S, G, H by Drake's autodiff linearisation, in the paper's coordinates."""
        return matrices(model)

    def simulate(self, model: Model, excitation: Excitation, *, t_end: float, dt: float,
                 integrator: enum.Enum | str | None = None) -> Response:
        """The response on the grid ``t = k dt`` [s] up to ``t_end`` [s]."""
        return simulate(model, excitation, t_end=t_end, dt=dt,
                        integrator=self.default_integrator if integrator is None
                        else integrator)


ENGINE = DrakeEngine()
