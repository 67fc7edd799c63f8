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

from harness.engines.adapter import EngineAdapter
from harness.engines.axis import Axis

from .build import DrakeVehicle, Gravity, build
from .coordinates import CoordinateMap
from .integrate import ACCURACY, Integrator, RoadPrescription, simulate
from .linearise import Equilibrium, Modes, Route, equilibrium, matrices, modes

__all__ = [
    "ACCURACY",
    "ENGINE",
    "Axis",
    "CoordinateMap",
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


ENGINE = EngineAdapter("drake", Integrator, Integrator.RK3_FIXED, build, matrices, simulate)
